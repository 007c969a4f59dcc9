//! Fragment state and motion under the field (docs/method.md §4).
//!
//! ```text
//! Translation of a MOVING fragment at x with velocity v_c:
//!   (s, ∇v)  = Σ_blasts trilinear(field, x)          speed and gradient
//!   g = |∇v|,   d = −∇v / g                          flow direction
//!   F_push = A P(α, g, s) d                          P = α g s (or α g + s, see PushLaw)
//!   F_r    = −k A |v_c| v_c                          air resistance
//!   a_c    = (F_push + F_r) / m + gravity            A: the fragment's outer area
//!   Forces act per unit of the area a fragment presents (a reading: the paper's α and k are
//!   per fragment), so m / A = thickness × density and a piece's motion does not depend on
//!   how finely the model was cut or how much surface it has for its size.
//!   The method's step x += v_c τ + a_c τ²/2, v_c += a_c τ is taken in sub-steps (see
//!   Simulation::step): the push interpolated in time across the field step, the drag
//!   integrated exactly, v/(1 + (k/m)|v| t), so no τ and no mass makes it diverge.
//!
//! Tumbling, once, when the front reaches the centre c (blast point B, principal normal N):
//!   d_n, d_f = nearest / farthest vertex distance to B;  l = |p_f − p_n|
//!   T  = b (d_f − d_n) l  along  (p_f − p_n) × N,  sign: the near vertex turns away from B
//!   n1 = (c − B)/|c − B|,   n_d = n1 × N / |n1 × N|,   n2 = n1 × n_d
//!   ω  = (T·n1) n1 + (T·n2) n2                       applied every step:  q ← exp(ω τ) q
//! ```

use std::borrow::Borrow;

use super::lowest::Clusters;
use super::params::BlastParams;
use super::shape::{Bodies, FragmentShape};
use crate::math::Length;
use glam::{Quat, Vec3};

use super::params::PushLaw;

/// Life cycle of a fragment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[repr(u8)]
pub enum FragmentState {
    /// Not yet reached by a wave front: at rest in its original pose.
    #[default]
    Still = 0,
    /// Reached: pushed by the field, falling, tumbling.
    Moving = 1,
    /// Came to rest on the ground.
    Resting = 2,
}

/// The tumbling set up when the front reaches a fragment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tumble {
    /// Torque vector T (magnitude b (d_f − d_n) l).
    pub torque: Vec3,
    /// First principal axis: the blast's radial direction at the centre.
    pub n1: Vec3,
    /// Second principal axis, ⟂ n1 and n_d.
    pub n2: Vec3,
    /// Angular rate about n1 (rad/s): T·n1.
    pub r1: f32,
    /// Angular rate about n2 (rad/s): T·n2.
    pub r2: f32,
}

impl Tumble {
    /// Angular velocity `r1 n1 + r2 n2` (rad/s, world frame).
    pub fn omega(&self) -> Vec3 {
        self.r1 * self.n1 + self.r2 * self.n2
    }
}

/// The tumbling rule for a fragment with vertices `points`, centre `centre` and principal
/// normal `normal`, reached by the front of a blast at `blast`, with coefficient `b`.
///
/// Degenerate cases: no points, or all at one distance, give zero torque; a line parallel to
/// the normal, or a normal parallel to the radial direction (face-on fragment), fall back to
/// an arbitrary perpendicular axis.
pub fn tumble(points: &[Vec3], centre: Vec3, normal: Vec3, blast: Vec3, b: f32) -> Tumble {
    let n1 = (centre - blast).try_unit().unwrap_or(Vec3::Y);
    let n_d = n1
        .cross(normal)
        .try_unit()
        .unwrap_or_else(|| n1.any_orthonormal_vector());
    let n2 = n1.cross(n_d);

    let mut near = (f32::INFINITY, Vec3::ZERO);
    let mut far = (f32::NEG_INFINITY, Vec3::ZERO);
    for &p in points {
        let d = (p - blast).norm();
        if d < near.0 {
            near = (d, p);
        }
        if d > far.0 {
            far = (d, p);
        }
    }
    let torque = if points.is_empty() {
        Vec3::ZERO
    } else {
        let line = far.1 - near.1;
        let magnitude = b * (far.0 - near.0) * line.norm();
        let mut axis = line
            .cross(normal)
            .try_unit()
            .unwrap_or_else(|| line.try_unit().unwrap_or(n1).any_orthonormal_vector());
        // The near vertex must turn away from the blast: its velocity ω × (p_n − c) points
        // along (p_n − B).
        if axis.cross(near.1 - centre).dot(near.1 - blast) < 0.0 {
            axis = -axis;
        }
        magnitude * axis
    };
    Tumble {
        torque,
        n1,
        n2,
        r1: torque.dot(n1),
        r2: torque.dot(n2),
    }
}

/// Coefficients of the translation law, gathered once per step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionLaw {
    /// Push coefficient α (per m² of fragment area).
    pub alpha: f32,
    /// Push law.
    pub push: PushLaw,
    /// Drag coefficient k (per m² of fragment area, kg/m³).
    pub drag_k: f32,
    /// Gravity (m/s²).
    pub gravity: Vec3,
}

impl MotionLaw {
    /// The push alone as an acceleration, `F_push / m`, for a fragment whose outer area per
    /// unit mass is `load` (m²/kg), from a summed field sample `(s, ∇v)`: zero where the
    /// gradient vanishes or the sample is not finite.
    #[inline]
    pub fn push_accel(&self, load: f32, sample: glam::Vec4) -> Vec3 {
        let (speed, grad) = (sample.x, Vec3::new(sample.y, sample.z, sample.w));
        let a = match self.push {
            // α g s along −∇v/g: the magnitude of the gradient cancels.
            PushLaw::Product => grad * (-self.alpha * speed * load),
            PushLaw::Sum => {
                let g = grad.norm();
                if g > 0.0 {
                    -grad * (self.push.magnitude(self.alpha, g, speed) * load / g)
                } else {
                    Vec3::ZERO
                }
            }
        };
        if a.is_finite() {
            a
        } else {
            Vec3::ZERO
        }
    }
}

/// All fragments, structure-of-arrays (the update loop touches a few arrays per fragment).
#[derive(Clone, Debug, Default)]
pub struct Fragments {
    /// Rest-pose centre (m).
    pub rest_centre: Vec<Vec3>,
    /// Rest-pose principal normal (unit).
    pub normal: Vec<Vec3>,
    /// Outer surface area (m²).
    pub area: Vec<f32>,
    /// Mass (kg).
    pub mass: Vec<f32>,
    /// Outer surface area per unit mass (m²/kg): the forces act per unit area, so this turns
    /// them into accelerations (1 / (thickness × density) but for degenerate fragments).
    pub load: Vec<f32>,
    /// Largest distance from the rest centre to a vertex (m).
    pub bound_radius: Vec<f32>,
    /// Current centre (m).
    pub position: Vec<Vec3>,
    /// Current velocity of the centre (m/s).
    pub velocity: Vec<Vec3>,
    /// Current orientation relative to the rest pose.
    pub rotation: Vec<Quat>,
    /// Angular velocity (rad/s, world frame), set at wake-up.
    pub omega: Vec<Vec3>,
    /// Life-cycle state.
    pub state: Vec<FragmentState>,
    /// Simulation time at which the fragment woke (s), NaN while still.
    pub wake_time: Vec<f32>,
    /// Push acceleration (F_push / m) at the end of the last step, where the next step's
    /// push starts; NaN before the first step after wake-up.
    pub push: Vec<Vec3>,
    /// Highest centre height (world y, m) reached so far, tracked every step; the rest
    /// height while still.
    pub peak_y: Vec<f32>,
    /// Farthest distance (m) of the centre from its rest position so far, tracked every step.
    pub reach: Vec<f32>,
    /// Rotation accumulated since waking, ∫|ω| dt (rad), tracked every step.
    pub turned: Vec<f32>,
    /// Velocity (m/s) at the end of the first step at least [`Simulation::launch_after`]
    /// after waking: the direction it was thrown in. NaN until then.
    ///
    /// [`Simulation::launch_after`]: super::Simulation::launch_after
    pub launch: Vec<Vec3>,
    /// Touching the ground at the end of the last step (resting fragments do).
    pub grounded: Vec<bool>,
    /// Rest-pose vertices of all fragments, concatenated (for the torque rule and contact).
    pub points: Vec<Vec3>,
    /// Per fragment: start of its run in `points` (`len + 1` entries).
    pub point_start: Vec<u32>,
    /// The same points in clusters, for the lowest point in a pose (ground contact), made
    /// per fragment when first needed.
    pub clusters: Clusters,
}

impl Fragments {
    /// Number of fragments.
    pub fn len(&self) -> usize {
        self.mass.len()
    }

    /// True when there are no fragments.
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }

    /// Rest-pose vertices of fragment `i`.
    pub fn points_of(&self, i: usize) -> &[Vec3] {
        &self.points[self.point_start[i] as usize..self.point_start[i + 1] as usize]
    }

    /// Translation and rotation mapping fragment `i`'s rest-pose vertices to the current pose:
    /// `x = rotation · x_rest + translation`.
    #[inline]
    pub fn transform(&self, i: usize) -> (Vec3, Quat) {
        let q = self.rotation[i];
        (self.position[i] - q * self.rest_centre[i], q)
    }

    /// Number of fragments in `state`.
    pub fn count(&self, state: FragmentState) -> usize {
        self.state.iter().filter(|&&s| s == state).count()
    }

    /// Puts every fragment back in its rest pose, still.
    pub fn reset(&mut self) {
        self.position.clone_from(&self.rest_centre);
        self.velocity.iter_mut().for_each(|v| *v = Vec3::ZERO);
        self.rotation.iter_mut().for_each(|q| *q = Quat::IDENTITY);
        self.omega.iter_mut().for_each(|w| *w = Vec3::ZERO);
        self.state
            .iter_mut()
            .for_each(|s| *s = FragmentState::Still);
        self.wake_time.iter_mut().for_each(|t| *t = f32::NAN);
        self.push.iter_mut().for_each(|p| *p = Vec3::NAN);
        self.peak_y.clear();
        self.peak_y.extend(self.rest_centre.iter().map(|c| c.y));
        self.turned.iter_mut().for_each(|t| *t = 0.0);
        self.reach.iter_mut().for_each(|r| *r = 0.0);
        self.launch.iter_mut().for_each(|l| *l = Vec3::NAN);
        self.grounded.iter_mut().for_each(|g| *g = false);
    }
}

/// Lower bound on a fragment's mass, so that a zero-area fragment cannot divide by zero (kg).
const MIN_MASS: f32 = 1e-12;

impl Fragments {
    /// The fragments of `shapes` (rest pose) at rest, their masses from `params`' shell
    /// thickness and density (as [`Fragments::of_bodies`]).
    pub fn of_shapes<S: Borrow<FragmentShape>>(params: &BlastParams, shapes: &[S]) -> Self {
        Self::of_bodies(params, Bodies::of_shapes(shapes))
    }

    /// The fragments of `bodies` at rest, their masses from `params`' shell thickness and
    /// density. `bodies` must be well formed ([`Bodies::first_bad`]).
    pub fn of_bodies(params: &BlastParams, bodies: Bodies) -> Self {
        let Bodies {
            centre,
            normal,
            area,
            points,
            point_start,
        } = bodies;
        let n = area.len();
        let mut f = Self {
            mass: Vec::with_capacity(n),
            load: Vec::with_capacity(n),
            bound_radius: Vec::with_capacity(n),
            ..Self::default()
        };
        for i in 0..n {
            let mass = (area[i] * params.thickness * params.density).max(MIN_MASS);
            f.mass.push(mass);
            f.load.push(area[i] / mass);
            let run = &points[point_start[i] as usize..point_start[i + 1] as usize];
            f.bound_radius.push(
                run.iter()
                    .fold(0.0f32, |m, p| m.max((*p - centre[i]).length_squared()))
                    .sqrt(),
            );
        }
        f.rest_centre = centre;
        f.normal = normal;
        f.area = area;
        f.points = points;
        f.point_start = point_start;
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

    /// What the fragments were made of ([`Fragments::of_bodies`] of it makes them again).
    pub fn bodies(&self) -> Bodies {
        Bodies {
            centre: self.rest_centre.clone(),
            normal: self.normal.clone(),
            area: self.area.clone(),
            points: self.points.clone(),
            point_start: self.point_start.clone(),
        }
    }
}
