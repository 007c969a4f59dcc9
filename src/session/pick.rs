//! Picking: which point of the unbroken model a ray through the view hits first.

use glam::Vec3;

use crate::fracture::Fractured;

/// Where a ray meets the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray (in units of the ray direction's length).
    pub distance: f32,
    /// The point hit (world, m).
    pub point: Vec3,
    /// The triangle's unit normal (by its winding).
    pub normal: Vec3,
}

/// The rest-pose triangle of `model` that the ray from `origin` along `dir` hits first
/// (Möller–Trumbore per triangle), if any.
pub fn pick(model: &Fractured, origin: Vec3, dir: Vec3) -> Option<Hit> {
    let r = &model.render;
    let mut best: Option<Hit> = None;
    for t in r.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| r.positions[i as usize]);
        let (e1, e2) = (b - a, c - a);
        let p = dir.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-12 {
            continue;
        }
        let inv = 1.0 / det;
        let s = origin - a;
        let u = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = s.cross(e1);
        let v = dir.dot(q) * inv;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        let dist = e2.dot(q) * inv;
        if dist > 0.0 && best.is_none_or(|b| dist < b.distance) {
            best = Some(Hit {
                distance: dist,
                point: origin + dir * dist,
                normal: e1.cross(e2).normalize_or_zero(),
            });
        }
    }
    best
}
