//! The compact form of a bake (the default): the plain file's accessors re-encoded with
//! KHR_mesh_quantization and their buffer views compressed with EXT_meshopt_compression
//! (meshoptimizer's codecs, as gltfpack writes them), which any glTF loader with a meshopt
//! decoder (three.js, Babylon.js, gltfpack, this crate's loader) reads:
//!
//! ```text
//!   POSITION     normalised i16 × 3 (+ 2 bytes padding), 11 bits over one scale S for every
//!                fragment: q = round(x / S · 1023), q̂ = q / 32767 as stored, and each node's
//!                scale is S · 32767 / 1023, so p = T + R · (S · q / 1023)
//!   NORMAL       normalised i8 × 3 (+1), octahedral filter, 8 bits
//!   COLOR_0      normalised u8 × 4
//!   indices      u16 / u32 triangle lists, triangle codec (corners may rotate; winding kept)
//!   key times    f32, vertex codec only (exact)
//!   translation  f32 × 3, exponential filter, 20-bit mantissas
//!   rotation     normalised i16 × 4, quaternion filter, 16 bits
//! ```
//!
//! The compressed bytes fill buffer 0 (the binary chunk); the views themselves lie in
//! buffer 1, a fallback without data (`"fallback": true`). Vertex codec version 0, index
//! codec version 1, as the extension allows.

use glam::Vec3;
use gltf::json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::buffer::{Stride, Target};
use json::validation::{Checked, USize64};
use json::{Extras, Index};
use meshoptimizer_rs::codec::{self, ExpMode, IndexEncoding, VertexEncoding};
use meshoptimizer_rs::Workspace;

use super::writer::{V_ANIM, V_COLOR, V_INDEX, V_NORMAL, V_POSITION};

const EXT: &str = "EXT_meshopt_compression";
const QUANTIZATION: &str = "KHR_mesh_quantization";

/// The compact views, in buffer order: (mode, filter, decoded stride, target).
const SLOTS: [(&str, &str, usize, Option<Target>); 8] = [
    ("ATTRIBUTES", "NONE", 8, Some(Target::ArrayBuffer)),
    ("ATTRIBUTES", "OCTAHEDRAL", 4, Some(Target::ArrayBuffer)),
    ("ATTRIBUTES", "NONE", 4, Some(Target::ArrayBuffer)),
    ("TRIANGLES", "NONE", 2, Some(Target::ElementArrayBuffer)),
    ("TRIANGLES", "NONE", 4, Some(Target::ElementArrayBuffer)),
    ("ATTRIBUTES", "NONE", 4, None),
    ("ATTRIBUTES", "EXPONENTIAL", 12, None),
    ("ATTRIBUTES", "QUATERNION", 8, None),
];
const S_POSITION: usize = 0;
const S_NORMAL: usize = 1;
const S_COLOR: usize = 2;
const S_INDEX16: usize = 3;
const S_INDEX32: usize = 4;
const S_TIME: usize = 5;
const S_TRANSLATION: usize = 6;
const S_ROTATION: usize = 7;

/// Steps of the quantised positions from the centre to S: 11 bits with the sign. A step is
/// S / 1023 (S: the largest coordinate from a fragment's centre; 3.6 cm for the 86-piece
/// teapot, so a step of 35 µm, as fine as gltfpack's default 14 bits over the whole 41 cm
/// teapot, and well inside 10⁻³ of its diagonal).
const POSITION_STEPS: f32 = 1023.0;

/// Mantissa bits of the translation keys.
const TRANSLATION_BITS: u32 = 20;
/// Bits of the rotation keys' components.
const ROTATION_BITS: u32 = 16;

/// The compact `.glb` of a plain bake: `root` as the plain writer left it, `views` its plain
/// buffer views (by slot), `accessor_views` each accessor's slot.
/// `scale` is S, from [`position_scale`].
pub(super) fn glb(
    mut root: json::Root,
    views: &[&[u8]],
    accessor_views: &[usize],
    scale: f32,
) -> Vec<u8> {
    let mut decoded: [Vec<u8>; 8] = Default::default();
    let mut slot_of = Vec::with_capacity(root.accessors.len());
    for (accessor, &view) in root.accessors.iter_mut().zip(accessor_views) {
        slot_of.push(requantize(accessor, views[view], view, scale, &mut decoded));
    }
    let (bin, encoded) = encode(&decoded);
    let view_of = buffer_views(&mut root, &decoded, &encoded, bin.len());
    for (accessor, slot) in root.accessors.iter_mut().zip(slot_of) {
        accessor.buffer_view = view_of[slot];
    }
    // Normalised i16 divides by 32767; the node scales that back to S per step count.
    let node_scale = scale * (32767.0 / POSITION_STEPS);
    for node in root.nodes.iter_mut().filter(|n| n.mesh.is_some()) {
        node.scale = Some([node_scale; 3]);
    }
    root.extensions_used = vec![EXT.to_owned(), QUANTIZATION.to_owned()];
    root.extensions_required = root.extensions_used.clone();
    let json = with_extensions(&root, &decoded, &encoded, &view_of);
    crate::model::glb::write(&json, &[&bin])
}

/// S, the scale of the quantised positions: the largest coordinate of the fragments'
/// vertices relative to their centres (`relative`); 1 when all are zero.
pub(super) fn position_scale(relative: impl Iterator<Item = Vec3>) -> f32 {
    let max = relative
        .map(Vec3::abs)
        .fold(0.0f32, |m, p| m.max(p.max_element()));
    if max > 0.0 && max.is_finite() {
        max
    } else {
        1.0
    }
}

/// A position (relative to its fragment's centre) as the integers the file stores.
pub(super) fn quantize(p: Vec3, scale: f32) -> [i16; 3] {
    let steps = POSITION_STEPS;
    (p / scale * steps)
        .round()
        .clamp(Vec3::splat(-steps), Vec3::splat(steps))
        .to_array()
        .map(|x| x as i16)
}

/// The floats of `count` elements of `dims` at byte `offset` of a plain view.
fn floats(view: &[u8], offset: usize, count: usize, dims: usize) -> Vec<f32> {
    view[offset..offset + 4 * count * dims]
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}

/// Re-encodes one accessor's data into its compact slot (appended to `decoded`) and points
/// the accessor at it; returns the slot.
fn requantize(
    accessor: &mut json::Accessor,
    view: &[u8],
    plain_view: usize,
    scale: f32,
    decoded: &mut [Vec<u8>; 8],
) -> usize {
    let offset = accessor.byte_offset.map_or(0, |o| o.0 as usize);
    let count = accessor.count.0 as usize;
    let kind = match accessor.type_ {
        Checked::Valid(t) => t,
        Checked::Invalid => Type::Scalar,
    };
    let mut ws = Workspace::default();
    let (slot, component, bytes): (usize, ComponentType, Vec<u8>) = match (plain_view, kind) {
        (V_POSITION, _) => {
            let q = quantize_positions(&floats(view, offset, count, 3), scale);
            let (lo, hi) = int_bounds(&q);
            accessor.min = Some(json::Value::from(&lo[..]));
            accessor.max = Some(json::Value::from(&hi[..]));
            let bytes = q
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 0].map(i16::to_le_bytes))
                .flatten()
                .collect();
            (S_POSITION, ComponentType::I16, bytes)
        }
        (V_NORMAL, _) => {
            let xyzw: Vec<f32> = floats(view, offset, count, 3)
                .chunks_exact(3)
                .flat_map(|n| [n[0], n[1], n[2], 1.0])
                .collect();
            let bytes = codec::encode_filter_oct(count, 4, 8, &xyzw, &mut ws)
                .expect("unit normals, stride 4, 8 bits");
            (S_NORMAL, ComponentType::I8, bytes)
        }
        (V_COLOR, _) => {
            let rgba = floats(view, offset, count, 4);
            let bytes = rgba.iter().map(|&c| unit_to_u8(c)).collect();
            (S_COLOR, ComponentType::U8, bytes)
        }
        (V_INDEX, _) => return indices(accessor, view, offset, count, decoded),
        (V_ANIM, Type::Vec3) => {
            let t = floats(view, offset, count, 3);
            let bytes = codec::encode_filter_exp(
                count,
                12,
                TRANSLATION_BITS,
                &t,
                ExpMode::Separate,
                &mut ws,
            )
            .expect("finite translations, stride 12");
            (S_TRANSLATION, ComponentType::F32, bytes)
        }
        (V_ANIM, Type::Vec4) => {
            let q = floats(view, offset, count, 4);
            let bytes = codec::encode_filter_quat(count, 8, ROTATION_BITS, &q, &mut ws)
                .expect("unit rotations, stride 8");
            (S_ROTATION, ComponentType::I16, bytes)
        }
        _ => {
            let bytes = view[offset..offset + 4 * count].to_vec();
            (S_TIME, ComponentType::F32, bytes)
        }
    };
    accessor.byte_offset = Some(USize64::from(decoded[slot].len()));
    accessor.component_type = Checked::Valid(GenericComponentType(component));
    accessor.normalized = component != ComponentType::F32;
    decoded[slot].extend_from_slice(&bytes);
    slot
}

/// An index accessor moved to the 16 or 32-bit index slot, unpadded (the triangle codec
/// reads one continuous triangle list per view).
fn indices(
    accessor: &mut json::Accessor,
    view: &[u8],
    offset: usize,
    count: usize,
    decoded: &mut [Vec<u8>; 8],
) -> usize {
    let wide = matches!(
        accessor.component_type,
        Checked::Valid(GenericComponentType(ComponentType::U32))
    );
    let (slot, size) = if wide { (S_INDEX32, 4) } else { (S_INDEX16, 2) };
    accessor.byte_offset = Some(USize64::from(decoded[slot].len()));
    decoded[slot].extend_from_slice(&view[offset..offset + size * count]);
    slot
}

/// Positions as multiples of S / [`POSITION_STEPS`].
fn quantize_positions(xyz: &[f32], scale: f32) -> Vec<i16> {
    xyz.chunks_exact(3)
        .flat_map(|p| quantize(Vec3::from_slice(p), scale))
        .collect()
}

fn unit_to_u8(c: f32) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Per-component bounds of integer xyz triples, as the floats glTF writes.
fn int_bounds(q: &[i16]) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in q.chunks_exact(3) {
        for k in 0..3 {
            lo[k] = lo[k].min(f32::from(p[k]));
            hi[k] = hi[k].max(f32::from(p[k]));
        }
    }
    (lo, hi)
}

/// Each slot's data compressed, in one binary chunk (4-aligned): the chunk and each slot's
/// (offset, length) in it (`None` for an empty slot).
fn encode(decoded: &[Vec<u8>; 8]) -> (Vec<u8>, [Option<(usize, usize)>; 8]) {
    let mut bin = Vec::new();
    let mut at = [None; 8];
    let mut ws = Workspace::default();
    for (slot, data) in decoded.iter().enumerate() {
        if data.is_empty() {
            continue;
        }
        let (mode, _, stride, _) = SLOTS[slot];
        let bytes = if mode == "TRIANGLES" {
            let list: Vec<u32> = data
                .chunks_exact(stride)
                .map(|b| match *b {
                    [a, b] => u32::from(u16::from_le_bytes([a, b])),
                    [a, b, c, d] => u32::from_le_bytes([a, b, c, d]),
                    _ => 0,
                })
                .collect();
            codec::encode_index_buffer(&list, IndexEncoding::DEFAULT, &mut ws)
        } else {
            let encoding = VertexEncoding::new(0, 3).expect("version 0 exists");
            codec::encode_vertex_buffer(data, data.len() / stride, stride, encoding, &mut ws)
        }
        .expect("a whole number of elements of a supported stride");
        bin.resize(bin.len().next_multiple_of(4), 0);
        at[slot] = Some((bin.len(), bytes.len()));
        bin.extend_from_slice(&bytes);
    }
    bin.resize(bin.len().next_multiple_of(4), 0);
    (bin, at)
}

/// Buffer 0 (the compressed bytes, `bin` of them) and buffer 1 (the fallback the views lie
/// in), and a view per non-empty slot; returns each slot's view.
fn buffer_views(
    root: &mut json::Root,
    decoded: &[Vec<u8>; 8],
    encoded: &[Option<(usize, usize)>; 8],
    bin: usize,
) -> [Option<Index<json::buffer::View>>; 8] {
    let buffer = |len: usize| json::Buffer {
        byte_length: USize64::from(len),
        name: None,
        uri: None,
        extensions: None,
        extras: Extras::default(),
    };
    root.buffers = vec![buffer(bin)];
    root.buffer_views.clear();
    let mut fallback = 0usize;
    let mut view_of = [None; 8];
    for (slot, data) in decoded.iter().enumerate() {
        if encoded[slot].is_none() {
            continue;
        }
        let (_, _, stride, target) = SLOTS[slot];
        view_of[slot] = Some(root.push(json::buffer::View {
            buffer: Index::new(1),
            byte_length: USize64::from(data.len()),
            byte_offset: Some(USize64::from(fallback)),
            byte_stride: (target == Some(Target::ArrayBuffer)).then_some(Stride(stride)),
            name: None,
            target: target.map(Checked::Valid),
            extensions: None,
            extras: Extras::default(),
        }));
        fallback += data.len().next_multiple_of(4);
    }
    root.buffers.push(buffer(fallback));
    view_of
}

/// The root as JSON, with the meshopt extension objects the schema types cannot hold: on
/// each compressed view, and the fallback mark on buffer 1. The root goes to bytes and back
/// rather than through `serde_json::to_value`: the plain bake and the loader already hold
/// those serde instantiations, and a value serialiser for every schema type would add about
/// 50 KB to the wasm.
fn with_extensions(
    root: &json::Root,
    decoded: &[Vec<u8>; 8],
    encoded: &[Option<(usize, usize)>; 8],
    view_of: &[Option<Index<json::buffer::View>>; 8],
) -> Vec<u8> {
    let bytes = json::serialize::to_vec(root).expect("a root serialises");
    let mut value: serde_json::Value =
        serde_json::from_slice(&bytes).expect("serialised JSON parses");
    for (slot, view) in view_of.iter().enumerate() {
        let (Some(view), Some((offset, length))) = (view, encoded[slot]) else {
            continue;
        };
        let (mode, filter, stride, _) = SLOTS[slot];
        let mut ext = serde_json::json!({
            "buffer": 0, "byteOffset": offset, "byteLength": length,
            "byteStride": stride, "count": decoded[slot].len() / stride, "mode": mode,
        });
        if filter != "NONE" {
            ext["filter"] = filter.into();
        }
        value["bufferViews"][view.value()]["extensions"] = serde_json::json!({ EXT: ext });
    }
    value["buffers"][1]["extensions"] = serde_json::json!({ EXT: { "fallback": true } });
    serde_json::to_vec(&value).expect("JSON values serialise")
}
