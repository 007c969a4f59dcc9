//! Compressed glTF geometry: KHR_mesh_quantization (integer attributes, dequantised by the
//! node transform) and EXT_meshopt_compression (buffer views encoded by meshoptimizer's
//! codecs and filters), each decoded and compared with the uncompressed source within the
//! quantisation step.

#[path = "common/gltf.rs"]
mod model_support;

use blastfield::model::{load_gltf, Imported, NoResources};
use glam::{Mat4, Vec2, Vec3};
use model_support::Builder;
use serde_json::{json, Value};

const I8: u32 = 5120;
const U8: u32 = 5121;
const I16: u32 = 5122;
const U16: u32 = 5123;

fn load(bytes: &[u8]) -> Imported {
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

/// A `.glb` whose geometry lives in meshopt-compressed buffer views: the encoded bytes in
/// buffer 0 (the binary chunk), the views themselves over buffer 1, a fallback with no data.
struct Packed {
    json: Value,
    bin: Vec<u8>,
    /// The fallback buffer's length: every decoded view, 4-aligned.
    fallback: usize,
    extension: &'static str,
}

/// How a view is encoded: mode, filter, and the stride and count of its decoded elements.
struct Encoding {
    mode: &'static str,
    filter: &'static str,
    stride: usize,
    count: usize,
}

impl Packed {
    fn new(extension: &'static str) -> Self {
        Self {
            json: json!({
                "asset": {"version": "2.0"},
                "extensionsUsed": [extension], "extensionsRequired": [extension],
                "accessors": [], "bufferViews": [], "meshes": [], "nodes": [],
                "scenes": [{"nodes": []}], "scene": 0,
            }),
            bin: Vec::new(),
            fallback: 0,
            extension,
        }
    }

    fn push(&mut self, key: &str, v: Value) -> usize {
        let items = self.json[key].as_array_mut().unwrap();
        items.push(v);
        items.len() - 1
    }

    /// A compressed view of `encoded` bytes; attribute views get their byteStride.
    fn view(&mut self, encoded: &[u8], e: &Encoding) -> usize {
        self.bin.resize(self.bin.len().div_ceil(4) * 4, 0);
        let source = self.bin.len();
        self.bin.extend_from_slice(encoded);
        let length = e.stride * e.count;
        let mut ext = json!({
            "buffer": 0, "byteOffset": source, "byteLength": encoded.len(),
            "byteStride": e.stride, "count": e.count, "mode": e.mode,
        });
        if e.filter != "NONE" {
            ext["filter"] = json!(e.filter);
        }
        let mut view = json!({
            "buffer": 1, "byteOffset": self.fallback, "byteLength": length,
            "extensions": { self.extension: ext },
        });
        if e.mode == "ATTRIBUTES" {
            view["byteStride"] = json!(e.stride);
        }
        self.fallback += length.div_ceil(4) * 4;
        self.push("bufferViews", view)
    }

    fn accessor(&mut self, view: usize, component: u32, count: usize, kind: &str) -> usize {
        self.push(
            "accessors",
            json!({"bufferView": view, "componentType": component, "count": count,
                   "type": kind, "normalized": component != 5126 && component != 5125
                       && kind != "SCALAR"}),
        )
    }

    fn glb(&self) -> Vec<u8> {
        let mut json = self.json.clone();
        json["buffers"] = json!([
            {"byteLength": self.bin.len()},
            {"byteLength": self.fallback,
             "extensions": {self.extension: {"fallback": true}}},
        ]);
        model_support::glb(&serde_json::to_vec(&json).unwrap(), &self.bin)
    }
}

mod encode {
    //! meshoptimizer-rs's encoders, as gltfpack calls meshoptimizer's.
    use meshoptimizer_rs::codec::{self, ExpMode, IndexEncoding, VertexEncoding};
    use meshoptimizer_rs::Workspace;

    pub fn vertices(bytes: &[u8], stride: usize, version: u8) -> Vec<u8> {
        let encoding = VertexEncoding::new(version, 2).unwrap();
        let count = bytes.len() / stride;
        codec::encode_vertex_buffer(bytes, count, stride, encoding, &mut Workspace::default())
            .unwrap()
    }

    pub fn triangles(indices: &[u32]) -> Vec<u8> {
        codec::encode_index_buffer(indices, IndexEncoding::DEFAULT, &mut Workspace::default())
            .unwrap()
    }

    pub fn sequence(indices: &[u32]) -> Vec<u8> {
        codec::encode_index_sequence(indices, IndexEncoding::DEFAULT, &mut Workspace::default())
            .unwrap()
    }

    /// Unit vectors (xyz, then w = 1) as 8-bit octahedral normals, stride 4.
    pub fn octahedral(normals: &[f32]) -> Vec<u8> {
        let count = normals.len() / 4;
        codec::encode_filter_oct(count, 4, 8, normals, &mut Workspace::default()).unwrap()
    }

    /// Floats as 15-bit mantissas with an exponent each, stride `4 × dims`.
    pub fn exponential(values: &[f32], dims: usize) -> Vec<u8> {
        let count = values.len() / dims;
        let mut ws = Workspace::default();
        codec::encode_filter_exp(count, 4 * dims, 15, values, ExpMode::Separate, &mut ws).unwrap()
    }

    pub fn quaternion(values: &[f32]) -> Vec<u8> {
        codec::encode_filter_quat(values.len() / 4, 8, 12, values, &mut Workspace::default())
            .unwrap()
    }

    /// RGBA floats as 8-bit YCoCg colours, stride 4 (KHR_meshopt_compression only).
    pub fn color(values: &[f32]) -> Vec<u8> {
        codec::encode_filter_color(values.len() / 4, 4, 8, values, &mut Workspace::default())
            .unwrap()
    }
}

fn flat(v: &[Vec3]) -> Vec<f32> {
    v.iter().flat_map(|p| p.to_array()).collect()
}

/// The source octahedron with positions (exponential filter), octahedral normals and its
/// indices (triangle codec, or as a strip-free index sequence) all compressed.
fn packed_octahedron(extension: &'static str, index_mode: &'static str, version: u8) -> Vec<u8> {
    let src = source();
    let n = src.positions.len();
    let mut p = Packed::new(extension);
    let positions = encode::exponential(&flat(&src.positions), 3);
    let pv = p.view(
        &encode::vertices(&positions, 12, version),
        &Encoding {
            mode: "ATTRIBUTES",
            filter: "EXPONENTIAL",
            stride: 12,
            count: n,
        },
    );
    let pa = p.accessor(pv, 5126, n, "VEC3");
    p.json["accessors"][pa]["min"] = json!([3.7, -2.7, 0.9]);
    p.json["accessors"][pa]["max"] = json!([6.3, -1.3, 5.1]);
    let with_w: Vec<f32> = src
        .normals
        .iter()
        .flat_map(|v| v.extend(1.0).to_array())
        .collect();
    let nv = p.view(
        &encode::vertices(&encode::octahedral(&with_w), 4, version),
        &Encoding {
            mode: "ATTRIBUTES",
            filter: "OCTAHEDRAL",
            stride: 4,
            count: n,
        },
    );
    let na = p.accessor(nv, I8, n, "VEC3");
    let indices: Vec<u32> = src.indices.iter().map(|&i| u32::from(i)).collect();
    let encoded = if index_mode == "TRIANGLES" {
        encode::triangles(&indices)
    } else {
        encode::sequence(&indices)
    };
    let iv = p.view(
        &encoded,
        &Encoding {
            mode: index_mode,
            filter: "NONE",
            stride: 4,
            count: indices.len(),
        },
    );
    let ia = p.accessor(iv, 5125, indices.len(), "SCALAR");
    let mesh = p.push(
        "meshes",
        json!({"primitives": [{"attributes": {"POSITION": pa, "NORMAL": na}, "indices": ia}]}),
    );
    let node = p.push("nodes", json!({ "mesh": mesh }));
    p.json["scenes"][0]["nodes"] = json!([node]);
    p.glb()
}

/// The decoded octahedron matches its source: positions within the exponential filter's
/// 15-bit mantissa, normals within the 8-bit octahedral encoding, the same triangles (the
/// triangle codec may rotate the corners of each).
fn assert_octahedron(model: &Imported, label: &str) {
    let src = source();
    let m = &model.mesh;
    assert!(model.warnings.is_empty(), "{label}: {:?}", model.warnings);
    for (got, want) in m.positions.iter().zip(&src.positions) {
        assert!(
            got.distance(*want) <= want.length() * 1e-4,
            "{label}: {got} vs {want}"
        );
    }
    for (got, want) in m.normals.iter().zip(&src.normals) {
        assert!(got.dot(*want) > 0.999, "{label}: {got} vs {want}");
    }
    let canonical = |t: [u32; 3]| {
        let k = (0..3).min_by_key(|&k| t[k]).unwrap();
        [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
    };
    let mut got: Vec<_> = m.triangles.iter().map(|&t| canonical(t)).collect();
    let mut want: Vec<_> = src
        .indices
        .chunks_exact(3)
        .map(|c| canonical([c[0], c[1], c[2]].map(u32::from)))
        .collect();
    got.sort_unstable();
    want.sort_unstable();
    assert_eq!(got, want, "{label}");
}

/// Every mode (attributes, triangles, index sequences) and the exponential and octahedral
/// filters, in EXT_meshopt_compression and in KHR_meshopt_compression (which also takes
/// vertex codec version 1), read through a fallback buffer that holds no data.
#[test]
fn meshopt_views_decode_in_every_mode() {
    for (extension, version) in [
        ("EXT_meshopt_compression", 0),
        ("KHR_meshopt_compression", 0),
        ("KHR_meshopt_compression", 1),
    ] {
        for index_mode in ["TRIANGLES", "INDICES"] {
            let label = format!("{extension} v{version} {index_mode}");
            assert_octahedron(
                &load(&packed_octahedron(extension, index_mode, version)),
                &label,
            );
        }
    }
}

/// The source octahedron with float positions, and texture coordinates and colours that go
/// through the quaternion and colour filters: TEXCOORD_0 reads x and y of unit quaternions
/// (normalised i16, 8 bytes apart) and COLOR_0 the YCoCg-decoded RGBA (normalised u8).
fn filtered_octahedron(quaternions: &[[f32; 4]], colors: &[[f32; 4]]) -> Vec<u8> {
    let src = source();
    let n = src.positions.len();
    let mut p = Packed::new("KHR_meshopt_compression");
    let bytes: Vec<u8> = flat(&src.positions)
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    let attributes = |stride, filter| Encoding {
        mode: "ATTRIBUTES",
        filter,
        stride,
        count: n,
    };
    let pv = p.view(&encode::vertices(&bytes, 12, 1), &attributes(12, "NONE"));
    let pa = p.accessor(pv, 5126, n, "VEC3");
    let q = encode::quaternion(quaternions.as_flattened());
    let qv = p.view(&encode::vertices(&q, 8, 1), &attributes(8, "QUATERNION"));
    let qa = p.accessor(qv, I16, n, "VEC2");
    let c = encode::color(colors.as_flattened());
    let cv = p.view(&encode::vertices(&c, 4, 1), &attributes(4, "COLOR"));
    let ca = p.accessor(cv, U8, n, "VEC4");
    let indices: Vec<u32> = src.indices.iter().map(|&i| u32::from(i)).collect();
    let iv = p.view(
        &encode::triangles(&indices),
        &Encoding {
            mode: "TRIANGLES",
            filter: "NONE",
            stride: 4,
            count: indices.len(),
        },
    );
    let ia = p.accessor(iv, 5125, indices.len(), "SCALAR");
    let attributes = json!({"POSITION": pa, "TEXCOORD_0": qa, "COLOR_0": ca});
    let mesh = p.push(
        "meshes",
        json!({"primitives": [{"attributes": attributes, "indices": ia}]}),
    );
    let node = p.push("nodes", json!({ "mesh": mesh }));
    p.json["scenes"][0]["nodes"] = json!([node]);
    p.glb()
}

/// The quaternion filter (12 bits) and KHR's colour filter (8 bits) give their inputs back.
#[test]
fn meshopt_quaternion_and_color_filters() {
    let quaternions: Vec<[f32; 4]> = (0..6)
        .map(|k| {
            let a = k as f32 * 0.4;
            glam::Quat::from_axis_angle(Vec3::new(1.0, 2.0, 0.5 + a).normalize(), 0.3 + a)
                .to_array()
        })
        .collect();
    let colors: Vec<[f32; 4]> = (0..6)
        .map(|k| {
            let t = k as f32 / 5.0;
            [t, 1.0 - t, 0.5, 1.0 - t * t / 2.0]
        })
        .collect();
    let model = load(&filtered_octahedron(&quaternions, &colors));
    let m = &model.mesh;
    assert!(m.has_uvs && m.has_colors);
    for (uv, q) in m.uvs.iter().zip(&quaternions) {
        assert!(
            (*uv - Vec2::new(q[0], q[1])).abs().max_element() < 1e-3,
            "{uv} vs {q:?}"
        );
    }
    for (got, want) in m.colors.iter().zip(&colors) {
        let want = glam::Vec4::from_array(*want);
        assert!(
            (*got - want).abs().max_element() <= 2.0 / 255.0,
            "{got} vs {want}"
        );
    }
}

/// Malformed compression is a load error that names the view and the extension; a view that
/// is not compressed cannot read the fallback buffer; EXT takes vertex codec version 0 only.
#[test]
fn malformed_meshopt_is_refused() {
    let good = packed_octahedron("EXT_meshopt_compression", "TRIANGLES", 0);
    let (json, bin) = split(&good);
    let edit = |f: &dyn Fn(&mut Value)| {
        let mut j = json.clone();
        f(&mut j);
        let bytes = model_support::glb(&serde_json::to_vec(&j).unwrap(), &bin);
        load_gltf(&bytes, &NoResources).unwrap_err().to_string()
    };
    let ext = "/extensions/EXT_meshopt_compression";
    for (what, change, expect) in [
        ("mode", json!("LINES"), "unknown mode 'LINES'"),
        ("filter", json!("COLOR"), "unknown filter 'COLOR'"),
        ("byteStride", json!(6), "invalid vertex layout"),
        ("count", json!(5), "byteLength"),
        ("byteLength", json!(40), "do not decode"),
    ] {
        let e = edit(&|j| {
            *j.pointer_mut(&format!("/bufferViews/0{ext}"))
                .unwrap()
                .as_object_mut()
                .unwrap()
                .entry(what)
                .or_insert(Value::Null) = change.clone()
        });
        assert!(
            e.contains("bufferView 0")
                && e.contains("EXT_meshopt_compression")
                && e.contains(expect),
            "{what}: {e}"
        );
    }
    let e = edit(&|j| {
        j["bufferViews"][0]
            .as_object_mut()
            .unwrap()
            .remove("extensions");
    });
    assert!(e.contains("buffer 1") && e.contains("fallback"), "{e}");
    // Version 1 of the vertex codec is KHR_meshopt_compression's, not EXT's.
    let (json, bin) = split(&packed_octahedron(
        "KHR_meshopt_compression",
        "TRIANGLES",
        1,
    ));
    let text = json.to_string().replace("KHR_meshopt", "EXT_meshopt");
    let e = load_gltf(&model_support::glb(text.as_bytes(), &bin), &NoResources);
    let e = e.map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("unsupported stream version"), "{e}");
}

/// The JSON and binary chunk of a `.glb`.
fn split(glb: &[u8]) -> (Value, Vec<u8>) {
    let word = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    let json_len = word(12);
    let json = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    (json, glb[bin_at + 8..bin_at + 8 + word(bin_at)].to_vec())
}

/// Files written by gltfpack 1.3 (`npm gltfpack`) from `tests/data/gltfpack/sphere.glb`, a
/// 24 × 12 UV sphere of radius 0.8 with normals, texture coordinates and a 4 × 4 PNG texture
/// (UVs quantised to 12 bits of a u16, which the texture's KHR_texture_transform scales back):
///
/// ```text
///   quantized.glb             gltfpack                  u16 positions, i8 normals, u16 UVs
///   quantized-normalized.glb  gltfpack -vpn -vt 10      the same, positions normalised, 10-bit UVs
///   meshopt.glb               gltfpack -c               EXT_meshopt_compression
///   meshopt-float.glb         gltfpack -cc -vpf -vn 12  exponential positions, 12-bit octahedral normals
///   meshopt-cz.glb            gltfpack -cz              KHR_meshopt_compression
/// ```
const GLTFPACK: [(&str, &[u8], f32); 5] = [
    (
        "quantized",
        include_bytes!("data/gltfpack/quantized.glb"),
        GRID,
    ),
    (
        "quantized-normalized",
        include_bytes!("data/gltfpack/quantized-normalized.glb"),
        GRID,
    ),
    ("meshopt", include_bytes!("data/gltfpack/meshopt.glb"), GRID),
    (
        "meshopt-float",
        include_bytes!("data/gltfpack/meshopt-float.glb"),
        FLOAT_14,
    ),
    (
        "meshopt-cz",
        include_bytes!("data/gltfpack/meshopt-cz.glb"),
        GRID,
    ),
];

/// Position tolerance of integer positions: a 14-bit step of the sphere's 1.6 m box.
const GRID: f32 = 1.6 / 16383.0;
/// Position tolerance of floats with 14-bit mantissas (`-vpf`): half a step on each axis,
/// at coordinates up to 2.8 m.
const FLOAT_14: f32 = 2.8 / 16384.0 * 1.75;

/// Each gltfpack file gives the source sphere back, within its quantisation: every vertex
/// (gltfpack reorders and welds them) within the position tolerance of a source vertex with
/// texture coordinates within a 10-bit step and the same normal within the 8-bit encoding,
/// the same triangles with the same winding, and the same texture.
#[test]
fn gltfpack_files_decode_to_the_source_within_the_quantization() {
    let source = load(include_bytes!("data/gltfpack/sphere.glb")).mesh;
    for (name, bytes, step) in GLTFPACK {
        let model = load(bytes);
        assert!(model.warnings.is_empty(), "{name}: {:?}", model.warnings);
        let m = &model.mesh;
        assert!(m.has_uvs, "{name}");
        assert_eq!(m.textures, source.textures, "{name}");
        let matched: Vec<usize> = (0..m.positions.len())
            .map(|v| {
                let far = |s: usize| {
                    m.positions[v].distance(source.positions[s]) + m.uvs[v].distance(source.uvs[s])
                };
                let s = (0..source.positions.len())
                    .min_by(|&a, &b| far(a).total_cmp(&far(b)))
                    .unwrap();
                assert!(
                    m.positions[v].distance(source.positions[s]) <= step,
                    "{name}: vertex {v} at {}, source {}",
                    m.positions[v],
                    source.positions[s]
                );
                assert!(
                    m.uvs[v].distance(source.uvs[s]) <= 1.0 / 1023.0,
                    "{name}: {v}: {} vs {}",
                    m.uvs[v],
                    source.uvs[s]
                );
                assert!(m.normals[v].dot(source.normals[s]) > 0.999, "{name}: {v}");
                s
            })
            .collect();
        let canonical = |t: [u32; 3]| {
            let k = (0..3).min_by_key(|&k| t[k]).unwrap();
            [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
        };
        let mut got: Vec<_> = m
            .triangles
            .iter()
            .map(|t| canonical(t.map(|v| matched[v as usize] as u32)))
            .collect();
        let mut want: Vec<_> = source.triangles.iter().map(|&t| canonical(t)).collect();
        got.sort_unstable();
        want.sort_unstable();
        assert_eq!(got, want, "{name}");
    }
}
