//! Triangle primitives: their attributes read and checked, their triangles assembled from
//! the primitive's mode, and everything moved to world space.
//!
//! ```text
//!   p' = world · p          n' = normalize((M₃⁻¹)ᵀ · n)      (M₃: upper 3 × 3 of world)
//!   det M₃ < 0 (mirrored): each triangle's winding is reversed so it stays counter-clockwise
//! ```
//!
//! Normals are computed (area-weighted) where a primitive has none or only unusable ones.
//! Zero-area triangles are dropped and counted.

use glam::{DVec3, Mat3, Mat4, Vec2, Vec3, Vec4};
use gltf::json::accessor::ComponentType::{I16, I8, U16, U8};
use gltf::json::mesh::{Mode, Primitive, Semantic};
use gltf::json::validation::Checked;
use gltf::json::Root;

use super::accessor::{read_floats, read_indices, Floats};
use super::buffers::Buffers;
use super::error::{Component, LoadError, PrimitiveProblem};
use super::limits::{MAX_TRIANGLES, MAX_VERTICES};
use crate::model::mesh::Mesh;

/// Components allowed for COLOR_0 (glTF 2.0 core): floats, or normalised u8 and u16.
const COLOR: [Component; 3] = [
    Component::F32,
    Component::new(U8, true),
    Component::new(U16, true),
];

/// Components allowed for POSITION and TEXCOORD_0: floats, or 8 and 16-bit integers, signed
/// or not, normalised or not (core glTF has floats and normalised u8 and u16 texture
/// coordinates; KHR_mesh_quantization adds the rest, and for positions puts the
/// dequantisation scale and offset in the node's transform, which places them anyway).
const QUANTIZED: [Component; 9] = [
    Component::F32,
    Component::new(I8, false),
    Component::new(I8, true),
    Component::new(U8, false),
    Component::new(U8, true),
    Component::new(I16, false),
    Component::new(I16, true),
    Component::new(U16, false),
    Component::new(U16, true),
];

/// Components allowed for NORMAL: floats, or normalised i8 and i16 (KHR_mesh_quantization).
const NORMAL: [Component; 3] = [
    Component::F32,
    Component::new(I8, true),
    Component::new(I16, true),
];

/// A triangle primitive in world space, ready to be appended to the merged mesh.
pub(super) struct Placed {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Option<Vec<f32>>,
    colors: Option<Floats>,
    triangles: Vec<[u32; 3]>,
    /// Triangles in the source, before degenerate ones were dropped.
    pub source_triangles: usize,
    /// Zero-area triangles dropped.
    pub degenerate_triangles: usize,
    /// Whether the normals were computed from the faces.
    pub computed_normals: bool,
}

/// The attributes of a primitive as the file stores them, checked against each other.
struct Attributes {
    positions: Vec<Vec3>,
    normals: Option<Vec<f32>>,
    uvs: Option<Vec<f32>>,
    colors: Option<Floats>,
    indices: Vec<u32>,
}

/// Reads primitive `prim` (called `what` in messages) of a node placed at `world`, as
/// triangles of `mode`.
pub(super) fn place_primitive(
    buffers: &mut Buffers<'_>,
    root: &Root,
    prim: &Primitive,
    mode: Mode,
    what: &str,
    world: Mat4,
    warnings: &mut Vec<String>,
) -> Result<Placed, LoadError> {
    let Attributes {
        positions: local,
        normals,
        uvs,
        colors,
        indices,
    } = read_attributes(buffers, root, prim, what)?;
    let mut triangles = assemble(mode, &indices);
    drop(indices);
    let source_triangles = triangles.len();
    let positions = to_world(world, &local, what)?;
    triangles.retain(|&t| !is_degenerate(&local, t) && !has_no_area(&positions, t));
    drop(local);
    let degenerate_triangles = source_triangles - triangles.len();
    if Mat3::from_mat4(world).determinant() < 0.0 {
        for t in &mut triangles {
            t.swap(1, 2);
        }
    }
    let had_normals = normals.is_some();
    let (normals, computed_normals) = match normals.and_then(|n| normals_to_world(world, &n)) {
        Some(n) => (n, false),
        None => {
            if had_normals {
                warnings.push(format!(
                    "{what} has zero or invalid normals; they were recomputed from the faces"
                ));
            }
            (face_normals(&positions, &triangles), true)
        }
    };
    Ok(Placed {
        positions,
        normals,
        uvs,
        colors,
        triangles,
        source_triangles,
        degenerate_triangles,
        computed_normals,
    })
}

impl Placed {
    /// Moves the texture coordinates by `t` (the material's texture transform).
    pub fn transform_uvs(&mut self, t: glam::Affine2) {
        for uv in self.uvs.iter_mut().flat_map(|v| v.chunks_exact_mut(2)) {
            let moved = t.transform_point2(Vec2::new(uv[0], uv[1]));
            uv.copy_from_slice(&moved.to_array());
        }
    }

    /// Appends the primitive to `mesh`, its triangles with material slot `material` and
    /// part `part`; absent UVs become zero and absent colours white.
    pub fn append_to(self, mesh: &mut Mesh, material: u32, part: u32) {
        let base = mesh.positions.len() as u32;
        mesh.positions.extend_from_slice(&self.positions);
        mesh.normals.extend(self.normals);
        match self.uvs {
            Some(v) => {
                mesh.has_uvs = true;
                mesh.uvs
                    .extend(v.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])));
            }
            None => mesh.uvs.resize(mesh.positions.len(), Vec2::ZERO),
        }
        match self.colors {
            Some(c) => {
                mesh.has_colors = true;
                mesh.colors.extend(
                    c.values.chunks_exact(c.dims).map(|c| {
                        Vec4::new(c[0], c[1], c[2], if c.len() == 4 { c[3] } else { 1.0 })
                    }),
                );
            }
            None => mesh.colors.resize(mesh.positions.len(), Vec4::ONE),
        }
        let n = self.triangles.len();
        mesh.triangle_material
            .resize(mesh.triangle_material.len() + n, material);
        mesh.triangle_part
            .resize(mesh.triangle_part.len() + n, part);
        mesh.triangles
            .extend(self.triangles.iter().map(|t| t.map(|i| i + base)));
    }
}

/// Reads POSITION, NORMAL, TEXCOORD_0, COLOR_0 and the indices, and checks that they agree
/// on the number of vertices.
fn read_attributes(
    buffers: &mut Buffers<'_>,
    root: &Root,
    prim: &Primitive,
    what: &str,
) -> Result<Attributes, LoadError> {
    let attribute = |s: Semantic| prim.attributes.get(&Checked::Valid(s)).map(|i| i.value());
    let Some(pos) = attribute(Semantic::Positions) else {
        return Err(LoadError::Primitive {
            what: what.to_owned(),
            reason: PrimitiveProblem::NoPositions,
        });
    };
    let positions = read_positions(buffers, root, pos, what)?;
    let n = positions.len();
    let mut optional = |semantic: Semantic,
                        name: &'static str,
                        dims: &[usize],
                        components: &[Component]|
     -> Result<Option<Floats>, LoadError> {
        let Some(index) = attribute(semantic) else {
            return Ok(None);
        };
        let what_of = format!("{name} of {what}");
        let floats = read_floats(buffers, root, index, &what_of, dims, components)?;
        let len = floats.values.len() / floats.dims;
        if len != n {
            return Err(LoadError::Primitive {
                what: what.to_owned(),
                reason: PrimitiveProblem::CountMismatch {
                    attribute: name,
                    len,
                    positions: n,
                },
            });
        }
        Ok(Some(floats))
    };
    let normals = optional(Semantic::Normals, "NORMAL", &[3], &NORMAL)?;
    let uvs = optional(Semantic::TexCoords(0), "TEXCOORD_0", &[2], &QUANTIZED)?;
    let colors = optional(Semantic::Colors(0), "COLOR_0", &[3, 4], &COLOR)?;
    let indices = match prim.indices {
        Some(i) => read_checked_indices(buffers, root, i.value(), what, n)?,
        None => (0..n as u32).collect(),
    };
    Ok(Attributes {
        positions,
        normals: normals.map(|f| f.values),
        uvs: uvs.map(|f| f.values),
        colors,
        indices,
    })
}

/// Reads the POSITION accessor, which must be finite VEC3 (floats, or quantised integers).
fn read_positions(
    buffers: &mut Buffers<'_>,
    root: &Root,
    accessor: usize,
    what: &str,
) -> Result<Vec<Vec3>, LoadError> {
    let name = format!("POSITION of {what}");
    let positions = read_floats(buffers, root, accessor, &name, &[3], &QUANTIZED)?;
    if let Some(k) = positions.values.iter().position(|v| !v.is_finite()) {
        return Err(LoadError::NonFinite(format!(
            "{what}: vertex {} has a NaN or infinite position; the file is damaged, export it \
             again",
            k / 3
        )));
    }
    Ok(positions
        .values
        .chunks_exact(3)
        .map(Vec3::from_slice)
        .collect())
}

/// Reads an index accessor whose values must stay below `vertices`.
fn read_checked_indices(
    buffers: &mut Buffers<'_>,
    root: &Root,
    accessor: usize,
    what: &str,
    vertices: usize,
) -> Result<Vec<u32>, LoadError> {
    let indices = read_indices(buffers, root, accessor, &format!("indices of {what}"))?;
    if let Some((at, &value)) = indices
        .iter()
        .enumerate()
        .find(|(_, &v)| v as usize >= vertices)
    {
        return Err(LoadError::Primitive {
            what: what.to_owned(),
            reason: PrimitiveProblem::IndexOutOfRange {
                at,
                value,
                vertices,
            },
        });
    }
    Ok(indices)
}

/// The positions moved by `world`, which must keep them finite.
fn to_world(world: Mat4, local: &[Vec3], what: &str) -> Result<Vec<Vec3>, LoadError> {
    let placed: Vec<Vec3> = local.iter().map(|&p| world.transform_point3(p)).collect();
    if placed.iter().any(|p| !p.is_finite()) {
        return Err(LoadError::NonFinite(format!(
            "{what}: the node transforms move vertices to infinity; fix the scale of its nodes"
        )));
    }
    Ok(placed)
}

/// The normals (flattened xyz) moved by the inverse transpose of `world`, or `None` when any
/// of them has no direction.
fn normals_to_world(world: Mat4, normals: &[f32]) -> Option<Vec<Vec3>> {
    let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
    normals
        .chunks_exact(3)
        .map(|c| (normal_matrix * Vec3::new(c[0], c[1], c[2])).try_normalize())
        .collect()
}

/// Counts triangles and vertices of the primitives of `meshes` (one entry per instance) from
/// the accessor counts before any data is read, so an oversized scene is refused before it is
/// allocated.
pub(super) fn check_size(
    root: &Root,
    meshes: impl Iterator<Item = usize>,
) -> Result<(), LoadError> {
    let (mut triangles, mut vertices) = (0u64, 0u64);
    for mesh in meshes {
        for prim in &root.meshes[mesh].primitives {
            let Some(pos) = prim.attributes.get(&Checked::Valid(Semantic::Positions)) else {
                continue;
            };
            let count = |i: usize| root.accessors.get(i).map_or(0, |a| a.count.0);
            let n = count(pos.value());
            let k = prim.indices.map_or(n, |i| count(i.value()));
            triangles += match prim.mode {
                Checked::Valid(Mode::Triangles) => k / 3,
                Checked::Valid(Mode::TriangleStrip | Mode::TriangleFan) => k.saturating_sub(2),
                _ => 0,
            };
            vertices += n;
        }
    }
    if triangles > MAX_TRIANGLES as u64 || vertices > MAX_VERTICES as u64 {
        return Err(LoadError::TooManyTriangles {
            triangles,
            vertices,
        });
    }
    Ok(())
}

/// The triangles of a primitive of `mode` over `indices` (glTF 2.0 §3.7.2.1: strips alternate
/// their winding so every triangle keeps the first one's orientation; fans pivot on the first
/// vertex).
fn assemble(mode: Mode, indices: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::TriangleStrip => (0..indices.len().saturating_sub(2))
            .map(|i| {
                let (a, b, c) = (indices[i], indices[i + 1], indices[i + 2]);
                if i % 2 == 0 {
                    [a, b, c]
                } else {
                    [b, a, c]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..indices.len().saturating_sub(1))
            .map(|i| [indices[i], indices[i + 1], indices[0]])
            .collect(),
        _ => indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
    }
}

/// Whether a triangle of the source data has a repeated corner or no area: |ab × ac| ≤ 10⁻¹²
/// of its longest edge squared, in f64, where products of f32 coordinates are exact, so
/// collinear corners are caught and slivers of real area are kept.
fn is_degenerate(p: &[Vec3], t: [u32; 3]) -> bool {
    if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
        return true;
    }
    let [a, b, c] = t.map(|i| p[i as usize].as_dvec3());
    let (ab, ac, bc): (DVec3, DVec3, DVec3) = (b - a, c - a, c - b);
    let longest = ab
        .length_squared()
        .max(ac.length_squared())
        .max(bc.length_squared());
    ab.cross(ac).length_squared() <= 1e-24 * longest * longest
}

/// Whether a placed triangle lost its area to the transform (a zero scale, say).
fn has_no_area(p: &[Vec3], t: [u32; 3]) -> bool {
    let [a, b, c] = t.map(|i| p[i as usize]);
    (b - a).cross(c - a) == Vec3::ZERO
}

/// Area-weighted vertex normals (+Y for vertices no triangle uses).
fn face_normals(p: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut acc = vec![Vec3::ZERO; p.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| p[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in t {
            acc[i as usize] += n;
        }
    }
    acc.into_iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::Y))
        .collect()
}
