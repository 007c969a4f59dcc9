//! The per-step loop of docs/method.md §4 (Step 4), for one or several blasts.

use crate::math::{greater, unit_quat, Length};
use std::borrow::Borrow;
use std::sync::atomic::{AtomicU64, Ordering};

use glam::{Quat, Vec3, Vec4};

use super::clock::{step_end, steps_to_reach};
use super::error::SimError;
use super::field::Field;
use super::fragment::{tumble, FragmentState, Fragments, MotionLaw};
use super::front::Front;
use super::grid::Grid;
use super::motion::{clamp_length, translate, Body, Contact};
use super::params::BlastParams;
use super::scale::ModelScale;
use super::shape::{Bodies, FragmentShape};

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

/// One blast: its field on a grid centred on the point, its front, and the fragments sorted
/// by distance so that waking them costs O(woken), not O(all), per step.
#[derive(Clone, Debug)]
pub(super) struct BlastState {
    pub(super) spec: BlastSpec,
    pub(super) field: Field,
    pub(super) front: Front,
    /// Fragment indices by increasing distance from the point.
    order: Vec<u32>,
    /// Distances matching `order`.
    pub(super) distance: Vec<f32>,
    /// Entries of `order` already reached by the front.
    pub(super) reached: usize,
}

/// How long after waking a fragment's velocity is its launch, at the reference size (s; ×
/// the model's time scale).
pub const LAUNCH_AFTER: f32 = 0.02;
/// Grid, front(s) and fragments, advanced by [`Simulation::step`].
#[derive(Clone, Debug)]
pub struct Simulation {
    pub(super) params: BlastParams,
    scale: ModelScale,
    law: MotionLaw,
    pub(super) blasts: Vec<BlastState>,
    pub(super) fragments: Fragments,
    pub(super) time: f32,
    accumulator: f32,
    pub(super) steps: u64,
    pub(super) generation: u64,
}

/// Source of [`Simulation::generation`]s: unique across every simulation of the process.
static GENERATIONS: AtomicU64 = AtomicU64::new(1);

pub(super) fn next_generation() -> u64 {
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
        Self::from_bodies(params, Bodies::of_shapes(shapes), blasts, scale)
    }

    /// As [`Simulation::with_scale`], of what the simulation keeps of the shapes
    /// ([`Simulation::bodies`] of another simulation: the same fragments, bit for bit).
    ///
    /// # Errors
    /// As [`Simulation::with_scale`]; arrays of `bodies` that do not fit together, or a
    /// fragment whose centre, normal or area is not finite.
    pub fn from_bodies(
        params: BlastParams,
        bodies: Bodies,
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
        match bodies.first_bad() {
            Ok(None) => {}
            Ok(Some(index)) => return Err(SimError::BadFragment { index }),
            Err(message) => return Err(SimError::BadBodies { message }),
        }

        let fragments = Fragments::of_bodies(&params, bodies);
        let extents: Vec<f32> = blasts
            .iter()
            .map(|spec| {
                params.fixed_extent().unwrap_or_else(|| {
                    Grid::default_extent(&fragments.points, spec.point, scale.diagonal)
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

    /// What the fragments were made of: [`Simulation::from_bodies`] of it, with these
    /// parameters, blasts and scale, is this simulation at rest.
    pub fn bodies(&self) -> Bodies {
        self.fragments.bodies()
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

/// More moving fragments than nodes / this take the gradient table. Measured (cachegrind, the
/// paper scene on 21³): a sample computed from the speeds, eight corners with their
/// differences and face tests, costs 400 instructions or more (0.04 M a step for at most 99
/// samples), a node of the table 27 (0.25 M for 9261), so the break-even is 15 nodes a sample
/// or more; 32 leans towards the table. Either gives the same numbers.
const CORNERS_PER_NODE: usize = 32;

/// The spin fragment `i` of `f` takes when the front of a blast at `point` reaches it (the
/// torque rule with coefficient `b`), capped at [`super::MAX_SPEED`].
fn spin_at_wake(f: &Fragments, i: usize, point: Vec3, b: f32) -> Vec3 {
    let t = tumble(f.points_of(i), f.rest_centre[i], f.normal[i], point, b);
    clamp_length(t.omega())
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
