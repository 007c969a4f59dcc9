//! The per-step loop of docs/method.md §4 (Step 4), for one or several blasts.

use crate::math::{greater, unit_quat, Length};
use std::borrow::Borrow;
use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};

use glam::{Quat, Vec3, Vec4};

use super::field::Field;
use super::fragment::{tumble, FragmentState, Fragments, MotionLaw};
use super::front::Front;
use super::grid::Grid;
use super::lowest::Clusters;
use super::params::{BlastParams, ParamError};
use super::scale::ModelScale;
use super::shape::FragmentShape;
use super::support::{support_of_turned, surely_stands, SUPPORT_TOL};

/// Where and when a blast goes off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlastSpec {
    /// Blast point, world space (m). The blast's grid is centred on it.
    pub point: Vec3,
    /// Delay after the simulation starts (s), ≥ 0.
    pub delay: f32,
}

impl BlastSpec {
    /// A blast at `point` going off at t = 0.
    pub fn at(point: Vec3) -> Self {
        Self { point, delay: 0.0 }
    }
}

/// Why a simulation could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// A parameter is out of range.
    Param(ParamError),
    /// No blast was given.
    NoBlast,
    /// A blast point or delay is NaN/infinite, or the delay is negative.
    BadBlast {
        /// Index of the blast.
        index: usize,
    },
    /// A fragment has a non-finite vertex.
    BadFragment {
        /// Index of the fragment.
        index: usize,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Param(e) => e.fmt(f),
            SimError::NoBlast => write!(f, "a simulation needs at least one blast point"),
            SimError::BadBlast { index } => write!(
                f,
                "blast {index}: the point must be finite and the delay finite and ≥ 0"
            ),
            SimError::BadFragment { index } => {
                write!(f, "fragment {index} has a NaN or infinite vertex")
            }
        }
    }
}

impl std::error::Error for SimError {}

impl From<ParamError> for SimError {
    fn from(e: ParamError) -> Self {
        SimError::Param(e)
    }
}

/// One blast: its field on a grid centred on the point, its front, and the fragments sorted
/// by distance so that waking them costs O(woken), not O(all), per step.
#[derive(Clone, Debug)]
struct BlastState {
    spec: BlastSpec,
    field: Field,
    front: Front,
    /// Fragment indices by increasing distance from the point.
    order: Vec<u32>,
    /// Distances matching `order`.
    distance: Vec<f32>,
    /// Entries of `order` already reached by the front.
    reached: usize,
}

/// Lower bound on a fragment's mass, so that a zero-area fragment cannot divide by zero (kg).
const MIN_MASS: f32 = 1e-12;
/// Largest relative change of speed the drag may make within one fragment sub-step
/// (k/m)·|v|·dt; steps where it would be larger are split (up to [`MAX_SUBSTEPS`]).
pub const DRAG_STEP: f32 = 0.05;
/// How long after waking a fragment's velocity is its launch, at the reference size (s; ×
/// the model's time scale).
pub const LAUNCH_AFTER: f32 = 0.02;
/// Most sub-steps per step.
pub const MAX_SUBSTEPS: u32 = 64;
/// Speeds (m/s) and spin rates (rad/s) are capped here: hostile parameters give absurd but
/// finite motion, never an infinity or NaN.
pub const MAX_SPEED: f32 = 1e6;

/// Grid, front(s) and fragments, advanced by [`Simulation::step`].
#[derive(Clone, Debug)]
pub struct Simulation {
    params: BlastParams,
    scale: ModelScale,
    law: MotionLaw,
    blasts: Vec<BlastState>,
    fragments: Fragments,
    time: f32,
    accumulator: f32,
    steps: u64,
    generation: u64,
}

/// Source of [`Simulation::generation`]s: unique across every simulation of the process.
static GENERATIONS: AtomicU64 = AtomicU64::new(1);

fn next_generation() -> u64 {
    GENERATIONS.fetch_add(1, Ordering::Relaxed)
}

impl Simulation {
    /// Builds a simulation of `shapes` (rest pose, outer surfaces) hit by `blasts`, sized by
    /// the shapes' own bounding box (see [`Simulation::with_scale`]).
    ///
    /// # Errors
    /// As [`Simulation::with_scale`].
    pub fn new(
        params: BlastParams,
        shapes: &[FragmentShape],
        blasts: &[BlastSpec],
    ) -> Result<Self, SimError> {
        let scale = ModelScale::of_points(shapes.iter().flat_map(|s| s.vertices.iter()));
        Self::with_scale(params, shapes, blasts, scale)
    }

    /// Builds a simulation of `shapes` hit by `blasts`, for a model of size `scale`.
    ///
    /// `params` are SI values (see [`ModelScale::effective`] for relative ones); their
    /// ranges are checked at the model's size ratio, and the grid conditions
    /// ([`BlastParams::check_grid`]) for every blast. Masses are area × `thickness` ×
    /// `density`. Each blast gets a grid of `grid_nodes`³ centred on its point, with half
    /// extent `extent` or, when automatic, 3 × the radius of the fragments' bounding sphere
    /// and at least 1.5 × the farthest vertex from the blast along an axis (L without
    /// fragments).
    ///
    /// # Errors
    /// Invalid parameters, no blast, a non-finite blast or vertex.
    pub fn with_scale<S: Borrow<FragmentShape>>(
        params: BlastParams,
        shapes: &[S],
        blasts: &[BlastSpec],
        scale: ModelScale,
    ) -> Result<Self, SimError> {
        params.validate_at(scale.ratio())?;
        if blasts.is_empty() {
            return Err(SimError::NoBlast);
        }
        for (index, b) in blasts.iter().enumerate() {
            if !b.point.is_finite() || !b.delay.is_finite() || b.delay < 0.0 {
                return Err(SimError::BadBlast { index });
            }
        }
        for (index, s) in shapes.iter().enumerate() {
            if s.borrow().vertices.iter().any(|p| !p.is_finite()) {
                return Err(SimError::BadFragment { index });
            }
        }

        let fragments = build_fragments(&params, shapes);
        let extents: Vec<f32> = blasts
            .iter()
            .map(|spec| {
                params.fixed_extent().unwrap_or_else(|| {
                    default_extent(&fragments.points, spec.point, scale.diagonal)
                })
            })
            .collect();
        for &e in &extents {
            params.check_grid(e, blasts.len(), Field::BYTES_PER_NODE)?;
        }
        let time_unit = scale.time_scale();
        let blasts = blasts
            .iter()
            .zip(&extents)
            .map(|(&spec, &extent)| {
                let grid = Grid::centred(spec.point, extent, params.grid_nodes as usize);
                let mut field = Field::new(grid, params.a, params.c, params.tau);
                field.set_clamp(params.clamp);
                field.set_sphere(params.u, params.radius);
                let mut by_distance: Vec<(f32, u32)> = fragments
                    .rest_centre
                    .iter()
                    .enumerate()
                    .map(|(i, c)| ((*c - spec.point).norm(), i as u32))
                    .collect();
                by_distance.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                BlastState {
                    spec,
                    field,
                    front: Front {
                        law: params.front_law,
                        speed: params.front_speed,
                        start_radius: params.radius,
                        time_unit,
                    },
                    order: by_distance.iter().map(|p| p.1).collect(),
                    distance: by_distance.iter().map(|p| p.0).collect(),
                    reached: 0,
                }
            })
            .collect();
        let law = MotionLaw {
            alpha: params.push_alpha,
            push: params.push_law,
            drag_k: params.drag_k,
            gravity: params.gravity,
        };
        Ok(Self {
            params,
            scale,
            law,
            blasts,
            fragments,
            time: 0.0,
            accumulator: 0.0,
            steps: 0,
            generation: next_generation(),
        })
    }

    /// One fixed step of τ, from t to t + τ:
    ///
    /// 1. **advance the wave front** of every blast that has gone off;
    /// 2. **wake fragments** the front has reached (STILL → MOVING) at the moment it reached
    ///    them, and set their tumbling (T = b (d_f − d_n) l, axes n1, n2, rates r1, r2) — once,
    ///    from the first front;
    /// 3. **advance the field** one Douglas ADI step (x, y, z sweeps, clamp v ≥ 0);
    /// 4. **gradient** of the speed at every node, or, while few fragments move, at the
    ///    corners their samples read (the same numbers, [`Field::douglas`]);
    /// 5. **move fragments** ([`Simulation::move_fragments`]).
    pub fn step(&mut self) {
        self.generation = next_generation();
        let start = self.time;
        let end = step_end(self.steps, self.params.tau);
        let b = self.params.torque_b;

        for blast in &mut self.blasts {
            let local = end - blast.spec.delay;
            if local < 0.0 {
                continue;
            }
            // 1–2. Front and wake-up.
            let radius = blast.front.radius(local);
            let frags = &mut self.fragments;
            while blast.reached < blast.order.len() && blast.distance[blast.reached] <= radius {
                let i = blast.order[blast.reached] as usize;
                let reached_at =
                    blast.spec.delay + blast.front.time_to_reach(blast.distance[blast.reached]);
                blast.reached += 1;
                if frags.state[i] != FragmentState::Still {
                    continue;
                }
                frags.omega[i] = spin_at_wake(frags, i, blast.spec.point, b);
                frags.state[i] = FragmentState::Moving;
                frags.wake_time[i] = reached_at.clamp(start, end);
                frags.push[i] = Vec3::NAN;
            }
            // 3. Field.
            blast.field.douglas();
        }
        // 4. Gradient: the whole table when the moving fragments would compute more corners
        // than it has nodes; otherwise each sample computes the eight corners it reads (the
        // same numbers).
        let moving = self.fragments.count(FragmentState::Moving);
        for blast in &mut self.blasts {
            if moving * CORNERS_PER_NODE >= blast.field.grid().len() {
                blast.field.refresh_gradient();
            }
        }

        // 5. Fragments.
        self.time = end;
        self.move_fragments_over(start);
        self.steps += 1;
    }

    /// Steps until the simulated time first reaches `t` (s; see [`steps_to_reach`]); nothing
    /// when it already has.
    pub fn run_to(&mut self, t: f32) {
        let steps = steps_to_reach(t, self.params.tau);
        while self.steps < steps {
            self.step();
        }
    }

    /// Step 5 of [`Simulation::step`] alone, over the step that ends at the current time:
    /// moves every MOVING fragment through the current field (exposed for benchmarks and
    /// tests).
    pub fn move_fragments(&mut self) {
        let start = self.time - self.params.tau;
        self.move_fragments_over(start);
    }

    /// Moves every MOVING fragment from `start` to the current time:
    ///
    /// ```text
    ///   P(t)  = push / m along −∇v, linear in t between P₀ (the end of the previous step,
    ///           or P₁ for a fragment woken in this step) and P₁ = the new field sampled at
    ///           the predicted end position
    ///   from max(start, wake time) to now: translate() (push linear in time, gravity,
    ///   exact drag, sub-steps where the drag is strong)
    ///   rotation q ← exp(ω h) q;  ground contact on the rotated vertices
    /// ```
    fn move_fragments_over(&mut self, start: f32) {
        let law = self.law;
        let time = self.time;
        let inv_tau = 1.0 / self.params.tau;
        let contact = Contact::of(&self.params);
        let gravity = law.gravity;
        let launch_after = self.launch_after();
        let f = &mut self.fragments;
        let n = f.len();
        // Every array sliced to the same length: the loop runs without bounds checks.
        let state = &mut f.state[..n];
        let (wake, load, push) = (&f.wake_time[..n], &f.load[..n], &mut f.push[..n]);
        let (position, velocity) = (&mut f.position[..n], &mut f.velocity[..n]);
        let (omega, rotation) = (&mut f.omega[..n], &mut f.rotation[..n]);
        let (peak, turned, reach) = (&mut f.peak_y[..n], &mut f.turned[..n], &mut f.reach[..n]);
        let (launch, grounded) = (&mut f.launch[..n], &mut f.grounded[..n]);
        let (bound, centre) = (&f.bound_radius[..n], &f.rest_centre[..n]);
        let (points, point_start) = (&f.points, &f.point_start);
        let clusters = &mut f.clusters;
        for i in 0..n {
            if state[i] != FragmentState::Moving {
                continue;
            }
            let from = greater(start, wake[i]);
            let h = time - from;
            let p0 = push[i];
            let guess = if p0.is_finite() { p0 } else { Vec3::ZERO };
            let predicted = position[i] + velocity[i] * h + (0.5 * h * h) * (guess + gravity);
            let p1 = law.push_accel(load[i], sample_all(&self.blasts, time, predicted));
            let p0 = if p0.is_finite() { p0 } else { p1 };
            // The push at the moment this fragment's part of the step begins.
            let pa = p0.lerp(p1, ((from - start) * inv_tau).clamp(0.0, 1.0));
            let (mut x, mut v) = (position[i], velocity[i]);
            translate(&mut x, &mut v, h, pa, p1, gravity, law.drag_k * load[i]);
            push[i] = p1;
            let w = omega[i];
            let mut q = rotation[i];
            if w != Vec3::ZERO {
                q = unit_quat(Quat::from_scaled_axis(w * h) * q);
            }
            turned[i] += w.norm() * h;
            let mut touched = false;
            if let Some(y0) = contact.ground {
                if x.y - bound[i] < y0 {
                    let pts = &points[point_start[i] as usize..point_start[i + 1] as usize];
                    let below_centre = clusters.lowest(i, pts, centre[i], q);
                    let lowest = below_centre + x.y;
                    if lowest < y0 {
                        x.y += y0 - lowest;
                        touched = true;
                        let body = Body {
                            i,
                            points: pts,
                            centre: centre[i],
                            bound: bound[i],
                            lowest: below_centre,
                        };
                        let (rests, tipped) = contact.resolve(
                            &mut v,
                            &mut omega[i],
                            h,
                            p1,
                            (&mut x, &mut q),
                            (&body, &mut *clusters),
                        );
                        turned[i] += tipped;
                        if rests {
                            state[i] = FragmentState::Resting;
                        }
                    }
                }
            }
            if !launch[i].is_finite() && time >= wake[i] + launch_after {
                launch[i] = v;
            }
            grounded[i] = touched;
            peak[i] = greater(peak[i], x.y);
            reach[i] = greater(reach[i], (x - centre[i]).norm());
            position[i] = x;
            velocity[i] = v;
            rotation[i] = q;
        }
    }

    /// Advances by wall-clock `dt` seconds in fixed steps of τ, carrying the remainder to the
    /// next call; at most `max_steps_per_advance` steps, dropping the excess time. A negative
    /// or non-finite `dt` advances nothing. Returns the number of steps taken.
    pub fn advance(&mut self, dt: f32) -> u32 {
        let steps = self.steps_due(dt);
        for _ in 0..steps {
            self.step();
        }
        steps
    }

    /// The clock of [`Simulation::advance`] alone: how many fixed steps wall-clock `dt` asks
    /// for (the remainder carried, the excess over the cap dropped), without taking them —
    /// for a solver that steps elsewhere.
    pub fn steps_due(&mut self, dt: f32) -> u32 {
        if !dt.is_finite() || dt <= 0.0 {
            return 0;
        }
        let tau = self.params.tau;
        self.accumulator += dt;
        let wanted = (self.accumulator / tau).floor();
        let cap = self.params.max_steps_per_advance;
        if wanted > cap as f32 {
            self.accumulator = 0.0;
            cap
        } else {
            self.accumulator -= wanted * tau;
            wanted as u32
        }
    }

    /// Back to t = 0: fragments at rest, fields at their initial condition.
    pub fn reset(&mut self) {
        self.generation = next_generation();
        self.fragments.reset();
        for blast in &mut self.blasts {
            blast.field.set_sphere(self.params.u, self.params.radius);
            blast.reached = 0;
        }
        self.time = 0.0;
        self.accumulator = 0.0;
        self.steps = 0;
    }

    /// How long after waking a fragment's velocity is taken as its launch
    /// ([`Fragments::launch`]): [`LAUNCH_AFTER`] × the model's time scale (s).
    pub fn launch_after(&self) -> f32 {
        LAUNCH_AFTER * self.scale.time_scale()
    }

    /// Simulated time (s).
    pub fn time(&self) -> f32 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// A number that changes whenever the state does (a step, a reset, a restore, a thrown
    /// piece) and that no other simulation shares: a copy of the state made elsewhere (on the
    /// GPU) is current while the generation it was made at is.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The parameters in force.
    pub fn params(&self) -> &BlastParams {
        &self.params
    }

    /// The fragments.
    pub fn fragments(&self) -> &Fragments {
        &self.fragments
    }

    /// Number of blasts.
    pub fn blast_count(&self) -> usize {
        self.blasts.len()
    }

    /// The field of blast `i`.
    ///
    /// # Panics
    /// If `i` is out of range.
    pub fn field(&self, i: usize) -> &Field {
        &self.blasts[i].field
    }

    /// The blast point and delay of blast `i`.
    pub fn blast(&self, i: usize) -> BlastSpec {
        self.blasts[i].spec
    }

    /// The front of blast `i` (its radius law).
    pub fn front(&self, i: usize) -> Front {
        self.blasts[i].front
    }

    /// How blast `blast` wakes fragment `fragment` (see [`Wake`]): the same values
    /// [`Simulation::step`] uses, for a solver that decides the wake-up elsewhere.
    ///
    /// # Panics
    /// If either index is out of range.
    pub fn wake(&self, fragment: usize, blast: usize) -> Wake {
        let b = &self.blasts[blast];
        let f = &self.fragments;
        let distance = (f.rest_centre[fragment] - b.spec.point).norm();
        Wake {
            distance,
            time: b.spec.delay + b.front.time_to_reach(distance),
            omega: spin_at_wake(f, fragment, b.spec.point, self.params.torque_b),
        }
    }

    /// Current front radius of blast `i` (m); the source radius before it goes off.
    pub fn front_radius(&self, i: usize) -> f32 {
        let b = &self.blasts[i];
        b.front.radius(self.time - b.spec.delay)
    }

    /// Sum of every blast's `(v, ∇v)` at a world point (what a fragment there would feel).
    pub fn sample(&self, p: Vec3) -> Vec4 {
        sample_all(&self.blasts, self.time, p)
    }

    /// Sets the velocity of fragment `i` (m/s; a fragment given a speed while STILL wakes).
    /// For tests and for throwing pieces by hand.
    ///
    /// # Panics
    /// If `i` is out of range.
    pub fn set_velocity(&mut self, i: usize, v: Vec3) {
        self.generation = next_generation();
        let f = &mut self.fragments;
        f.velocity[i] = clamp_length(v);
        if f.state[i] == FragmentState::Still {
            f.state[i] = FragmentState::Moving;
            f.wake_time[i] = self.time;
        }
        if f.state[i] == FragmentState::Resting {
            f.state[i] = FragmentState::Moving;
        }
    }

    /// The size the simulation was built for.
    pub fn scale(&self) -> ModelScale {
        self.scale
    }

    /// True when no fragment is still moving (all still or resting) after at least one
    /// fragment woke, or when every moving fragment is below `floor` (m).
    pub fn settled(&self, floor: f32) -> bool {
        let f = &self.fragments;
        let any_woke = f.state.iter().any(|&s| s != FragmentState::Still);
        any_woke
            && (0..f.len()).all(|i| f.state[i] != FragmentState::Moving || f.position[i].y < floor)
    }

    /// The state stepping has changed, to [`Simulation::restore`] later.
    pub fn checkpoint(&self) -> Checkpoint {
        let f = &self.fragments;
        Checkpoint {
            steps: self.steps,
            position: f.position.clone(),
            velocity: f.velocity.clone(),
            rotation: f.rotation.clone(),
            omega: f.omega.clone(),
            state: f.state.clone(),
            wake_time: f.wake_time.clone(),
            push: f.push.clone(),
            peak_y: f.peak_y.clone(),
            turned: f.turned.clone(),
            reach: f.reach.clone(),
            launch: f.launch.clone(),
            grounded: f.grounded.clone(),
            speeds: self
                .blasts
                .iter()
                .map(|b| b.field.speed().to_vec())
                .collect(),
            field_steps: self.blasts.iter().map(|b| b.field.steps()).collect(),
        }
    }

    /// Puts the simulation in the state of `c`, taken from this simulation or one built
    /// alike (the same fragments, blasts and parameters) after `c.steps` steps: the time and
    /// the fronts' wake-up cursors follow from the step count. The clock's carried remainder
    /// is kept. Stepping on then runs as it would have from there.
    ///
    /// # Errors
    /// `c` has other counts of fragments, blasts or grid nodes, or a non-finite position or
    /// velocity; nothing changes then.
    pub fn restore(&mut self, c: &Checkpoint) -> Result<(), String> {
        let n = self.fragments.len();
        let lengths = [
            c.position.len(),
            c.velocity.len(),
            c.rotation.len(),
            c.omega.len(),
            c.state.len(),
            c.wake_time.len(),
            c.push.len(),
            c.peak_y.len(),
            c.turned.len(),
            c.reach.len(),
            c.launch.len(),
            c.grounded.len(),
        ];
        if lengths.iter().any(|&l| l != n) {
            return Err(format!(
                "a checkpoint of {lengths:?} fragments for a simulation of {n}"
            ));
        }
        if c.speeds.len() != self.blasts.len()
            || c.field_steps.len() != self.blasts.len()
            || c.speeds
                .iter()
                .zip(&self.blasts)
                .any(|(s, b)| s.len() != b.field.speed().len())
        {
            return Err("the checkpoint's fields do not match this simulation's grids".into());
        }
        if !c.position.iter().chain(&c.velocity).all(|v| v.is_finite()) {
            return Err("the checkpoint holds a non-finite position or velocity".into());
        }
        self.generation = next_generation();
        let f = &mut self.fragments;
        f.position.clone_from(&c.position);
        f.velocity.clone_from(&c.velocity);
        f.rotation.clone_from(&c.rotation);
        f.omega.clone_from(&c.omega);
        f.state.clone_from(&c.state);
        f.wake_time.clone_from(&c.wake_time);
        f.push.clone_from(&c.push);
        f.peak_y.clone_from(&c.peak_y);
        f.turned.clone_from(&c.turned);
        f.reach.clone_from(&c.reach);
        f.launch.clone_from(&c.launch);
        f.grounded.clone_from(&c.grounded);
        self.steps = c.steps;
        self.time = step_time(c.steps, self.params.tau);
        for ((blast, speed), &steps) in self.blasts.iter_mut().zip(&c.speeds).zip(&c.field_steps) {
            blast.field.restore(speed, steps)?;
            let local = self.time - blast.spec.delay;
            blast.reached = if c.steps == 0 || local < 0.0 {
                0
            } else {
                let radius = blast.front.radius(local);
                blast.distance.partition_point(|&d| d <= radius)
            };
        }
        Ok(())
    }

    /// FNV-1a hash over the bits of every fragment's pose and velocity, its state, and every
    /// field value: equal hashes mean bit-identical state.
    pub fn state_hash(&self) -> u64 {
        let mut h = Fnv::default();
        let f = &self.fragments;
        for i in 0..f.len() {
            h.vec3(f.position[i]);
            h.vec3(f.velocity[i]);
            h.floats(&f.rotation[i].to_array());
            h.vec3(f.omega[i]);
            h.byte(f.state[i] as u8);
        }
        for b in &self.blasts {
            h.floats(b.field.speed());
        }
        h.floats(&[self.time]);
        h.0
    }
}

/// What stepping changes in a [`Simulation`], at a whole step: the fragments' motion state and
/// every blast's speed field. [`Simulation::checkpoint`] takes one, [`Simulation::restore`]
/// puts it back; a solver that steps elsewhere (the GPU) hands its state back as one.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Checkpoint {
    /// Steps taken.
    pub steps: u64,
    /// Fragment centres (m).
    pub position: Vec<Vec3>,
    /// Fragment velocities (m/s).
    pub velocity: Vec<Vec3>,
    /// Orientations relative to the rest pose.
    pub rotation: Vec<Quat>,
    /// Angular velocities (rad/s).
    pub omega: Vec<Vec3>,
    /// Life-cycle states.
    pub state: Vec<FragmentState>,
    /// When each fragment woke (s), NaN while still.
    pub wake_time: Vec<f32>,
    /// The push at the end of the last step (m/s²), NaN before the first after waking.
    pub push: Vec<Vec3>,
    /// Highest centre heights so far (m).
    pub peak_y: Vec<f32>,
    /// Rotation since waking, ∫|ω| dt (rad).
    pub turned: Vec<f32>,
    /// Farthest distances from rest so far (m).
    pub reach: Vec<f32>,
    /// Launch velocities (m/s), NaN until taken.
    pub launch: Vec<Vec3>,
    /// Touching the ground at the last step.
    pub grounded: Vec<bool>,
    /// Every blast's speed at every node.
    pub speeds: Vec<Vec<f32>>,
    /// Every blast's field steps (fewer than `steps` for a blast that went off late).
    pub field_steps: Vec<u64>,
}

/// How a blast wakes a fragment ([`Simulation::wake`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wake {
    /// Distance from the blast point to the fragment's rest centre (m): the front reaches it
    /// when its radius is at least this.
    pub distance: f32,
    /// Simulation time at which the front reaches it (s).
    pub time: f32,
    /// Its spin from then on (rad/s, world frame): the torque rule's ω, capped.
    pub omega: Vec3,
}

/// The simulated time after `steps` steps of `tau` (s): 0, then [`step_end`] of the last.
pub fn step_time(steps: u64, tau: f32) -> f32 {
    match steps {
        0 => 0.0,
        s => step_end(s - 1, tau),
    }
}

/// More moving fragments than nodes / this take the gradient table. Measured (cachegrind, the
/// paper scene on 21³): a sample computed from the speeds, eight corners with their
/// differences and face tests, costs 400 instructions or more (0.04 M a step for at most 99
/// samples), a node of the table 27 (0.25 M for 9261), so the break-even is 15 nodes a sample
/// or more; 32 leans towards the table. Either gives the same numbers.
const CORNERS_PER_NODE: usize = 32;

/// The time at the end of step `steps` + 1 of `tau` (in f64, so that a long run does not
/// drift).
pub fn step_end(steps: u64, tau: f32) -> f32 {
    ((steps + 1) as f64 * f64::from(tau)) as f32
}

/// The spin fragment `i` of `f` takes when the front of a blast at `point` reaches it (the
/// torque rule with coefficient `b`), capped at [`MAX_SPEED`].
fn spin_at_wake(f: &Fragments, i: usize, point: Vec3, b: f32) -> Vec3 {
    let t = tumble(f.points_of(i), f.rest_centre[i], f.normal[i], point, b);
    clamp_length(t.omega())
}

/// The number of steps of `tau` that first reaches time `t` (a time within 0.1 % of a step
/// past a whole number of steps counts as that number: `0.28 / 0.01` is 28 steps, not 29).
pub fn steps_to_reach(t: f32, tau: f32) -> u64 {
    let n = f64::from(t) / f64::from(tau);
    if n.is_finite() {
        (n - 1e-3).ceil().max(0.0) as u64
    } else {
        0
    }
}

/// Sum of the `(v, ∇v)` samples of every blast that has gone off by `time`.
fn sample_all(blasts: &[BlastState], time: f32, p: Vec3) -> Vec4 {
    let mut sample = Vec4::ZERO;
    for blast in blasts {
        if time >= blast.spec.delay {
            sample += blast.field.sample(p);
        }
    }
    sample
}

/// Moves a fragment at `x` with velocity `v` through `h` seconds of push rising linearly
/// from `pa` to `pb` (accelerations), gravity and quadratic drag `beta` = k / (m / A).
///
/// ```text
///   d = β|v|h ≤ 0.05 (the common case), one step:
///     x += v h / (1 + d/2) + h² (P_a/3 + P_b/6 + gravity/2)
///     v  = v / (1 + d) + h ((P_a + P_b)/2 + gravity) / (1 + d/2)
///   otherwise n = ⌈d / 0.05⌉ sub-steps (at most 64), each a Strang splitting with the push
///   linear across it:
///     v ← drag(v, dt/2)
///     x += v dt + dt² (P_a/3 + P_b/6 + gravity/2);   v += dt ((P_a + P_b)/2 + gravity)
///     v ← drag(v, dt/2)        drag(v, t) = v / (1 + β|v| t), exact for dv/dt = −β|v|v
/// ```
#[inline]
fn translate(x: &mut Vec3, v: &mut Vec3, h: f32, pa: Vec3, pb: Vec3, gravity: Vec3, beta: f32) {
    let speed = v.norm();
    let drag_step = beta * speed * h;
    if drag_step <= DRAG_STEP {
        // One step (the common case; the drag changes the speed by ≤ 5 %): the coasting
        // speed decays exactly, v / (1 + β|v|h), the kick gained during the step by half as
        // much, and the position moves at the mid-step speed. Both factors share one |v|.
        let coast = *v / (1.0 + drag_step);
        let mid = 1.0 / (1.0 + 0.5 * drag_step);
        *x += (*v * mid) * h + (h * h) * (pa * (1.0 / 3.0) + pb * (1.0 / 6.0) + 0.5 * gravity);
        *v = clamp_length(coast + (h * mid) * (0.5 * (pa + pb) + gravity));
        return;
    }
    let n = ((drag_step / DRAG_STEP).ceil() as u32).clamp(1, MAX_SUBSTEPS);
    let dt = h / n as f32;
    let slope = (pb - pa) / n as f32;
    let mut a0 = pa;
    for _ in 0..n {
        let a1 = a0 + slope;
        *v = drag(*v, beta, 0.5 * dt);
        *x += *v * dt + (dt * dt) * (a0 * (1.0 / 3.0) + a1 * (1.0 / 6.0) + 0.5 * gravity);
        *v += dt * (0.5 * (a0 + a1) + gravity);
        *v = clamp_length(drag(*v, beta, 0.5 * dt));
        a0 = a1;
    }
}

/// Quadratic drag over `t`: the exact solution of dv/dt = −β|v|v along v's direction.
#[inline]
fn drag(v: Vec3, beta: f32, t: f32) -> Vec3 {
    let s = 1.0 + beta * v.norm() * t;
    if s.is_finite() {
        v / s
    } else {
        Vec3::ZERO
    }
}

/// `v` with its length capped at [`MAX_SPEED`]; NaN becomes zero.
#[inline]
fn clamp_length(v: Vec3) -> Vec3 {
    let l2 = v.length_squared();
    if l2 <= MAX_SPEED * MAX_SPEED {
        v
    } else if l2.is_finite() {
        v * (MAX_SPEED / l2.sqrt())
    } else {
        // NaN, or so large that its square overflows.
        Vec3::ZERO
    }
}

/// Ground contact: the plane, bounce, friction, spin damping and the rest condition.
#[derive(Clone, Copy)]
struct Contact {
    ground: Option<f32>,
    restitution: f32,
    friction: f32,
    spin_damping: f32,
    rest_speed: f32,
    /// A push (acceleration) below this lets a slow piece come to rest: half of gravity.
    rest_accel: f32,
    /// Gravity's pull towards the ground (m/s², ≥ 0), which tips a piece that cannot stand;
    /// without it (or with `topple` off: 0) every slow piece rests where it is.
    gravity: f32,
}

impl Contact {
    fn of(p: &BlastParams) -> Self {
        Self {
            ground: p.ground_height(),
            restitution: p.restitution,
            friction: p.friction,
            spin_damping: p.spin_damping,
            rest_speed: p.rest_speed,
            rest_accel: 0.5 * p.gravity.norm(),
            gravity: if p.topple {
                (-p.gravity.y).max(0.0)
            } else {
                0.0
            },
        }
    }

    /// A fragment touching the ground for `h` seconds with velocity `v`, spin `w`, the
    /// field's push `push` (acceleration) and pose `(x, q)`: bounce off (restitution),
    /// Coulomb friction on the tangential speed, spin decay with the contact time. A slow
    /// piece with little push comes to rest only in a pose that stands (`support.rs`); in
    /// any other it tips over its nearest support edge for this step instead: one whose
    /// centre is past the edge always, one with its centre over the support by less than the
    /// standing angle where the landing lowers the centre (the roll carrying it on). Returns
    /// whether it rests, and the angle it tipped by (rad).
    fn resolve(
        &self,
        v: &mut Vec3,
        w: &mut Vec3,
        h: f32,
        push: Vec3,
        (x, q): (&mut Vec3, &mut Quat),
        (body, clusters): (&Body, &mut Clusters),
    ) -> (bool, f32) {
        let vn = v.y.min(0.0);
        v.y -= (1.0 + self.restitution) * vn;
        // The tangential impulse is bounded by μ × the normal one.
        let vt = Vec3::new(v.x, 0.0, v.z);
        let vt_len = vt.norm();
        let dv = (self.friction * (1.0 + self.restitution) * -vn).min(vt_len);
        if vt_len > 0.0 {
            *v -= vt * (dv / vt_len);
        }
        *w *= libm::expf(-self.spin_damping * h);
        if v.norm() >= self.rest_speed || push.norm() >= self.rest_accel {
            return (false, 0.0);
        }
        *v = Vec3::ZERO;
        *w = Vec3::ZERO;
        if self.gravity <= 0.0 {
            return (true, 0.0);
        }
        let key = (body.i, body.points, body.centre, *q);
        let mut turned = Vec::new();
        let limit = body.lowest + SUPPORT_TOL * body.bound;
        clusters.turned_below(key, limit, &mut turned);
        if surely_stands(&turned, body.lowest) {
            return (true, 0.0);
        }
        let tip = support_of_turned(&turned, body.lowest, body.bound);
        if tip.stands() {
            return (true, 0.0);
        }
        let land = clusters.landing(key, tip.pivot, tip.fall, SUPPORT_TOL * body.bound);
        // Nothing would land past that edge, or a pose that holds its centre over the support
        // would only tip to one no lower: as still as it can be.
        if !land.is_finite() || (!tip.falls() && !tip.lowers(land)) {
            return (true, 0.0);
        }
        // Turn about the pivot edge, at the pendulum's rate, no further than the landing.
        let angle = (tip.tip_rate(self.gravity) * h).min(land);
        let r = Quat::from_axis_angle(tip.axis(), angle);
        *q = unit_quat(r * *q);
        *x += tip.pivot - r * tip.pivot;
        (false, angle)
    }
}

/// A fragment in contact: its index, rest points, rest centre, bounding radius and lowest
/// point's height relative to its centre, for its support.
struct Body<'a> {
    i: usize,
    points: &'a [Vec3],
    centre: Vec3,
    bound: f32,
    lowest: f32,
}

/// The default half extent of a blast's grid: 3 × the radius of the fragments' bounding
/// sphere, and at least 1.5 × the farthest fragment vertex from the blast along any axis, so
/// that a blast placed off the model still covers it; `size` without fragments.
fn default_extent(points: &[Vec3], blast: Vec3, size: f32) -> f32 {
    let Some(&first) = points.first() else {
        return size;
    };
    let (lo, hi) = points
        .iter()
        .fold((first, first), |(l, h), &p| (l.min(p), h.max(p)));
    let centre = 0.5 * (lo + hi);
    // One square root for the farthest point (the same value: the root is monotonic and
    // correctly rounded), not one per point.
    let r = points
        .iter()
        .fold(0.0f32, |m, p| m.max((*p - centre).length_squared()))
        .sqrt();
    let reach = (lo - blast).abs().max((hi - blast).abs()).max_element();
    let e = (3.0 * r).max(1.5 * reach);
    if e > 0.0 && e.is_finite() {
        e
    } else {
        size
    }
}

fn build_fragments<S: Borrow<FragmentShape>>(params: &BlastParams, shapes: &[S]) -> Fragments {
    let mut f = Fragments::default();
    f.point_start.push(0);
    for s in shapes {
        let s = s.borrow();
        let props = s.props();
        f.rest_centre.push(props.centre);
        f.normal.push(props.normal);
        let mass = (props.area * params.thickness * params.density).max(MIN_MASS);
        f.mass.push(mass);
        f.load.push(props.area / mass);
        f.bound_radius.push(
            s.vertices
                .iter()
                .fold(0.0f32, |m, p| m.max((*p - props.centre).length_squared()))
                .sqrt(),
        );
        f.points.extend_from_slice(&s.vertices);
        f.point_start.push(f.points.len() as u32);
    }
    let n = shapes.len();
    f.position = f.rest_centre.clone();
    f.velocity = vec![Vec3::ZERO; n];
    f.rotation = vec![Quat::IDENTITY; n];
    f.omega = vec![Vec3::ZERO; n];
    f.state = vec![FragmentState::Still; n];
    f.wake_time = vec![f32::NAN; n];
    f.push = vec![Vec3::NAN; n];
    f.peak_y = f.rest_centre.iter().map(|c| c.y).collect();
    f.turned = vec![0.0; n];
    f.reach = vec![0.0; n];
    f.launch = vec![Vec3::NAN; n];
    f.grounded = vec![false; n];
    f.clusters = Clusters::new(n);
    f
}

/// 64-bit FNV-1a.
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn byte(&mut self, b: u8) {
        self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    fn floats(&mut self, xs: &[f32]) {
        for x in xs {
            for b in x.to_bits().to_le_bytes() {
                self.byte(b);
            }
        }
    }
    fn vec3(&mut self, v: Vec3) {
        self.floats(&v.to_array());
    }
}
