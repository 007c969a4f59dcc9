//! The glTF loader on small files built here: every supported construct and every error.

#[path = "common/gltf.rs"]
mod model_support;

use std::collections::HashMap;

use blastfield::model::gltf::{MAX_INPUT_BYTES, MAX_TRIANGLES};
use blastfield::model::{load_gltf, Imported, LoadError, NoResources};
use glam::{Mat4, Quat, Vec2, Vec3, Vec4};
use model_support::{glb, Builder, FLOAT, U16, U32, U8};
use serde_json::json;

const TRIANGLES: u32 = 4;
const STRIP: u32 = 5;
const FAN: u32 = 6;

/// One counter-clockwise triangle in the XY plane (normal +Z).
const TRI: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];

fn load(bytes: &[u8]) -> Imported {
    let model = load_gltf(bytes, &NoResources).unwrap_or_else(|e| panic!("{e}"));
    model.mesh.assert_valid();
    model
}

fn error(bytes: &[u8]) -> String {
    match load_gltf(bytes, &NoResources) {
        Ok(_) => panic!("loaded a bad file"),
        Err(e) => e.to_string(),
    }
}

fn face_normal(m: &blastfield::model::Mesh, t: usize) -> Vec3 {
    let [a, b, c] = m.triangles[t].map(|i| m.positions[i as usize]);
    (b - a).cross(c - a).normalize()
}

fn one_triangle() -> Builder {
    let mut b = Builder::new();
    let p = b.floats(&TRI, 3);
    let n = b.floats(&[0.0, 0.0, 1.0].repeat(3), 3);
    let ix = b.indices_u16(&[0, 1, 2]);
    let mesh = b.mesh(json!([{"attributes": {"POSITION": p, "NORMAL": n}, "indices": ix}]));
    let node = b.node(json!({ "mesh": mesh }));
    b.root(node);
    b
}

#[test]
fn glb_and_embedded_gltf_give_the_same_mesh() {
    let b = one_triangle();
    let a = load(&b.glb());
    let c = load(&b.gltf_embedded());
    assert_eq!(a.mesh, c.mesh);
    let m = &a.mesh;
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(m.positions[1], Vec3::X);
    assert!(m.normals.iter().all(|&n| n == Vec3::Z));
    assert_eq!((m.part_count, m.materials.len()), (1, 1));
    assert!(!m.has_uvs && !m.has_colors);
    assert!(a.warnings.is_empty(), "{:?}", a.warnings);
    assert_eq!(a.stats.primitives, 1);
    assert_eq!(a.stats.computed_normals, 0);
}

#[test]
fn external_buffer_found_by_uri_or_file_name() {
    let b = one_triangle();
    let text = b.gltf_external("sub%20dir/my%20mesh.bin");
    for key in [
        "sub%20dir/my%20mesh.bin",
        "sub dir/my mesh.bin",
        "my mesh.bin",
    ] {
        let files = HashMap::from([(key.to_owned(), b.bin.clone())]);
        let m = load_gltf(&text, &files).unwrap_or_else(|e| panic!("{key}: {e}"));
        assert_eq!(m.mesh.triangles.len(), 1);
    }
    let e = error(&text);
    assert!(
        e.contains("sub%20dir/my%20mesh.bin") && e.contains("not supplied"),
        "{e}"
    );
    // A file that is too short for the declared byteLength.
    let files = HashMap::from([("my mesh.bin".to_owned(), b.bin[..8].to_vec())]);
    let e = load_gltf(&text, &files).unwrap_err().to_string();
    assert!(e.contains("declares") && e.contains("holds only 8"), "{e}");
}

/// RFC 3986 URI references: percent-encoded names (UTF-8), folders, dot segments, a query;
/// `external_uris` lists them as the loader looks them up, and data URIs of any media type
/// (base64 or percent-encoded) are decoded in place.
#[test]
fn uris_are_decoded_as_rfc_3986_references() {
    use base64::Engine as _;
    let mut b = one_triangle();
    let png_uri = "./textures/../textures/a%2Bb%20c.png?v=2#top";
    b.json["images"] = json!([
        {"uri": png_uri},
        {"uri": format!("data:image/png;name=x.png;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(PNG))},
        {"uri": "https://example.com/remote.png"},
        {"uri": "textures/a%2Bb%20c.png"},
    ]);
    b.json["textures"] = json!([{"source": 0}, {"source": 1}]);
    b.json["materials"] = json!([
        {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}},
        {"pbrMetallicRoughness": {"baseColorTexture": {"index": 1}}},
    ]);
    let prim = b.json["meshes"][0]["primitives"][0].clone();
    let mut second = prim.clone();
    second["material"] = json!(1);
    let mut first = prim;
    first["material"] = json!(0);
    b.json["meshes"][0]["primitives"] = json!([first, second]);
    let text = b.gltf_external("Unicode%20\u{2764}\u{267b} Binary.bin");
    let names = blastfield::model::external_uris(&text).unwrap();
    assert_eq!(
        names,
        ["Unicode \u{2764}\u{267b} Binary.bin", "textures/a+b c.png"]
    );
    let files: HashMap<String, Vec<u8>> = HashMap::from([
        (names[0].clone(), b.bin.clone()),
        (names[1].clone(), PNG.to_vec()),
    ]);
    let model = load_gltf(&text, &files).unwrap_or_else(|e| panic!("{e}"));
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    let m = &model.mesh;
    assert_eq!((m.triangles.len(), m.textures.len()), (2, 2));
    assert!(m.textures.iter().all(|t| t.bytes == PNG));
    // The same names in a .glb, and none for a self-contained file.
    assert_eq!(
        blastfield::model::external_uris(&b.glb()).unwrap(),
        names[1..]
    );
    let embedded = one_triangle().gltf_embedded();
    assert!(blastfield::model::external_uris(&embedded)
        .unwrap()
        .is_empty());
    assert!(blastfield::model::external_uris(b"not gltf").is_err());
}

/// `data:` buffers of any media type, base64 or percent-encoded (RFC 2397).
#[test]
fn data_uri_buffers_of_any_media_type() {
    use base64::Engine as _;
    let b = one_triangle();
    let b64 = base64::engine::general_purpose::STANDARD.encode(&b.bin);
    let percent: String = b.bin.iter().map(|x| format!("%{x:02X}")).collect();
    let expected = load(&b.glb()).mesh;
    for uri in [
        format!("data:application/gltf-buffer;base64,{b64}"),
        format!("data:application/octet-stream;base64,{b64}"),
        format!("data:text/plain;charset=utf-8;base64,{b64}"),
        format!("data:application/octet-stream,{percent}"),
        format!("data:,{percent}"),
    ] {
        let m = load(&b.gltf_external(&uri));
        assert_eq!(m.mesh, expected, "{}", &uri[..40]);
    }
}

#[test]
fn node_hierarchy_composes_trs_and_matrices() {
    let mut b = Builder::new();
    let p = b.floats(&TRI, 3);
    let mesh = b.mesh(json!([{"attributes": {"POSITION": p}}]));
    let rot = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
    let child_m = Mat4::from_translation(Vec3::new(0.0, 0.0, 5.0));
    let child = b.node(json!({"mesh": mesh, "matrix": child_m.to_cols_array()}));
    let parent = b.node(json!({
        "children": [child], "mesh": mesh,
        "translation": [1.0, 2.0, 3.0], "rotation": rot.to_array(), "scale": [2.0, 2.0, 2.0],
    }));
    b.root(parent);
    let model = load(&b.glb());
    let m = &model.mesh;
    let parent_m =
        Mat4::from_scale_rotation_translation(Vec3::splat(2.0), rot, Vec3::new(1.0, 2.0, 3.0));
    // Parent first (depth-first order), then the child under both transforms.
    let expect: Vec<Vec3> = [parent_m, parent_m * child_m]
        .iter()
        .flat_map(|w| {
            TRI.chunks(3)
                .map(move |c| w.transform_point3(Vec3::from_slice(c)))
        })
        .collect();
    for (got, want) in m.positions.iter().zip(&expect) {
        assert!((*got - *want).length() < 1e-6, "{got} vs {want}");
    }
    // (1, 0, 0) scaled by 2, turned 90° about Z, moved by (1, 2, 3): (1, 4, 3); the child adds
    // its own (0, 0, 5) first, which the parent scales to (0, 0, 10).
    assert!((m.positions[1] - Vec3::new(1.0, 4.0, 3.0)).length() < 1e-6);
    assert!((m.positions[4] - Vec3::new(1.0, 4.0, 13.0)).length() < 1e-6);
    // Two mesh nodes: two parts.
    assert_eq!(m.part_count, 2);
    assert_eq!(m.triangle_part, vec![0, 1]);
    assert_eq!((model.stats.mesh_nodes, model.stats.meshes), (2, 1));
    // Computed normals follow the rotation: still +Z (rotation about Z).
    assert!(m.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
}

#[test]
fn normals_use_the_inverse_transpose_and_mirrors_keep_winding() {
    let mut b = Builder::new();
    // A triangle in the plane x + y = 1 (normal (1, 1, 0)/√2), squashed by scale (1, 4, 1).
    let p = b.floats(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0], 3);
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let n = b.floats(&[s, s, 0.0].repeat(3), 3);
    let mesh = b.mesh(json!([{"attributes": {"POSITION": p, "NORMAL": n}}]));
    let a = b.node(json!({"mesh": mesh, "scale": [1.0, 4.0, 1.0]}));
    let mirrored = b.node(json!({"mesh": mesh, "scale": [-1.0, 4.0, 1.0]}));
    b.root(a);
    b.root(mirrored);
    let m = load(&b.glb()).mesh;
    for t in 0..2 {
        let face = face_normal(&m, t);
        let vertex = m.normals[m.triangles[t][0] as usize];
        // The transformed normal is the true normal of the transformed face, and the winding
        // agrees with it, mirrored or not.
        assert!(
            (vertex - face).length() < 1e-5,
            "triangle {t}: {vertex} vs {face}"
        );
        assert!((vertex.length() - 1.0).abs() < 1e-6);
    }
    assert!((m.normals[0] - Vec3::new(4.0, 1.0, 0.0).normalize()).length() < 1e-6);
    assert!((m.normals[3] - Vec3::new(-4.0, 1.0, 0.0).normalize()).length() < 1e-6);
}

#[test]
fn non_indexed_strips_and_fans() {
    // A unit quad in XY, counter-clockwise seen from +Z, in three encodings.
    let quad_list = [
        0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0,
    ];
    let strip = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0];
    let fan = [
        0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
    ];
    for (name, positions, mode, tris) in [
        ("list", &quad_list[..], TRIANGLES, 2),
        ("strip", &strip[..], STRIP, 2),
        ("fan", &fan[..], FAN, 4),
    ] {
        let mut b = Builder::new();
        b.simple(positions, None, mode);
        let model = load(&b.glb());
        let m = &model.mesh;
        assert_eq!(m.triangles.len(), tris, "{name}");
        assert!((m.area() - 1.0).abs() < 1e-6, "{name}: area {}", m.area());
        for t in 0..tris {
            assert!(
                (face_normal(m, t) - Vec3::Z).length() < 1e-6,
                "{name} triangle {t}"
            );
        }
        assert_eq!(model.stats.computed_normals, 1);
    }
    // The same strip, indexed with u16.
    let mut b = Builder::new();
    b.simple(&strip, Some(&[0, 1, 2, 3]), STRIP);
    let m = load(&b.glb()).mesh;
    assert_eq!(m.triangles, vec![[0, 1, 2], [2, 1, 3]]);
}

#[test]
fn missing_normals_are_computed_unit_and_outward() {
    // A cube of 8 shared corners, faces wound counter-clockwise seen from outside.
    let mut p = Vec::new();
    for k in 0..8 {
        p.extend_from_slice(&[
            (k & 1) as f32 * 2.0 - 1.0,
            ((k >> 1) & 1) as f32 * 2.0 - 1.0,
            ((k >> 2) & 1) as f32 * 2.0 - 1.0,
        ]);
    }
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let idx: Vec<u16> = quads
        .iter()
        .flat_map(|q| [q[0], q[1], q[2], q[0], q[2], q[3]])
        .collect();
    let mut b = Builder::new();
    b.simple(&p, Some(&idx), TRIANGLES);
    let model = load(&b.gltf_embedded());
    let m = &model.mesh;
    assert_eq!(m.triangles.len(), 12);
    for (pos, n) in m.positions.iter().zip(&m.normals) {
        assert!((n.length() - 1.0).abs() < 1e-6);
        // Corners: an area-weighted mix of the three faces' normals, so it points into the
        // corner's octant (the weights differ with the diagonals, so not exactly diagonal).
        assert!(
            n.to_array()
                .iter()
                .zip(pos.to_array())
                .all(|(a, b)| a * b > 0.1),
            "{pos}: {n}"
        );
    }
    for t in 0..12 {
        let c = m.triangles[t]
            .iter()
            .map(|&i| m.positions[i as usize])
            .sum::<Vec3>();
        assert!(face_normal(m, t).dot(c) > 0.0, "outward winding");
    }
    assert_eq!(model.stats.computed_normals, 1);
}

#[test]
fn vertex_colours_in_every_encoding() {
    let mut b = Builder::new();
    let p = b.floats(&TRI, 3);
    let rgba8 = b.view(&[255, 0, 0, 255, 0, 255, 0, 128, 0, 0, 255, 0]);
    let c8 = b.accessor(rgba8, U8, 3, "VEC4");
    b.json["accessors"][c8]["normalized"] = json!(true);
    let rgb16: Vec<u8> = [65535u16, 0, 0, 0, 65535, 0, 0, 0, 32768]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let v16 = b.view(&rgb16);
    let c16 = b.accessor(v16, U16, 3, "VEC3");
    b.json["accessors"][c16]["normalized"] = json!(true);
    let cf = b.floats(&[0.25; 9], 3);
    let mesh = b.mesh(json!([
        {"attributes": {"POSITION": p, "COLOR_0": c8}},
        {"attributes": {"POSITION": p, "COLOR_0": c16}},
        {"attributes": {"POSITION": p, "COLOR_0": cf}},
        {"attributes": {"POSITION": p}},
    ]));
    let node = b.node(json!({ "mesh": mesh }));
    b.root(node);
    let m = load(&b.glb()).mesh;
    assert!(m.has_colors);
    assert_eq!(m.colors[0], Vec4::new(1.0, 0.0, 0.0, 1.0));
    assert!((m.colors[1] - Vec4::new(0.0, 1.0, 0.0, 128.0 / 255.0)).length() < 1e-6);
    assert_eq!(m.colors[3], Vec4::new(1.0, 0.0, 0.0, 1.0));
    assert!((m.colors[5].z - 32768.0 / 65535.0).abs() < 1e-6 && m.colors[5].w == 1.0);
    assert_eq!(m.colors[6], Vec4::new(0.25, 0.25, 0.25, 1.0));
    assert_eq!(
        m.colors[9],
        Vec4::ONE,
        "a primitive without colours gets white"
    );
    // One mesh node: one part, even with four primitives.
    assert_eq!(m.part_count, 1);
}

/// The 8-byte PNG signature and an IHDR start: enough for the loader, which keeps bytes as-is.
const PNG: &[u8] = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x01\0\0\0\x01\x08\x02\0\0\0";
const JPEG: &[u8] = &[0xFF, 0xD8, 0xFF, 0xE0, 0, 16, b'J', b'F', b'I', b'F', 0];

#[test]
fn textures_and_base_colour() {
    let mut b = Builder::new();
    let p = b.floats(&TRI, 3);
    let uv = b.floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0], 2);
    let png_view = b.view(PNG);
    use base64::Engine as _;
    let jpeg_uri = format!(
        "data:;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(JPEG)
    );
    b.json["images"] = json!([
        {"bufferView": png_view, "mimeType": "image/png"},
        {"uri": jpeg_uri},
        {"uri": "textures/wood.jpg"},
        {"uri": "missing.png"},
    ]);
    b.json["textures"] = json!([{"source": 0}, {"source": 1}, {"source": 2}, {"source": 3}]);
    b.json["materials"] = json!([
        {"name": "painted", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1.0, 1.0], "baseColorTexture": {"index": 0}}},
        {"pbrMetallicRoughness": {"baseColorTexture": {"index": 1}}, "doubleSided": true},
        {"pbrMetallicRoughness": {"baseColorTexture": {"index": 2}}},
        {"name": "lost", "pbrMetallicRoughness": {"baseColorTexture": {"index": 3}}},
    ]);
    let prims: Vec<_> = (0..4)
        .map(|k| json!({"attributes": {"POSITION": p, "TEXCOORD_0": uv}, "material": k}))
        .collect();
    let mesh = b.mesh(json!(prims));
    let node = b.node(json!({ "mesh": mesh }));
    b.root(node);
    let files = HashMap::from([("wood.jpg".to_owned(), JPEG.to_vec())]);
    let model = load_gltf(&b.gltf_external("scene.bin"), &{
        let mut f = files.clone();
        f.insert("scene.bin".to_owned(), b.bin.clone());
        f
    })
    .unwrap();
    let m = &model.mesh;
    m.assert_valid();
    assert!(m.has_uvs);
    assert_eq!(m.uvs[1], Vec2::new(1.0, 0.0));
    assert_eq!(m.materials.len(), 4);
    assert_eq!(m.materials[0].name, "painted");
    assert_eq!(m.materials[0].base_color, Vec4::new(0.5, 0.25, 1.0, 1.0));
    assert!(!m.materials[0].double_sided && m.materials[1].double_sided);
    assert_eq!(m.textures.len(), 3);
    assert_eq!(
        (m.textures[0].mime_type.as_str(), &m.textures[0].bytes[..]),
        ("image/png", PNG)
    );
    // No mime type given: detected from the bytes.
    assert_eq!(
        (m.textures[1].mime_type.as_str(), &m.textures[1].bytes[..]),
        ("image/jpeg", JPEG)
    );
    assert_eq!(m.textures[2].mime_type, "image/jpeg");
    assert_eq!(
        m.materials
            .iter()
            .map(|x| x.base_color_texture)
            .collect::<Vec<_>>(),
        vec![Some(0), Some(1), Some(2), None]
    );
    assert!(
        model
            .warnings
            .iter()
            .any(|w| w.contains("missing.png") && w.contains("'lost'")),
        "{:?}",
        model.warnings
    );
    assert_eq!(m.triangle_material, vec![0, 1, 2, 3]);
}

/// KHR_texture_transform on the base colour texture moves the texture coordinates:
/// uv' = offset + R(rotation) · scale · uv, R = [cos sin; −sin cos] (row by row); a file that
/// requires the extension loads the same, without a warning.
#[test]
fn texture_transform_moves_the_texture_coordinates() {
    for required in [false, true] {
        texture_transform_case(required);
    }
}

fn texture_transform_case(required: bool) {
    let mut b = Builder::new();
    let p = b.floats(&TRI, 3);
    let uv = b.floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0], 2);
    let png_view = b.view(PNG);
    b.json["images"] = json!([{"bufferView": png_view, "mimeType": "image/png"}]);
    b.json["textures"] = json!([{"source": 0}]);
    let transform =
        json!({"offset": [0.5, 0.0], "rotation": std::f32::consts::FRAC_PI_2, "scale": [2.0, 1.0]});
    b.json["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture":
        {"index": 0, "extensions": {"KHR_texture_transform": transform}}}}]);
    b.json["extensionsUsed"] = json!(["KHR_texture_transform"]);
    if required {
        b.json["extensionsRequired"] = json!(["KHR_texture_transform"]);
    }
    let mesh = b.mesh(json!([{"attributes": {"POSITION": p, "TEXCOORD_0": uv}, "material": 0}]));
    let node = b.node(json!({ "mesh": mesh }));
    b.root(node);
    let model = load(&b.glb());
    assert!(
        model.warnings.is_empty(),
        "required {required}: {:?}",
        model.warnings
    );
    let m = model.mesh;
    for (got, want) in m.uvs.iter().zip([(0.5, 0.0), (0.5, -2.0), (1.5, 0.0)]) {
        assert!(got.distance(Vec2::from(want)) < 1e-6, "{got} vs {want:?}");
    }
}

#[test]
fn sparse_accessor_and_no_scene() {
    let mut b = Builder::new();
    // Base positions all zero (no bufferView); the sparse part sets vertices 1 and 2.
    let ix = b.view(&[1, 2]);
    let vals: Vec<u8> = [1.0f32, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let vv = b.view(&vals);
    b.json["accessors"] = json!([{
        "componentType": FLOAT, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0],
        "sparse": {"count": 2, "indices": {"bufferView": ix, "componentType": U8}, "values": {"bufferView": vv}},
    }]);
    b.mesh(json!([{"attributes": {"POSITION": 0}}]));
    // No scenes and no nodes: every mesh is loaded once.
    b.json.as_object_mut().unwrap().remove("scene");
    b.json.as_object_mut().unwrap().remove("scenes");
    let m = load(&b.glb()).mesh;
    assert_eq!(m.positions, vec![Vec3::ZERO, Vec3::X, Vec3::Y]);
}

#[test]
fn degenerate_triangles_are_dropped_and_counted() {
    let mut b = Builder::new();
    let p = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 0.0];
    // A good triangle, a repeated corner, three collinear corners.
    b.simple(&p, Some(&[0, 1, 2, 0, 0, 2, 0, 1, 3]), TRIANGLES);
    let model = load(&b.glb());
    assert_eq!(model.mesh.triangles.len(), 1);
    assert_eq!(model.stats.degenerate_triangles, 2);
    assert_eq!(model.stats.source_triangles, 3);
    assert!(
        model.warnings.iter().any(|w| w.contains("2 degenerate")),
        "{:?}",
        model.warnings
    );
}

#[test]
fn points_and_lines_are_skipped_with_a_warning() {
    let mut b = Builder::new();
    b.simple(&TRI, None, TRIANGLES);
    b.simple(&TRI, None, 1); // LINES
    let model = load(&b.glb());
    assert_eq!(model.stats.skipped_primitives, 1);
    assert!(model.warnings.iter().any(|w| w.contains("lines")));
    assert_eq!(
        model.mesh.part_count, 1,
        "a node without triangles is no part"
    );
}

// ---- errors ------------------------------------------------------------------------------

#[test]
fn garbage_truncated_and_empty_input() {
    assert!(error(b"").contains("empty"));
    let e = error(b"\x00\x01garbage");
    assert!(e.contains("not a glTF file") && e.contains(".glb"), "{e}");
    let good = one_triangle().glb();
    for cut in [0, 5, 11, 12, 19, 20, 40, good.len() - 1] {
        let e = error(&good[..cut]);
        assert!(
            e.contains("truncated") || e.contains("empty"),
            "cut at {cut}: {e}"
        );
    }
    let mut v1 = good.clone();
    v1[4] = 1;
    assert!(error(&v1).contains("only glTF 2.0"));
}

#[test]
fn invalid_json_and_schema() {
    let e = error(br#"{"asset": {"version": "2.0"}, "meshes": [ "#);
    assert!(e.contains("JSON is invalid") && e.contains("line 1"), "{e}");
    let e = error(br#"{"meshes": []}"#);
    assert!(e.contains("asset"), "{e}");
    let e = error(br#"{"asset": {"version": "1.0"}}"#);
    assert!(e.contains("only glTF 2.0"), "{e}");
    let e = error(br#"{"asset": {"version": "2.0"}, "accessors": [{"count": -1}]}"#);
    assert!(e.contains("not a valid glTF 2.0 document"), "{e}");
}

#[test]
fn out_of_range_references() {
    let mut b = one_triangle();
    b.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(99);
    let e = error(&b.glb());
    assert!(e.contains("accessor 99") && e.contains("POSITION"), "{e}");

    let mut b = one_triangle();
    b.json["meshes"][0]["primitives"][0]["indices"] = json!(b.indices_u16(&[0, 1, 7]));
    let e = error(&b.glb());
    assert!(
        e.contains("index 2 is 7") && e.contains("out of range"),
        "{e}"
    );

    let mut b = one_triangle();
    b.json["accessors"][0]["count"] = json!(1000);
    let e = error(&b.glb());
    assert!(
        e.contains("needs 1000 elements") && e.contains("bufferView 0"),
        "{e}"
    );

    let mut b = one_triangle();
    b.json["bufferViews"][1]["byteLength"] = json!(1 << 20);
    let e = error(&b.glb());
    assert!(e.contains("bufferView 1") && e.contains("buffer 0"), "{e}");

    let mut b = one_triangle();
    b.json["nodes"][0]["mesh"] = json!(5);
    assert!(error(&b.glb()).contains("mesh 5"));

    let mut b = one_triangle();
    b.json["scenes"][0]["nodes"] = json!([3]);
    assert!(error(&b.glb()).contains("node 3"));

    let mut b = one_triangle();
    b.json["nodes"][0]["children"] = json!([0]);
    assert!(error(&b.glb()).contains("appears twice"));

    let mut b = one_triangle();
    b.json["meshes"][0]["primitives"][0]["attributes"] = json!({"NORMAL": 1});
    assert!(error(&b.glb()).contains("no POSITION"));

    let mut b = one_triangle();
    b.json["accessors"][0]["componentType"] = json!(U32);
    let e = error(&b.glb());
    assert!(
        e.contains("POSITION") && e.contains("u32") && e.contains("normalized u16"),
        "{e}"
    );
}

#[test]
fn missing_binary_chunk() {
    let b = one_triangle();
    let json = b.gltf_external("x.bin");
    let mut v: serde_json::Value = serde_json::from_slice(&json).unwrap();
    v["buffers"][0].as_object_mut().unwrap().remove("uri");
    let e = error(&glb(&serde_json::to_vec(&v).unwrap(), &[]));
    assert!(e.contains("binary chunk"), "{e}");
}

#[test]
fn required_extensions_that_cannot_be_decoded() {
    for (name, feature) in [
        ("KHR_draco_mesh_compression", "Draco"),
        ("EXT_mesh_gpu_instancing", "instancing"),
    ] {
        let mut b = one_triangle();
        b.json["extensionsUsed"] = json!([name]);
        b.json["extensionsRequired"] = json!([name]);
        let e = error(&b.glb());
        assert!(
            e.contains(name) && e.contains("re-export") && e.contains(feature),
            "{e}"
        );
        // Draco's refusal says how to decompress the file; the other has no such command.
        assert_eq!(
            e.contains("`npx @gltf-transform/cli copy in.glb out.glb`"),
            feature == "Draco",
            "{e}"
        );
    }
    // Several at once: all named in one message (each once), the decoded ones not.
    let mut b = one_triangle();
    let names = [
        "KHR_draco_mesh_compression",
        "KHR_mesh_quantization",
        "EXT_mesh_gpu_instancing",
        "EXT_meshopt_compression",
        "KHR_draco_mesh_compression",
    ];
    b.json["extensionsUsed"] = json!(names);
    b.json["extensionsRequired"] = json!(names);
    let e = error(&b.glb());
    assert!(
        e.contains("extensions KHR_draco_mesh_compression, EXT_mesh_gpu_instancing,")
            && e.contains("without Draco mesh compression or GPU instancing")
            && !e.contains("quantization")
            && !e.contains("meshopt"),
        "{e}"
    );
    // Decoded: loaded without a word.
    for name in [
        "KHR_mesh_quantization",
        "EXT_meshopt_compression",
        "KHR_meshopt_compression",
    ] {
        let mut b = one_triangle();
        b.json["extensionsRequired"] = json!([name]);
        assert!(load(&b.glb()).warnings.is_empty(), "{name}");
    }
    // Unknown but harmless: loaded with a warning.
    let mut b = one_triangle();
    b.json["extensionsRequired"] = json!(["KHR_materials_unlit"]);
    let model = load(&b.glb());
    assert!(model
        .warnings
        .iter()
        .any(|w| w.contains("KHR_materials_unlit")));
}

#[test]
fn non_finite_positions() {
    let mut b = Builder::new();
    b.simple(
        &[0.0, 0.0, 0.0, f32::NAN, 0.0, 0.0, 0.0, 1.0, 0.0],
        None,
        TRIANGLES,
    );
    let e = error(&b.glb());
    assert!(
        e.contains("vertex 1") && e.contains("NaN or infinite"),
        "{e}"
    );
    let mut b = Builder::new();
    b.simple(&TRI, None, TRIANGLES);
    b.json["nodes"][0]["scale"] = json!([3e38, 3e38, 3e38]);
    b.json["nodes"][0]["translation"] = json!([3e38, 0, 0]);
    let e = error(&b.glb());
    assert!(e.contains("infinity"), "{e}");
}

#[test]
fn nothing_to_break() {
    let mut b = Builder::new();
    b.simple(&TRI, None, 0); // POINTS
    let e = error(&b.glb());
    assert!(
        e.contains("no triangles") && e.contains("points or lines"),
        "{e}"
    );
    let e = error(br#"{"asset": {"version": "2.0"}}"#);
    assert!(e.contains("no meshes"), "{e}");
    let mut b = Builder::new();
    b.simple(&[0.0; 9], None, TRIANGLES);
    let e = error(&b.glb());
    assert!(e.contains("zero area"), "{e}");
}

#[test]
fn size_limits() {
    // 5 M + 1 triangles declared by an accessor with no data: refused before allocation.
    let mut b = Builder::new();
    b.json["accessors"] = json!([{"componentType": FLOAT, "count": 3 * (MAX_TRIANGLES + 1), "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 0]}]);
    let mesh = b.mesh(json!([{"attributes": {"POSITION": 0}}]));
    let node = b.node(json!({ "mesh": mesh }));
    b.root(node);
    let e = error(&b.glb());
    assert!(
        e.contains("5000001 triangles") && e.contains("limits") && e.contains("decimate"),
        "{e}"
    );
    // A mesh instanced many times counts every time.
    let mut b = Builder::new();
    b.json["accessors"] = json!([{"componentType": FLOAT, "count": 3_000_000, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 0]}]);
    let mesh = b.mesh(json!([{"attributes": {"POSITION": 0}}]));
    for _ in 0..6 {
        let node = b.node(json!({ "mesh": mesh }));
        b.root(node);
    }
    assert!(error(&b.glb()).contains("6000000 triangles"));
    // Bytes: a zeroed allocation is lazily mapped, so this costs no real memory.
    let big = vec![0u8; MAX_INPUT_BYTES + 1];
    let e = load_gltf(&big, &NoResources).unwrap_err();
    assert!(matches!(e, LoadError::TooLarge { .. }), "{e}");
    assert!(e.to_string().contains("too large"));
}

/// The buffers as the loader finds them, for decoders outside it (the page's Draco decoder):
/// whatever the file requires, the binary chunk, data URIs and supplied files, each cut to
/// its length, and nothing for a file not supplied.
#[test]
fn buffer_contents_are_found_as_the_loader_finds_them() {
    use base64::Engine as _;
    let mut b = one_triangle();
    b.json["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
    b.json["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    let data = base64::engine::general_purpose::STANDARD.encode([1u8, 2, 3, 4, 5]);
    let mut json = b.with_buffer(None);
    json["buffers"] = json!([
        {"byteLength": b.bin.len()},
        {"uri": format!("data:application/octet-stream;base64,{data}"), "byteLength": 4},
        {"uri": "parts/draco%20data.bin", "byteLength": 2},
        {"uri": "missing.bin", "byteLength": 2},
    ]);
    let files = HashMap::from([("parts/draco data.bin".to_owned(), vec![9u8, 8, 7])]);
    let file = glb(&serde_json::to_vec(&json).unwrap(), &b.bin);
    let buffers = blastfield::model::buffer_contents(&file, &files).unwrap();
    assert_eq!(
        buffers,
        [
            Some(b.bin.clone()),
            Some(vec![1, 2, 3, 4]),
            Some(vec![9, 8]),
            None
        ]
    );
    assert!(blastfield::model::buffer_contents(b"not glTF", &files).is_err());
}
