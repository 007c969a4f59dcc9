//! The geometry of one fragment as the simulation sees it (docs/method.md §4, Step 1).
//!
//! ```text
//! area-weighted centre   c = Σ Aᵢ gᵢ / Σ Aᵢ          (gᵢ: centroid of triangle i)
//! principal normal       n = normalise(Σ Aᵢ nᵢ)      (fallback: any axis when the sum vanishes)
//! mass                   m = density × thickness × Σ Aᵢ   (thin shell)
//! ```

use std::borrow::Borrow;

use crate::math::Length;
use glam::Vec3;

/// The outer surface of one fragment, in rest pose (world space, metres).
///
/// Only the outer (original) surface belongs here: the principal normal and the shell mass
/// are defined on it. Inner and side faces made by the fracture are rendering detail.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FragmentShape {
    /// Vertex positions.
    pub vertices: Vec<Vec3>,
    /// Triangles indexing `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// What the simulation derives from a [`FragmentShape`] once, at set-up.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeProps {
    /// Area-weighted centre of the surface (m).
    pub centre: Vec3,
    /// Area-weighted mean unit normal.
    pub normal: Vec3,
    /// Surface area (m²).
    pub area: f32,
}

impl FragmentShape {
    /// Area-weighted centre, principal normal and area.
    ///
    /// A shape with zero area (no triangles, or only degenerate ones) gets the vertex mean as
    /// centre, +Y as normal and area 0.
    pub fn props(&self) -> ShapeProps {
        let mut area = 0.0f64;
        let mut weighted = glam::DVec3::ZERO;
        let mut normal = Vec3::ZERO;
        let v = &self.vertices;
        for t in &self.triangles {
            let (a, b, c) = (v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]);
            let n2 = (b - a).cross(c - a); // 2 × area × unit normal
                                           // The square root as the machine's instruction: glam's (libm's) is a software
                                           // one in wasm, and both are correctly rounded, so the value is the same.
            let ai = 0.5 * f64::from(n2.length_squared().sqrt());
            area += ai;
            weighted += ai * ((a + b + c) / 3.0).as_dvec3();
            normal += n2;
        }
        let centre = if area > 0.0 {
            (weighted / area).as_vec3()
        } else if self.vertices.is_empty() {
            Vec3::ZERO
        } else {
            self.vertices.iter().copied().sum::<Vec3>() / self.vertices.len() as f32
        };
        ShapeProps {
            centre,
            normal: normal.try_unit().unwrap_or(Vec3::Y),
            area: area as f32,
        }
    }
}

/// What the simulation keeps of every fragment's shape: its [`ShapeProps`] and its vertices
/// (the triangles serve only for the props). A few percent of the shapes' size for a big
/// model: a simulation stepped on another thread is made from this.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bodies {
    /// Per fragment: area-weighted centre (m).
    pub centre: Vec<Vec3>,
    /// Per fragment: principal normal (unit).
    pub normal: Vec<Vec3>,
    /// Per fragment: outer surface area (m²).
    pub area: Vec<f32>,
    /// Rest-pose vertices of all fragments, concatenated.
    pub points: Vec<Vec3>,
    /// Per fragment: start of its run in `points` (`len + 1` entries, the first 0).
    pub point_start: Vec<u32>,
}

impl Bodies {
    /// The bodies of `shapes`, in order.
    pub fn of_shapes<S: Borrow<FragmentShape>>(shapes: &[S]) -> Self {
        let mut b = Self {
            point_start: vec![0],
            ..Self::default()
        };
        for s in shapes {
            let s = s.borrow();
            let props = s.props();
            b.centre.push(props.centre);
            b.normal.push(props.normal);
            b.area.push(props.area);
            b.points.extend_from_slice(&s.vertices);
            b.point_start.push(b.points.len() as u32);
        }
        b
    }

    /// Number of fragments.
    pub fn len(&self) -> usize {
        self.area.len()
    }

    /// True when there are no fragments.
    pub fn is_empty(&self) -> bool {
        self.area.is_empty()
    }

    /// The first fragment that is not well formed: a centre, normal, area or vertex that is
    /// not finite, a negative area; `Err` with a message when the arrays do not fit together
    /// (lengths, a run of points out of order or past the end).
    pub fn first_bad(&self) -> Result<Option<usize>, &'static str> {
        let n = self.area.len();
        if self.centre.len() != n || self.normal.len() != n || self.point_start.len() != n + 1 {
            return Err("the fragments' arrays differ in length");
        }
        if self.point_start[0] != 0 || self.point_start[n] as usize != self.points.len() {
            return Err("the fragments' points do not start at 0 and end at the last point");
        }
        if self.point_start.windows(2).any(|w| w[0] > w[1]) {
            return Err("a fragment's points end before they start");
        }
        Ok((0..n).find(|&i| {
            let run = &self.points[self.point_start[i] as usize..self.point_start[i + 1] as usize];
            !(self.centre[i].is_finite()
                && self.normal[i].is_finite()
                && self.area[i].is_finite()
                && self.area[i] >= 0.0
                && run.iter().all(|p| p.is_finite()))
        }))
    }
}

impl FragmentShape {
    /// `count` small square plates (2 cm, two triangles each) facing outward on shells of
    /// radius 0.10–0.25 m around the origin, spread by a golden-angle spiral: a synthetic
    /// fragment cloud for benchmarks and scale tests.
    pub fn plate_cloud(count: usize) -> Vec<FragmentShape> {
        (0..count)
            .map(|i| {
                let t = i as f32 / count.max(1) as f32;
                let dir = glam::Quat::from_euler(
                    glam::EulerRot::YXZ,
                    i as f32 * 2.399,
                    (2.0 * t - 1.0).asin(),
                    0.0,
                ) * Vec3::X;
                let c = dir * (0.1 + 0.15 * ((i * 7919) % 101) as f32 / 100.0);
                let u = dir.any_orthonormal_vector() * 0.01;
                let v = dir.cross(u);
                FragmentShape {
                    vertices: vec![c - u - v, c + u - v, c + u + v, c - u + v],
                    triangles: vec![[0, 1, 2], [0, 2, 3]],
                }
            })
            .collect()
    }
}
