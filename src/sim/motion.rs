//! The motion law of docs/method.md §4.2–4.3 one fragment at a time, as `Simulation::step`
//! applies it and `shaders/fragments.wgsl` mirrors it: the translation under push, drag and
//! gravity (exact drag, sub-steps), the speed cap, and the ground contact with its rest
//! rule. [`Contact`] is the one place the contact's coefficients are derived from the
//! parameters; the GPU's `Law` block is filled from it.

use glam::{Quat, Vec3};

use super::lowest::Clusters;
use super::params::BlastParams;
use super::support::{support_of_turned, surely_stands, SUPPORT_TOL};
use crate::math::{unit_quat, Length};

/// Largest relative change of speed the drag may make within one fragment sub-step
/// (k/m)·|v|·dt; steps where it would be larger are split (up to [`MAX_SUBSTEPS`]).
pub const DRAG_STEP: f32 = 0.05;
/// Most sub-steps per step.
pub const MAX_SUBSTEPS: u32 = 64;
/// Speeds (m/s) and spin rates (rad/s) are capped here: hostile parameters give absurd but
/// finite motion, never an infinity or NaN.
pub const MAX_SPEED: f32 = 1e6;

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
pub(super) fn translate(
    x: &mut Vec3,
    v: &mut Vec3,
    h: f32,
    pa: Vec3,
    pb: Vec3,
    gravity: Vec3,
    beta: f32,
) {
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
pub(super) fn drag(v: Vec3, beta: f32, t: f32) -> Vec3 {
    let s = 1.0 + beta * v.norm() * t;
    if s.is_finite() {
        v / s
    } else {
        Vec3::ZERO
    }
}

/// `v` with its length capped at [`MAX_SPEED`]; NaN becomes zero.
#[inline]
pub(super) fn clamp_length(v: Vec3) -> Vec3 {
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The ground's height (m), `None` without a ground.
    pub ground: Option<f32>,
    /// Bounce: the share of the normal speed kept.
    pub restitution: f32,
    /// Coulomb friction coefficient.
    pub friction: f32,
    /// Spin decay rate in contact (1/s).
    pub spin_damping: f32,
    /// A piece slower than this (m/s) may come to rest.
    pub rest_speed: f32,
    /// A push (acceleration) below this lets a slow piece come to rest: half of gravity.
    pub rest_accel: f32,
    /// Gravity's pull towards the ground (m/s², ≥ 0), which tips a piece that cannot stand;
    /// without it (or with `topple` off: 0) every slow piece rests where it is.
    pub gravity: f32,
}

impl Contact {
    /// The contact law of parameters `p`.
    pub fn of(p: &BlastParams) -> Self {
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
    pub(super) fn resolve(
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
pub(super) struct Body<'a> {
    pub i: usize,
    pub points: &'a [Vec3],
    pub centre: Vec3,
    pub bound: f32,
    pub lowest: f32,
}
