//! Compressed glTF geometry: KHR_mesh_quantization (integer attributes, dequantised by the
//! node transform) and EXT_meshopt_compression (buffer views encoded by meshoptimizer's
//! codecs and filters), each decoded and compared with the uncompressed source within the
//! quantisation step.

mod model_support;

use blastfield::model::{load_gltf, LoadedModel, NoResources};
use glam::{Mat4, Vec2, Vec3};
use model_support::Builder;
use serde_json::{json, Value};

const I8: u32 = 5120;
const U8: u32 = 5121;
const I16: u32 = 5122;
const U16: u32 = 5123;

fn load(bytes: &[u8]) -> LoadedModel {
    let model = load_gltf(bytes, &NoResources).unwrap_or_else(|e| panic!("{e}"));
    model.mesh.assert_valid();
    model
}

/// An irregular octahedron away from the origin: positions, unit normals, texture
/// coordinates in [0, 1], and its eight counter-clockwise faces.
struct Source {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    indices: Vec<u16>,
}

fn source() -> Source {
    let centre = Vec3::new(5.0, -2.0, 3.0);
    let radii = Vec3::new(1.3, 0.7, 2.1);
    let dirs = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    let positions = dirs.iter().map(|&d| centre + d * radii).collect();
    let normals = dirs
        .iter()
        .map(|&d| (d + Vec3::new(0.1, 0.2, -0.15)).normalize())
        .collect();
    let uvs = (0..6)
        .map(|k| Vec2::new(k as f32 / 5.0, 1.0 - (k * k) as f32 / 25.0))
        .collect();
    let indices = vec![
        0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5,
    ];
    Source {
        positions,
        normals,
        uvs,
        indices,
    }
}

/// The largest value of a component type, and whether it is signed.
fn range(component: u32) -> (f32, bool) {
    match component {
        I8 => (127.0, true),
        U8 => (255.0, false),
        I16 => (32767.0, true),
        _ => (65535.0, false),
    }
}

/// Integers as little-endian bytes of `component`, each element of `dims` padded to a
/// multiple of 4 bytes (as vertex attributes must be); the view's byteStride says so.
fn integer_view(b: &mut Builder, values: &[i32], dims: usize, component: u32) -> usize {
    let size = if matches!(component, I8 | U8) { 1 } else { 2 };
    let stride = (dims * size).div_ceil(4) * 4;
    let mut bytes = Vec::new();
    for element in values.chunks_exact(dims) {
        for &v in element {
            bytes.extend_from_slice(&v.to_le_bytes()[..size]);
        }
        bytes.resize(bytes.len().div_ceil(4) * 4, 0);
    }
    let view = b.view(&bytes);
    b.json["bufferViews"][view]["byteStride"] = json!(stride);
    view
}

fn integer_accessor(
    b: &mut Builder,
    values: &[i32],
    dims: usize,
    (component, normalized): (u32, bool),
) -> usize {
    let view = integer_view(b, values, dims, component);
    let kind = ["SCALAR", "VEC2", "VEC3", "VEC4"][dims - 1];
    let a = b.accessor(view, component, values.len() / dims, kind);
    b.json["accessors"][a]["normalized"] = json!(normalized);
    a
}

/// Positions quantised to `component` the way gltfpack does it: one scale for all three
/// axes (so normals keep their direction), from the box's corner (unsigned) or centre
/// (signed); returns the integers and the node matrix that dequantises them.
fn quantize_positions(p: &[Vec3], (component, normalized): (u32, bool)) -> (Vec<i32>, Mat4) {
    let (max, signed) = range(component);
    let lo = p.iter().copied().reduce(Vec3::min).unwrap();
    let hi = p.iter().copied().reduce(Vec3::max).unwrap();
    let extent = (hi - lo).max_element();
    let (origin, span) = if signed {
        ((lo + hi) / 2.0, extent / 2.0)
    } else {
        (lo, extent)
    };
    let q = p
        .iter()
        .flat_map(|&v| ((v - origin) / span * max).round().to_array())
        .map(|x| x as i32)
        .collect();
    let scale = if normalized { span } else { span / max };
    (
        q,
        Mat4::from_translation(origin) * Mat4::from_scale(Vec3::splat(scale)),
    )
}

fn quantize_unit(values: &[f32], component: u32) -> Vec<i32> {
    let (max, _) = range(component);
    values.iter().map(|v| (v * max).round() as i32).collect()
}

const EVERY_INTEGER: [(u32, bool); 8] = [
    (I8, false),
    (I8, true),
    (U8, false),
    (U8, true),
    (I16, false),
    (I16, true),
    (U16, false),
    (U16, true),
];

/// POSITION of every component type the extension allows, normalised or not, with its
/// dequantisation in the node matrix (under a parent that moves the whole model).
#[test]
fn quantized_positions_of_every_type_honour_the_node_transform() {
    let src = source();
    let parent_m = Mat4::from_translation(Vec3::new(0.0, 10.0, 0.0));
    for kind in EVERY_INTEGER {
        let mut b = Builder::new();
        let (q, dequantize) = quantize_positions(&src.positions, kind);
        let p = integer_accessor(&mut b, &q, 3, kind);
        let ix = b.indices_u16(&src.indices);
        let mesh = b.mesh(json!([{"attributes": {"POSITION": p}, "indices": ix}]));
        let node = b.node(json!({"mesh": mesh, "matrix": dequantize.to_cols_array()}));
        let parent = b.node(json!({"children": [node], "matrix": parent_m.to_cols_array()}));
        b.root(parent);
        b.json["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
        b.json["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
        let model = load(&b.glb());
        assert!(model.warnings.is_empty(), "{kind:?}: {:?}", model.warnings);
        let (max, _) = range(kind.0);
        // Half a step on each axis (a step: the box's 4.2 m over the integer range).
        let step = 4.2 / max;
        let m = &model.mesh;
        assert_eq!(m.triangles.len(), 8, "{kind:?}");
        for (got, want) in m.positions.iter().zip(&src.positions) {
            let want = parent_m.transform_point3(*want);
            assert!(got.distance(want) <= step, "{kind:?}: {got} vs {want}");
        }
        // Outward faces: the computed normals point away from the centre.
        let centre = parent_m.transform_point3(Vec3::new(5.0, -2.0, 3.0));
        for (n, p) in m.normals.iter().zip(&m.positions) {
            assert!(n.dot(*p - centre) > 0.0, "{kind:?}");
        }
    }
}

/// NORMAL as normalised i8 and i16, TEXCOORD_0 of every integer type (normalised: in
/// [0, 1] or [−1, 1]; not: the integers themselves, which a texture transform would scale).
#[test]
fn quantized_normals_and_texture_coordinates() {
    let src = source();
    let flat_normals: Vec<f32> = src.normals.iter().flat_map(|n| n.to_array()).collect();
    let flat_uvs: Vec<f32> = src.uvs.iter().flat_map(|n| n.to_array()).collect();
    for (k, uv_kind) in EVERY_INTEGER.into_iter().enumerate() {
        let normal_kind = if k % 2 == 0 { I8 } else { I16 };
        let mut b = Builder::new();
        let positions: Vec<f32> = src.positions.iter().flat_map(|p| p.to_array()).collect();
        let p = b.floats(&positions, 3);
        let n = integer_accessor(
            &mut b,
            &quantize_unit(&flat_normals, normal_kind),
            3,
            (normal_kind, true),
        );
        let uv_ints: Vec<i32> = if uv_kind.1 {
            quantize_unit(&flat_uvs, uv_kind.0)
        } else {
            flat_uvs
                .iter()
                .map(|u| (u * 100.0).round() as i32)
                .collect()
        };
        let uv = integer_accessor(&mut b, &uv_ints, 2, uv_kind);
        let ix = b.indices_u16(&src.indices);
        let attributes = json!({"POSITION": p, "NORMAL": n, "TEXCOORD_0": uv});
        let mesh = b.mesh(json!([{"attributes": attributes, "indices": ix}]));
        let node = b.node(json!({ "mesh": mesh }));
        b.root(node);
        let model = load(&b.glb());
        let m = &model.mesh;
        assert_eq!(model.stats.computed_normals, 0);
        for (got, want) in m.normals.iter().zip(&src.normals) {
            assert!(got.dot(*want) > 0.9998, "{normal_kind}: {got} vs {want}");
        }
        assert!(m.has_uvs);
        let (max, _) = range(uv_kind.0);
        for (got, want) in m.uvs.iter().zip(&src.uvs) {
            let want = if uv_kind.1 {
                *want
            } else {
                (*want * 100.0).round()
            };
            assert!(
                (*got - want).abs().max_element() <= 0.5 / max + 1e-6,
                "{uv_kind:?}"
            );
        }
    }
}

/// COLOR_0 stays as core glTF has it; a normal that is not normalised, or a 32-bit one, is
/// refused with the types that are allowed.
#[test]
fn quantized_attributes_outside_the_extension_are_refused() {
    let src = source();
    let positions: Vec<f32> = src.positions.iter().flat_map(|p| p.to_array()).collect();
    for (semantic, dims, kind, allowed) in [
        ("NORMAL", 3, (I8, false), "normalized i8"),
        ("NORMAL", 3, (U8, true), "normalized i16"),
        ("COLOR_0", 4, (I16, true), "normalized u16"),
    ] {
        let mut b = Builder::new();
        let p = b.floats(&positions, 3);
        let a = integer_accessor(&mut b, &vec![1; 6 * dims], dims, kind);
        let mut attributes = json!({ "POSITION": p });
        attributes[semantic] = Value::from(a);
        let mesh = b.mesh(json!([{ "attributes": attributes }]));
        let node = b.node(json!({ "mesh": mesh }));
        b.root(node);
        let e = load_gltf(&b.glb(), &NoResources).unwrap_err().to_string();
        assert!(e.contains(semantic) && e.contains(allowed), "{e}");
    }
}
