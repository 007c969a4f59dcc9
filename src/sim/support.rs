//! Whether a fragment lying on the ground could stand as it lies, and which way it falls when
//! it cannot (docs/method.md §4, rest).
//!
//! ```text
//!   pose: rotation q, centre of mass x (the shape's area-weighted centre)
//!   y(p)  = (q (p − c_rest)).y                 each rest point's height relative to x
//!   S     = { p : y(p) ≤ min y + tol }          the support: the points touching the ground,
//!           tol = SUPPORT_TOL × the fragment's bounding radius
//!   H     = convex hull of S projected on the ground (x, z), counter-clockwise, by gift
//!           wrapping over the points in their stored order (no storage: the GPU twin runs
//!           the same loops, shaders/fragments.wgsl `support_of`); points within
//!           HULL_EPS × the bounding radius of each other are one, and of a line are on it
//!   d     = min over the edges of H of the signed distance of x's projection to the edge's
//!           line (> 0 inside); a hull of one point: d = −|x − p| (horizontal)
//!   θ     = atan2(d, x.y − min y)               the toppling angle: the tilt about the nearest
//!           support edge that carries the centre past it; ≤ 0 when it is already past
//!   fall  = the outward normal of that edge (horizontal, unit); P = a point of the edge
//!   tipping: a piece that cannot stand turns about the line through P along a = ŷ × fall,
//!           at a pendulum's rate √(|g| / ρ), ρ = √(d² + height²), until another point lands:
//!           r = p − P,  u = r·fall,  y = r.y > tol:  lands at φ = atan2(y, u) ∈ (0, π);  the
//!           first landing, min φ, ends the turn (the support then holds P's edge and the new
//!           point: the next face of the piece's hull, lower than the last). A piece whose
//!           centre is over its support by less than STAND_ANGLE tips on where the landing
//!           is lower than where it lies (the roll's momentum carrying it over a marginal
//!           edge); otherwise it stays.
//! ```
//!
//! A shard balanced on an edge has a segment for its hull, whose two edges give d and −d: it
//! cannot stand. A flat piece lying on its face has its whole outline for H and stands.

use glam::{Quat, Vec2, Vec3};

/// The support's height tolerance, as a share of the fragment's bounding radius.
pub const SUPPORT_TOL: f32 = 0.05;
/// Most hull edges walked (a hull of more is cut short there: its angle is then an upper
/// bound, from the edges found).
pub const MAX_HULL_EDGES: u32 = 64;
/// Support points closer than this share of the bounding radius are one point, and one this
/// close to a hull edge's line is on it.
pub const HULL_EPS: f32 = 1e-4;
/// The least toppling angle of a pose that stands (rad): 10°.
pub const STAND_ANGLE: f32 = 10.0 * std::f32::consts::PI / 180.0;

/// A fragment's support in a pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Support {
    /// The toppling angle (rad): at least [`STAND_ANGLE`] for a pose that stands.
    pub angle: f32,
    /// The horizontal unit direction it falls towards (the nearest edge's outward normal).
    pub fall: Vec3,
    /// Distance from the centre of mass to that edge (m), > 0.
    pub lever: f32,
    /// A point of that edge relative to the centre of mass (m, world axes): the pivot.
    pub pivot: Vec3,
}

impl Support {
    /// True when the pose stands: the toppling angle is at least [`STAND_ANGLE`].
    pub fn stands(&self) -> bool {
        self.angle >= STAND_ANGLE
    }

    /// True when the centre of mass is not over the support (the toppling angle is ≤ 0):
    /// gravity tips the piece over.
    pub fn falls(&self) -> bool {
        self.angle <= 0.0
    }

    /// True when tipping by `angle` (rad) about the pivot edge lowers the centre of mass.
    pub fn lowers(&self, angle: f32) -> bool {
        let r = -self.pivot;
        let (u, y) = (r.dot(self.fall), r.y);
        let (sin, cos) = (libm::sinf(angle), libm::cosf(angle));
        -u * sin + y * cos < y * (1.0 - 1e-3)
    }

    /// The rate (rad/s) at which the piece tips over its nearest edge under `gravity`
    /// (m/s²): a pendulum's natural rate about the edge, √(|g| / ρ).
    pub fn tip_rate(&self, gravity: f32) -> f32 {
        (gravity.abs() / self.lever).sqrt()
    }

    /// The axis it tips about (unit, horizontal): ŷ × fall, so that the centre moves down
    /// towards `fall`.
    pub fn axis(&self) -> Vec3 {
        Vec3::Y.cross(self.fall)
    }

    /// The angle (rad) by which tipping about the pivot edge turns the piece (rest points
    /// `points` about `centre`, turned by `q`, reaching `bound` from it) until another point
    /// lands on the ground; infinite when none would. The support's own points (within the
    /// tolerance of the ground) are inside the edge but for rounding, and are not counted.
    pub fn landing(&self, points: &[Vec3], centre: Vec3, q: Quat, bound: f32) -> f32 {
        let tol = SUPPORT_TOL * bound;
        let mut first = f32::INFINITY;
        for &p in points {
            let r = q * (p - centre) - self.pivot;
            if r.y > tol {
                first = first.min(libm::atan2f(r.y, r.dot(self.fall)));
            }
        }
        first
    }
}

/// 2-D cross product in the ground plane: a.x b.z − a.z b.x (> 0: b is left of a).
#[inline]
fn cross(a: Vec2, b: Vec2) -> f32 {
    a.x * b.y - a.y * b.x
}

/// The support of a fragment with rest points `points` about rest centre `centre`, turned by
/// `q`, whose points reach `bound` from the centre (see the module doc). `None` without points.
pub fn support(points: &[Vec3], centre: Vec3, q: Quat, bound: f32) -> Option<Support> {
    let turned = |p: Vec3| q * (p - centre);
    let lowest = points
        .iter()
        .map(|&p| turned(p).y)
        .fold(f32::INFINITY, f32::min);
    if !lowest.is_finite() {
        return None;
    }
    let limit = lowest + SUPPORT_TOL * bound;
    // The support projected on the ground, relative to the centre of mass (which is at 0).
    let s: Vec<Vec2> = points
        .iter()
        .map(|&p| turned(p))
        .filter(|t| t.y <= limit)
        .map(|t| Vec2::new(t.x, t.z))
        .collect();
    let height = -lowest;
    Some(hull_support(&s, height, HULL_EPS * bound))
}

/// Directions of [`surely_stands`]'s inner polygon.
const INNER: usize = 16;

/// True when the support (points turned and filtered as for [`support_of_turned`]) surely
/// stands: the polygon of its extreme points in 16 directions, which lies inside its hull,
/// holds the centre of mass at least height × tan([`STAND_ANGLE`]) from every edge (so the
/// hull does too). A quick test for a piece lying on a face; false says nothing.
pub fn surely_stands(turned: &[Vec3], lowest: f32) -> bool {
    let need = -lowest * libm::tanf(STAND_ANGLE);
    let dirs: [Vec2; INNER] = std::array::from_fn(|k| {
        let a = std::f32::consts::TAU * k as f32 / INNER as f32;
        Vec2::new(libm::cosf(a), libm::sinf(a))
    });
    let mut best = [(f32::NEG_INFINITY, Vec2::ZERO); INNER];
    for t in turned {
        let p = Vec2::new(t.x, t.z);
        for (b, d) in best.iter_mut().zip(&dirs) {
            let along = d.dot(p);
            if along > b.0 {
                *b = (along, p);
            }
        }
    }
    let mut distinct = 0;
    for k in 0..INNER {
        let (a, b) = (best[k].1, best[(k + 1) % INNER].1);
        if a == b {
            continue;
        }
        distinct += 1;
        let e = b - a;
        let d = cross(e, -a) / e.length();
        if d.is_nan() || d < need {
            return false;
        }
    }
    distinct >= 3
}

/// [`support`] from the support's points already turned and filtered (`turned`: q (p − c)
/// within the tolerance of `lowest`, in any order), as the simulation gets them from its
/// clusters.
pub fn support_of_turned(turned: &[Vec3], lowest: f32, bound: f32) -> Support {
    let s: Vec<Vec2> = turned.iter().map(|t| Vec2::new(t.x, t.z)).collect();
    hull_support(&s, -lowest, HULL_EPS * bound)
}

/// [`support`] over the projected support points `s` (relative to the centre of mass's
/// projection) with the centre `height` above the lowest point; points closer than `eps` are
/// one point, and a point within `eps` of a line is on it (a mesh's near-coincident vertices
/// must not turn the walk inwards).
fn hull_support(s: &[Vec2], height: f32, eps: f32) -> Support {
    // The start: the least x, then the least z.
    let start = s
        .iter()
        .copied()
        .reduce(|a, b| if (b.x, b.y) < (a.x, a.y) { b } else { a })
        .unwrap_or(Vec2::ZERO);
    let eps2 = eps * eps;
    let mut best = (f32::INFINITY, Vec2::ZERO, start);
    let mut p = start;
    for _ in 0..MAX_HULL_EDGES {
        let mut next: Option<Vec2> = None;
        for &c in s {
            if (c - p).length_squared() <= eps2 {
                continue;
            }
            next = Some(match next {
                None => c,
                Some(q) => {
                    // c's signed distance from the line p→q (> 0: left of it).
                    let side = cross(q - p, c - p) / (q - p).length();
                    let longer = (c - p).length_squared() > (q - p).length_squared();
                    if side < -eps || (side <= eps && longer) {
                        c
                    } else {
                        q
                    }
                }
            });
        }
        let Some(q) = next else {
            break;
        };
        let e = q - p;
        let len = e.length();
        // Signed distance of the centre (the origin) to the line p→q, > 0 on the left.
        let d = cross(e, -p) / len;
        if d < best.0 {
            best = (d, Vec2::new(e.y, -e.x) / len, p);
        }
        p = q;
        if (p - start).length_squared() <= eps2 {
            break;
        }
    }
    if !best.0.is_finite() {
        // One point (or none): the centre is off it by its horizontal distance.
        let off = -start;
        let l = off.length();
        let fall = if l > 0.0 { off / l } else { Vec2::X };
        best = (-l, fall, start);
    }
    let (d, fall, pivot) = best;
    Support {
        angle: libm::atan2f(d, height.max(0.0)),
        fall: Vec3::new(fall.x, 0.0, fall.y),
        lever: libm::hypotf(d, height).max(1e-9),
        pivot: Vec3::new(pivot.x, -height, pivot.y),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(half: f32) -> Vec<Vec3> {
        let mut pts = vec![];
        for i in 0..=4 {
            for j in 0..=4 {
                let x = -half + half * 0.5 * i as f32;
                let z = -half + half * 0.5 * j as f32;
                pts.push(Vec3::new(x, 0.0, z));
            }
        }
        pts
    }

    #[test]
    fn a_flat_plate_lying_on_its_face_stands_with_the_angle_of_its_half_width() {
        // A 2 × 2 plate with its centre of mass 0.1 above it: θ = atan(1 / 0.1).
        let mut pts = square(1.0);
        pts.push(Vec3::new(0.0, 0.2, 0.0)); // a point above, off the support
        let centre = Vec3::new(0.0, 0.1, 0.0);
        let s = support(&pts, centre, Quat::IDENTITY, 1.5).unwrap();
        assert!((s.angle - (1.0f32).atan2(0.1)).abs() < 1e-5, "{s:?}");
        assert!(s.stands());
    }

    #[test]
    fn a_plate_on_its_edge_cannot_stand_and_falls_flat() {
        // A 2 × 2 plate 0.1 thick (two layers), turned 90° about x: it stands on a strip
        // 0.1 wide with its centre 1 up, atan(0.05) ≈ 3° from toppling.
        let mut pts = square(1.0);
        pts.extend(square(1.0).iter().map(|p| *p + Vec3::new(0.0, 0.1, 0.0)));
        let centre = Vec3::new(0.0, 0.05, 0.0);
        let q = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
        let s = support(&pts, centre, q, 1.5).unwrap();
        assert!((s.angle - 0.05f32.atan()).abs() < 1e-3, "{s:?}");
        assert!(!s.stands() && !s.falls());
        assert!(
            s.fall.x.abs() < 1e-5 && (s.fall.z.abs() - 1.0).abs() < 1e-5,
            "{s:?}"
        );
        // Tipping turns it about x until the far corner lands: about 90°, lower than on edge.
        let a = s.axis();
        assert!(a.y.abs() < 1e-6 && a.z.abs() < 1e-6, "{a:?}");
        let land = s.landing(&pts, centre, q, 1.5);
        assert!((land - std::f32::consts::FRAC_PI_2).abs() < 0.1, "{land}");
        assert!(s.lowers(land));
        let r = Quat::from_axis_angle(a, land) * q;
        let flat = support(&pts, centre, r, 1.5).unwrap();
        assert!(flat.stands(), "{flat:?}");
    }

    #[test]
    fn a_centre_past_the_edge_gives_a_negative_angle_and_the_fall_towards_it() {
        // A plate whose centre of mass hangs 2 beyond its +x edge (an L-shaped piece).
        let pts = square(1.0);
        let centre = Vec3::new(3.0, 0.5, 0.0);
        let s = support(&pts, centre, Quat::IDENTITY, 4.0).unwrap();
        assert!(s.angle < 0.0, "{s:?}");
        assert!((s.fall - Vec3::X).length() < 1e-5, "{s:?}");
        // About ŷ × x̂ = −ẑ: the centre (at +x of the pivot) moves down.
        let w = s.axis();
        assert!(w.cross(Vec3::new(2.0, 0.5, 0.0)).y < 0.0, "{w:?}");
        assert!(
            (s.pivot.x + 2.0).abs() < 1e-5 && (s.pivot.y + 0.5).abs() < 1e-5,
            "{s:?}"
        );
    }

    #[test]
    fn a_tilted_plate_rests_on_its_lower_edge_only() {
        // Tilted by 5° about z: only the low edge (within 2 % of the bound) supports it.
        let pts = square(1.0);
        let q = Quat::from_rotation_z(5f32.to_radians());
        let s = support(&pts, Vec3::ZERO, q, 1.5).unwrap();
        assert!(!s.stands(), "{s:?}");
    }

    #[test]
    fn the_quick_test_agrees_with_the_hull_where_it_answers() {
        let plate = square(1.0);
        for (tilt, centre) in [(0.0f32, 0.1f32), (0.0, 10.0), (3.0, 0.1), (90.0, 0.05)] {
            let q = Quat::from_rotation_z(tilt.to_radians());
            let c = Vec3::new(0.0, centre, 0.0);
            let s = support(&plate, c, q, 1.5).unwrap();
            let lowest = plate
                .iter()
                .map(|&p| (q * (p - c)).y)
                .fold(f32::INFINITY, f32::min);
            let turned: Vec<Vec3> = plate
                .iter()
                .map(|&p| q * (p - c))
                .filter(|t| t.y <= lowest + SUPPORT_TOL * 1.5)
                .collect();
            if surely_stands(&turned, lowest) {
                assert!(s.stands(), "{tilt}° {centre}: {s:?}");
            }
            assert_eq!(support_of_turned(&turned, lowest, 1.5), s);
        }
        // Lying flat, low: the quick test answers; a tall centre over it: too steep to stand.
        let flat: Vec<Vec3> = plate
            .iter()
            .map(|&p| p - Vec3::new(0.0, 0.1, 0.0))
            .collect();
        assert!(surely_stands(&flat, -0.1));
        let tall: Vec<Vec3> = plate
            .iter()
            .map(|&p| p - Vec3::new(0.0, 10.0, 0.0))
            .collect();
        assert!(!surely_stands(&tall, -10.0));
    }

    #[test]
    fn one_point_of_support_cannot_stand() {
        let pts = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.5, 1.0, 0.0)];
        let s = support(&pts, Vec3::new(0.1, 0.5, 0.0), Quat::IDENTITY, 1.0).unwrap();
        assert!(s.angle < 0.0 && !s.stands(), "{s:?}");
        assert!(support(&[], Vec3::ZERO, Quat::IDENTITY, 1.0).is_none());
    }
}
