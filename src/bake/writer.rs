//! The glTF document a bake writes: materials, one mesh and node per fragment, the
//! animation's channels, the buffer views, written as `.glb` (plain, or compressed with
//! `compact`).

use super::{compact, BakeStats, Track};
use crate::fracture::RenderMesh;
use crate::model::Material;
use crate::scene::Scene;
use glam::{Vec3, Vec4};
use gltf::json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::animation::{Interpolation, Property};
use json::buffer::{Stride, Target};
use json::material::{PbrBaseColorFactor, StrengthFactor};
use json::mesh::{Mode, Semantic};
use json::scene::UnitQuaternion;
use json::validation::{Checked, USize64};
use json::{Extras, Index};
use std::collections::{BTreeMap, HashMap};

/// Vertex colours within this of white in every channel count as white (no COLOR_0).
const COLOR_TOLERANCE: f32 = 1.0 / 512.0;

/// Binary data of one buffer view, grown 4 bytes at a time.
#[derive(Default)]
struct View {
    bytes: Vec<u8>,
}

impl View {
    fn floats(&mut self, xs: &[f32]) -> usize {
        let at = self.bytes.len();
        for x in xs {
            self.bytes.extend_from_slice(&x.to_le_bytes());
        }
        at
    }

    fn pad(&mut self) {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
    }
}

/// Views, in buffer order.
pub(super) const V_POSITION: usize = 0;
pub(super) const V_NORMAL: usize = 1;
pub(super) const V_COLOR: usize = 2;
pub(super) const V_INDEX: usize = 3;
pub(super) const V_ANIM: usize = 4;
pub(super) const VIEW_COUNT: usize = 5;

/// One primitive's vertices (xyz, xyz, rgba per vertex) and triangle list.
struct Geometry {
    positions: Vec<f32>,
    normals: Vec<f32>,
    colors: Vec<f32>,
    indices: Vec<u32>,
}

/// The file being built: the typed glTF root and the binary data of each view.
#[derive(Default)]
pub(super) struct Writer {
    root: json::Root,
    views: [View; VIEW_COUNT],
    /// Each accessor's view; its `bufferView` index is set once the written views are known.
    accessor_views: Vec<usize>,
    /// Whether the file will be compact: triangles are then put in vertex-cache order,
    /// which the meshopt codecs compress best, and those that quantisation flattens dropped.
    compact: bool,
    /// The compact file's position scale S (see `compact`).
    position_scale: f32,
}

impl Writer {
    /// An empty document, written compressed when `compact`.
    pub(super) fn new(compact: bool) -> Self {
        Self {
            compact,
            ..Self::default()
        }
    }

    /// Writes every section; returns the counts.
    pub(super) fn write(
        &mut self,
        scene: &Scene,
        times: &[f32],
        translation: &[Track<3>],
        rotation: &[Track<4>],
    ) -> BakeStats {
        let fr = &scene.fractured;
        let mut stats = BakeStats {
            nodes: fr.fragments.len(),
            ..BakeStats::default()
        };
        self.root.asset.generator = Some("blastfield".to_owned());
        self.materials(&fr.materials);
        let meshes = self.meshes(scene, &mut stats);
        self.nodes(&scene.sim.fragments().rest_centre, &meshes);
        self.animation(times, translation, rotation, &mut stats);
        self.buffer_views();
        stats
    }

    /// An accessor into `view` at byte `offset`; its `bufferView` is filled in by
    /// [`Writer::buffer_views`].
    fn accessor(
        &mut self,
        view: usize,
        offset: usize,
        component: ComponentType,
        count: usize,
        kind: Type,
        bounds: Option<(&[f32], &[f32])>,
    ) -> Index<json::Accessor> {
        self.accessor_views.push(view);
        self.root.push(json::Accessor {
            buffer_view: None,
            byte_offset: Some(USize64::from(offset)),
            count: USize64::from(count),
            component_type: Checked::Valid(GenericComponentType(component)),
            extensions: None,
            extras: Extras::default(),
            type_: Checked::Valid(kind),
            min: bounds.map(|(lo, _)| json::Value::from(lo)),
            max: bounds.map(|(_, hi)| json::Value::from(hi)),
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// Appends `xs` to `view` and returns a float accessor over them.
    fn floats(
        &mut self,
        view: usize,
        xs: &[f32],
        kind: Type,
        bounds: Option<(&[f32], &[f32])>,
    ) -> Index<json::Accessor> {
        let offset = self.views[view].floats(xs);
        let count = xs.len() / kind.multiplicity();
        self.accessor(view, offset, ComponentType::F32, count, kind, bounds)
    }

    /// Appends a triangle list, 16-bit when `vertices` allow it, and returns its accessor.
    fn indices(&mut self, indices: &[u32], vertices: usize) -> Index<json::Accessor> {
        let view = &mut self.views[V_INDEX];
        let offset = view.bytes.len();
        let component = if vertices <= usize::from(u16::MAX) {
            for &x in indices {
                view.bytes.extend_from_slice(&(x as u16).to_le_bytes());
            }
            ComponentType::U16
        } else {
            for &x in indices {
                view.bytes.extend_from_slice(&x.to_le_bytes());
            }
            ComponentType::U32
        };
        view.pad();
        self.accessor(
            V_INDEX,
            offset,
            component,
            indices.len(),
            Type::Scalar,
            None,
        )
    }

    /// The source materials and the interior one, in the fracture's order: base colour factor,
    /// no metal, roughness 0.8, double-sidedness.
    fn materials(&mut self, materials: &[Material]) {
        for m in materials {
            let b = m.base_color.clamp(Vec4::ZERO, Vec4::ONE);
            self.root.push(json::Material {
                name: Some(m.name.clone()),
                pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                    base_color_factor: PbrBaseColorFactor(b.to_array()),
                    metallic_factor: StrengthFactor(0.0),
                    roughness_factor: StrengthFactor(0.8),
                    ..Default::default()
                },
                double_sided: m.double_sided,
                ..Default::default()
            });
        }
    }

    /// One mesh per fragment that keeps a triangle, named after it; `None` for the others.
    fn meshes(&mut self, scene: &Scene, stats: &mut BakeStats) -> Vec<Option<Index<json::Mesh>>> {
        let fr = &scene.fractured;
        let rm = &fr.render;
        let centres = &scene.sim.fragments().rest_centre;
        // Colours interpolated across cut triangles drift from white by rounding: only a
        // visible difference (beyond 8-bit precision) makes the file carry COLOR_0.
        let with_colors = rm
            .colors
            .iter()
            .any(|c| (*c - Vec4::ONE).abs().max_element() > COLOR_TOLERANCE);
        let mut merged = HashMap::new();
        let mut meshes = Vec::with_capacity(fr.fragments.len());
        if self.compact {
            self.position_scale =
                compact::position_scale(fr.fragments.iter().enumerate().flat_map(|(i, frag)| {
                    rm.indices[frag.indices.start as usize..frag.indices.end as usize]
                        .iter()
                        .map(move |&v| rm.positions[v as usize] - centres[i])
                }));
        }
        for (i, frag) in fr.fragments.iter().enumerate() {
            let triangles = &rm.indices[frag.indices.start as usize..frag.indices.end as usize];
            let mut primitives = Vec::new();
            for (material, corners) in by_material(rm, triangles) {
                let Some(mut g) = merge(rm, &corners, centres[i], with_colors, &mut merged) else {
                    continue;
                };
                if self.compact {
                    let Some(ordered) = cache_order(g, self.position_scale) else {
                        continue;
                    };
                    g = ordered;
                }
                stats.vertices += g.positions.len() / 3;
                stats.triangles += g.indices.len() / 3;
                primitives.push(self.primitive(material, &g, with_colors));
            }
            meshes.push((!primitives.is_empty()).then(|| {
                self.root.push(json::Mesh {
                    extensions: None,
                    extras: Extras::default(),
                    name: Some(format!("fragment_{i}")),
                    primitives,
                    weights: None,
                })
            }));
        }
        meshes
    }

    /// A triangle primitive: POSITION (with min/max), NORMAL, COLOR_0 if `with_colors`, indices.
    fn primitive(
        &mut self,
        material: u32,
        g: &Geometry,
        with_colors: bool,
    ) -> json::mesh::Primitive {
        let (lo, hi) = bounds3(&g.positions);
        let position = self.floats(V_POSITION, &g.positions, Type::Vec3, Some((&lo, &hi)));
        let normal = self.floats(V_NORMAL, &g.normals, Type::Vec3, None);
        let mut attributes = BTreeMap::from([
            (Checked::Valid(Semantic::Positions), position),
            (Checked::Valid(Semantic::Normals), normal),
        ]);
        if with_colors {
            let color = self.floats(V_COLOR, &g.colors, Type::Vec4, None);
            attributes.insert(Checked::Valid(Semantic::Colors(0)), color);
        }
        json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Extras::default(),
            indices: Some(self.indices(&g.indices, g.positions.len() / 3)),
            material: Some(Index::new(material)),
            mode: Checked::Valid(Mode::Triangles),
            targets: None,
        }
    }

    /// One node per fragment at its rest pose (translation: the rest centre, identity
    /// rotation), named `fragment_N`, and the scene `blast` holding them all.
    fn nodes(&mut self, centres: &[Vec3], meshes: &[Option<Index<json::Mesh>>]) {
        let nodes = meshes
            .iter()
            .enumerate()
            .map(|(i, &mesh)| {
                self.root.push(json::Node {
                    name: Some(format!("fragment_{i}")),
                    translation: Some(centres[i].to_array()),
                    rotation: Some(UnitQuaternion::default()),
                    mesh,
                    ..Default::default()
                })
            })
            .collect();
        let scene = self.root.push(json::Scene {
            extensions: None,
            extras: Extras::default(),
            name: Some("blast".to_owned()),
            nodes,
        });
        self.root.scene = Some(scene);
    }

    /// The animation `blast`: per fragment, a LINEAR translation and rotation channel unless
    /// the value never changes; none at all when nothing moves.
    fn animation(
        &mut self,
        times: &[f32],
        translation: &[Track<3>],
        rotation: &[Track<4>],
        stats: &mut BakeStats,
    ) {
        // One input accessor per distinct key list, shared by the channels that use it.
        let mut inputs = HashMap::new();
        let mut channels = Vec::new();
        let mut samplers = Vec::new();
        for (i, (moves, turns)) in translation.iter().zip(rotation).enumerate() {
            let node = Index::new(i as u32);
            let tracks = [
                (
                    &moves.keys,
                    moves.values.concat(),
                    Property::Translation,
                    Type::Vec3,
                ),
                (
                    &turns.keys,
                    turns.values.concat(),
                    Property::Rotation,
                    Type::Vec4,
                ),
            ];
            let constant = [moves.constant(), turns.constant()];
            for ((keys, values, path, kind), constant) in tracks.into_iter().zip(constant) {
                if constant {
                    continue;
                }
                let input = *inputs.entry(keys.clone()).or_insert_with(|| {
                    let t: Vec<f32> = keys.iter().map(|&k| times[k as usize]).collect();
                    let bounds = ([t[0]], [t[t.len() - 1]]);
                    self.floats(V_ANIM, &t, Type::Scalar, Some((&bounds.0, &bounds.1)))
                });
                let output = self.floats(V_ANIM, &values, kind, None);
                stats.keys += keys.len();
                stats.channels += 1;
                let sampler = Index::push(
                    &mut samplers,
                    json::animation::Sampler {
                        extensions: None,
                        extras: Extras::default(),
                        input,
                        interpolation: Checked::Valid(Interpolation::Linear),
                        output,
                    },
                );
                channels.push(json::animation::Channel {
                    sampler,
                    target: json::animation::Target {
                        extensions: None,
                        extras: Extras::default(),
                        node,
                        path: Checked::Valid(path),
                    },
                    extensions: None,
                    extras: Extras::default(),
                });
            }
        }
        if !channels.is_empty() {
            self.root.push(json::Animation {
                extensions: None,
                extras: Extras::default(),
                channels,
                name: Some("blast".to_owned()),
                samplers,
            });
        }
    }

    /// The one buffer and a view per non-empty slot, in slot order (a view needs ≥ 1 byte);
    /// points each accessor at its view.
    fn buffer_views(&mut self) {
        let buffer = Index::push(
            &mut self.root.buffers,
            json::Buffer {
                byte_length: USize64(0),
                name: None,
                uri: None,
                extensions: None,
                extras: Extras::default(),
            },
        );
        let mut offset = 0usize;
        let mut index = [None; VIEW_COUNT];
        for (slot, view) in self.views.iter_mut().enumerate() {
            view.pad();
            let len = view.bytes.len();
            if len == 0 {
                continue;
            }
            let (stride, target) = match slot {
                V_POSITION | V_NORMAL => (Some(12), Some(Target::ArrayBuffer)),
                V_COLOR => (Some(16), Some(Target::ArrayBuffer)),
                V_INDEX => (None, Some(Target::ElementArrayBuffer)),
                _ => (None, None),
            };
            index[slot] = Some(self.root.push(json::buffer::View {
                buffer,
                byte_length: USize64::from(len),
                byte_offset: Some(USize64::from(offset)),
                byte_stride: stride.map(Stride),
                name: None,
                target: target.map(Checked::Valid),
                extensions: None,
                extras: Extras::default(),
            }));
            offset += len;
        }
        self.root.buffers[buffer.value()].byte_length = USize64::from(offset);
        for (accessor, &slot) in self.root.accessors.iter_mut().zip(&self.accessor_views) {
            accessor.buffer_view = index[slot];
        }
    }

    /// The compact GLB: the same root and views, quantised and meshopt-compressed.
    pub(super) fn compact_glb(self) -> Vec<u8> {
        let parts: Vec<&[u8]> = self.views.iter().map(|v| v.bytes.as_slice()).collect();
        compact::glb(self.root, &parts, &self.accessor_views, self.position_scale)
    }

    /// The GLB container around the serialised root and the buffer views.
    pub(super) fn glb(self) -> Vec<u8> {
        let json = json::serialize::to_vec(&self.root)
            .expect("a root holding only valid enumerations serialises");
        let parts: Vec<&[u8]> = self.views.iter().map(|v| v.bytes.as_slice()).collect();
        crate::model::glb::write(&json, &parts)
    }
}

/// A fragment's triangles grouped by the material of their first corner, in material order.
fn by_material(rm: &RenderMesh, triangles: &[u32]) -> Vec<(u32, Vec<u32>)> {
    let mut groups: Vec<(u32, Vec<u32>)> = Vec::new();
    for t in triangles.chunks_exact(3) {
        let m = rm.material[t[0] as usize];
        match groups.iter_mut().find(|(mm, _)| *mm == m) {
            Some((_, list)) => list.extend_from_slice(t),
            None => groups.push((m, t.to_vec())),
        }
    }
    groups.sort_by_key(|(m, _)| *m);
    groups
}

/// One primitive's vertices relative to the fragment centre `c`, corners merged on the
/// attributes the file carries (position, unit normal, colour when `with_colors`); triangles
/// that merging made degenerate are dropped. `None` when no triangle is left. `merged` is
/// scratch space, reused between calls.
fn merge(
    rm: &RenderMesh,
    corners: &[u32],
    c: Vec3,
    with_colors: bool,
    merged: &mut HashMap<[u32; 10], u32>,
) -> Option<Geometry> {
    merged.clear();
    let mut pos: Vec<f32> = Vec::new();
    let mut nrm: Vec<f32> = Vec::new();
    let mut col: Vec<f32> = Vec::new();
    let mut local: Vec<u32> = Vec::with_capacity(corners.len());
    for &v in corners {
        let v = v as usize;
        let p = rm.positions[v] - c;
        let nn = rm.normals[v].try_normalize().unwrap_or(Vec3::Y);
        let cc = if with_colors {
            rm.colors[v].clamp(Vec4::ZERO, Vec4::ONE)
        } else {
            Vec4::ONE
        };
        let mut key = [0u32; 10];
        let values = p
            .to_array()
            .into_iter()
            .chain(nn.to_array())
            .chain(cc.to_array());
        for (dst, x) in key.iter_mut().zip(values) {
            *dst = x.to_bits();
        }
        let next = (pos.len() / 3) as u32;
        let id = *merged.entry(key).or_insert_with(|| {
            pos.extend_from_slice(&p.to_array());
            nrm.extend_from_slice(&nn.to_array());
            if with_colors {
                col.extend_from_slice(&cc.to_array());
            }
            next
        });
        local.push(id);
    }
    // Corners merged into one vertex leave zero-area triangles: drop them.
    let mut index: Vec<u32> = Vec::with_capacity(local.len());
    for t in local.chunks_exact(3) {
        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
            index.extend_from_slice(t);
        }
    }
    if index.is_empty() {
        return None;
    }
    // Only referenced vertices are kept: every merged vertex came from a corner, but a
    // dropped triangle may have been a vertex's only user.
    let (positions, normals, colors, indices) = compact(pos, nrm, col, index, with_colors);
    Some(Geometry {
        positions,
        normals,
        colors,
        indices,
    })
}

/// The primitive as the compact file stores it: without the triangles that positions
/// quantised at `scale` leave with no area, the others in vertex-cache order (meshoptimizer's
/// `optimizeVertexCache`), its vertices renumbered in the new first-use order; `None` when no
/// triangle is left.
fn cache_order(g: Geometry, scale: f32) -> Option<Geometry> {
    let vertices = g.positions.len() / 3;
    let q: Vec<glam::I64Vec3> = g
        .positions
        .chunks_exact(3)
        .map(|p| {
            glam::I64Vec3::from_array(compact::quantize(Vec3::from_slice(p), scale).map(i64::from))
        })
        .collect();
    let kept: Vec<u32> = g
        .indices
        .chunks_exact(3)
        .filter(|t| {
            let [a, b, c] = [t[0], t[1], t[2]].map(|v| q[v as usize]);
            (b - a).cross(c - a) != glam::I64Vec3::ZERO
        })
        .flatten()
        .copied()
        .collect();
    if kept.is_empty() {
        return None;
    }
    let mut ws = meshoptimizer_rs::Workspace::default();
    let index = meshoptimizer_rs::optimize_vertex_cache(&kept, vertices, &mut ws).unwrap_or(kept);
    let with_colors = !g.colors.is_empty();
    let (positions, normals, colors, indices) =
        compact(g.positions, g.normals, g.colors, index, with_colors);
    Some(Geometry {
        positions,
        normals,
        colors,
        indices,
    })
}

/// Drops vertices no index refers to, renumbering in first-use order.
fn compact(
    pos: Vec<f32>,
    nrm: Vec<f32>,
    col: Vec<f32>,
    index: Vec<u32>,
    with_colors: bool,
) -> (Vec<f32>, Vec<f32>, Vec<f32>, Vec<u32>) {
    let count = pos.len() / 3;
    let mut new_id = vec![u32::MAX; count];
    let (mut p, mut n, mut c) = (Vec::new(), Vec::new(), Vec::new());
    let mut next = 0u32;
    let index = index
        .into_iter()
        .map(|v| {
            let v = v as usize;
            if new_id[v] == u32::MAX {
                new_id[v] = next;
                next += 1;
                p.extend_from_slice(&pos[3 * v..3 * v + 3]);
                n.extend_from_slice(&nrm[3 * v..3 * v + 3]);
                if with_colors {
                    c.extend_from_slice(&col[4 * v..4 * v + 4]);
                }
            }
            new_id[v]
        })
        .collect();
    (p, n, c, index)
}

fn bounds3(xyz: &[f32]) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in xyz.chunks_exact(3) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}
