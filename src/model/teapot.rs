//! The built-in scene: Newell's Utah teapot, tessellated from its 32 bicubic Bézier patches.
//!
//! Each patch maps the unit square to the surface through the cubic Bernstein basis:
//!
//! ```text
//!   P(u, v) = Σᵣ Σ꜀ Bᵣ(v) B꜀(u) Pᵣ꜀          r, c = 0..3 (row, column of control points)
//!   B₀(t) = (1−t)³   B₁(t) = 3t(1−t)²   B₂(t) = 3t²(1−t)   B₃(t) = t³
//!   n(u, v) = ∂P/∂u × ∂P/∂v  (normalised; outward for every patch of the data set)
//! ```
//!
//! Every patch is sampled on an (s+1) × (s+1) grid of (u, v) = (i/s, j/s) and each grid cell
//! becomes two triangles. Where a derivative vanishes (the lid's top and the bottom's centre,
//! where a whole row of control points is one point) the normal is taken a little way inside
//! the patch instead. Samples on patch borders are welded by position, so neighbouring patches
//! share vertices (no cracks) and seam normals are the average of the patches' normals; the
//! triangles that collapse at those poles are dropped, so the mesh has
//! `32 · 2 · s² − 8 · s` triangles (123,552 at the default s = 44, against the 124,008 faces of
//! the paper's model).
//!
//! The shell is open where the data set is open: the rim's inner edge, the lid's outer edge,
//! both ends of the handle, the spout's base and its tip. The handle and spout pierce the body
//! without being trimmed, as in the original.
//!
//! Placement: the data's Z-up coordinates become +Y up, scaled by [`TEAPOT_SCALE`] to metres,
//! so the teapot rests on y = 0 with its body axis on x = z = 0: 0.32 m from handle to spout,
//! 0.2 m body diameter, 0.158 m tall. The spout points to +X.

use crate::math::Length;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use glam::{DVec3, Vec2, Vec4};

use super::mesh::{Material, Mesh};
use super::teapot_data::{PATCHES, VERTICES};

/// Tessellation level of [`teapot_default`]: 123,552 triangles, the closest to the paper's
/// 124,008 faces.
pub const DEFAULT_SEGMENTS: u32 = 44;

/// Largest accepted tessellation level (4.2 M triangles).
pub const MAX_SEGMENTS: u32 = 256;

/// Metres per unit of the original data set.
pub const TEAPOT_SCALE: f64 = 0.05;

/// The teapot at [`DEFAULT_SEGMENTS`].
pub fn teapot_default() -> Mesh {
    teapot(DEFAULT_SEGMENTS)
}

/// The teapot with each patch cut into `segments × segments` quads (two triangles each).
///
/// One material (glazed white ceramic, double-sided because the shell is open) and one part
/// (part 0) for the whole teapot; no texture coordinates or vertex colours.
///
/// # Panics
/// When `segments` is 0 or above [`MAX_SEGMENTS`].
pub fn teapot(segments: u32) -> Mesh {
    assert!(
        (1..=MAX_SEGMENTS).contains(&segments),
        "teapot segments must be in 1..={MAX_SEGMENTS}, got {segments}"
    );
    let s = segments as usize;
    let side = s + 1;
    let basis: Vec<Basis> = (0..side).map(|i| Basis::at(i as f64 / s as f64)).collect();

    let mut positions: Vec<DVec3> = Vec::with_capacity(PATCHES.len() * side * side);
    let mut normal_sums: Vec<DVec3> = Vec::with_capacity(positions.capacity());
    let mut welder = Welder::new(1e-7);
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(PATCHES.len() * 2 * s * s);
    let mut ids = vec![0u32; side * side];
    let mut rows_u = vec![[DVec3::ZERO; 4]; side];
    let mut rows_du = vec![[DVec3::ZERO; 4]; side];

    for (_, patch) in &PATCHES {
        let ctrl = control_points(patch);
        // Row curves and their u-derivatives at every u sample: the v sums then cost 4 terms.
        for (i, b) in basis.iter().enumerate() {
            for r in 0..4 {
                rows_u[i][r] = b.value_sum(&ctrl[r]);
                rows_du[i][r] = b.derivative_sum(&ctrl[r]);
            }
        }
        for (j, bv) in basis.iter().enumerate() {
            for (i, bu) in basis.iter().enumerate() {
                let p = bv.value_sum(&rows_u[i]);
                let pu = bv.value_sum(&rows_du[i]);
                let pv = bv.derivative_sum(&rows_u[i]);
                let n = unit_normal(pu, pv)
                    .or_else(|| normal_inside(&ctrl, bu.t, bv.t))
                    .unwrap_or(DVec3::Y);
                let border = i == 0 || j == 0 || i == s || j == s;
                let id = if border {
                    welder.find_or_insert(p, positions.len() as u32)
                } else {
                    positions.len() as u32
                };
                if id as usize == positions.len() {
                    positions.push(p);
                    normal_sums.push(n);
                } else {
                    normal_sums[id as usize] += n;
                }
                ids[j * side + i] = id;
            }
        }
        for j in 0..s {
            for i in 0..s {
                let a = ids[j * side + i];
                let b = ids[j * side + i + 1];
                let c = ids[(j + 1) * side + i + 1];
                let d = ids[(j + 1) * side + i];
                for t in [[a, b, c], [a, c, d]] {
                    // Cells touching a pole collapse one of their triangles to a segment.
                    if t[0] != t[1] && t[1] != t[2] && t[2] != t[0] {
                        triangles.push(t);
                    }
                }
            }
        }
    }

    let n = positions.len();
    let tri_count = triangles.len();
    Mesh {
        positions: positions.iter().map(|p| p.as_vec3()).collect(),
        normals: normal_sums
            .iter()
            .map(|v| v.try_unit().unwrap_or(DVec3::Y).as_vec3())
            .collect(),
        uvs: vec![Vec2::ZERO; n],
        colors: vec![Vec4::ONE; n],
        triangles,
        triangle_material: vec![0; tri_count],
        triangle_part: vec![0; tri_count],
        materials: vec![Material {
            name: "teapot ceramic".to_owned(),
            base_color: Vec4::new(0.87, 0.84, 0.78, 1.0),
            base_color_texture: None,
            double_sided: true,
        }],
        textures: Vec::new(),
        has_uvs: false,
        has_colors: false,
        part_count: 1,
    }
}

/// Data coordinates (Z up) to world metres (+Y up, right-handed: (x, y, z) → (x, z, −y)).
fn to_world(v: [f32; 3]) -> DVec3 {
    DVec3::new(f64::from(v[0]), f64::from(v[2]), -f64::from(v[1])) * TEAPOT_SCALE
}

fn control_points(patch: &[u16; 16]) -> [[DVec3; 4]; 4] {
    let mut ctrl = [[DVec3::ZERO; 4]; 4];
    for (k, &index) in patch.iter().enumerate() {
        ctrl[k / 4][k % 4] = to_world(VERTICES[usize::from(index)]);
    }
    ctrl
}

/// The cubic Bernstein basis and its derivative at one parameter value.
#[derive(Clone, Copy)]
struct Basis {
    t: f64,
    value: [f64; 4],
    derivative: [f64; 4],
}

impl Basis {
    fn at(t: f64) -> Self {
        let s = 1.0 - t;
        Self {
            t,
            value: [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t],
            derivative: [
                -3.0 * s * s,
                3.0 * s * s - 6.0 * t * s,
                6.0 * t * s - 3.0 * t * t,
                3.0 * t * t,
            ],
        }
    }

    fn value_sum(&self, p: &[DVec3; 4]) -> DVec3 {
        p[0] * self.value[0] + p[1] * self.value[1] + p[2] * self.value[2] + p[3] * self.value[3]
    }

    fn derivative_sum(&self, p: &[DVec3; 4]) -> DVec3 {
        p[0] * self.derivative[0]
            + p[1] * self.derivative[1]
            + p[2] * self.derivative[2]
            + p[3] * self.derivative[3]
    }
}

/// `∂P/∂u × ∂P/∂v` normalised, or `None` where a derivative vanishes or the two are parallel.
fn unit_normal(pu: DVec3, pv: DVec3) -> Option<DVec3> {
    let (lu, lv) = (pu.norm(), pv.norm());
    let n = pu.cross(pv);
    // Relative tests: the surface's size does not matter, only the angle between tangents.
    if lu <= 1e-9 * lv || lv <= 1e-9 * lu || n.norm() <= 1e-9 * lu * lv {
        return None;
    }
    Some(n / n.norm())
}

/// The normal a small step inside the patch from (u, v): the limit of the normals around a pole.
fn normal_inside(ctrl: &[[DVec3; 4]; 4], u: f64, v: f64) -> Option<DVec3> {
    const STEP: f64 = 1e-4;
    let inward = |t: f64| if t < 0.5 { t + STEP } else { t - STEP };
    let (bu, bv) = (Basis::at(inward(u)), Basis::at(inward(v)));
    let rows = ctrl.map(|row| bu.value_sum(&row));
    let rows_du = ctrl.map(|row| bu.derivative_sum(&row));
    unit_normal(bv.value_sum(&rows_du), bv.derivative_sum(&rows))
}

/// Merges points closer than a tolerance: a hash grid whose cells are the tolerance wide,
/// searched in the 27 cells around a point so that neighbours across a cell wall are found.
struct Welder {
    cell: f64,
    cells: HashMap<[i64; 3], u32, BuildHasherDefault<CellHasher>>,
    points: Vec<(DVec3, u32)>,
}

impl Welder {
    fn new(tolerance: f64) -> Self {
        Self {
            cell: tolerance,
            cells: HashMap::default(),
            points: Vec::new(),
        }
    }

    /// The id of a stored point within the tolerance of `p`, else stores `p` under `new_id`.
    fn find_or_insert(&mut self, p: DVec3, new_id: u32) -> u32 {
        let key = (p / self.cell).floor().as_i64vec3().to_array();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let k = [key[0] + dx, key[1] + dy, key[2] + dz];
                    if let Some(&slot) = self.cells.get(&k) {
                        let (q, id) = self.points[slot as usize];
                        if q.dist(p) <= self.cell {
                            return id;
                        }
                    }
                }
            }
        }
        let slot = self.points.len() as u32;
        self.cells.entry(key).or_insert(slot);
        self.points.push((p, new_id));
        new_id
    }
}

/// A multiply-rotate hasher for small integer keys (the default SipHash is ten times slower
/// here and the keys are not attacker-controlled).
#[derive(Default)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        // `[i64; 3]` keys arrive here as 24 bytes: take them 8 at a time.
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_i64(&mut self, i: i64) {
        self.write_u64(i as u64);
    }

    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}
