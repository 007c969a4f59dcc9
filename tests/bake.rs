//! The baked `.glb` read back with the gltf crate: every fragment's animated node transform
//! reproduces the simulation's world positions at the sample times (1e-5 m in the plain form;
//! the compact form, decoded with meshoptimizer-rs, within 10⁻³ of the model's diagonal),
//! fragments at rest have no channels, accessor bounds are right, and the bytes are
//! deterministic.

use blastfield::bake::{bake_glb, bake_glb_with_stats, BakeError, BakeOptions};
use blastfield::fracture::{FractureParams, FractureReport, Fractured, RenderMesh};
use blastfield::model::{load_gltf, teapot_default, NoResources};
use blastfield::scene::{Scene, Settings};
use blastfield::sim::{BlastParams, BlastSpec, FragmentState, Simulation};
use glam::{Quat, Vec3, Vec4};
use gltf::animation::util::ReadOutputs;
use gltf::animation::Property;

fn teapot_scene(pieces: u32, blasts: &[BlastSpec]) -> Scene {
    let cut = FractureParams {
        pieces,
        ..FractureParams::default()
    };
    Scene::new(&teapot_default(), &cut, &Settings::default(), blasts).expect("teapot scene")
}

/// A channel's keys: times and values (3 or 4 floats).
struct Keys {
    times: Vec<f32>,
    values: Vec<Vec<f32>>,
}

impl Keys {
    /// LINEAR interpolation at `t` (clamped at the ends; slerp for rotations).
    fn eval(&self, t: f32) -> Vec<f32> {
        let n = self.times.len();
        if t <= self.times[0] {
            return self.values[0].clone();
        }
        if t >= self.times[n - 1] {
            return self.values[n - 1].clone();
        }
        let i = self.times.partition_point(|&x| x <= t) - 1;
        if self.times[i] == t {
            return self.values[i].clone();
        }
        let s = (t - self.times[i]) / (self.times[i + 1] - self.times[i]);
        let (a, b) = (&self.values[i], &self.values[i + 1]);
        if a.len() == 4 {
            let q = Quat::from_slice(a).slerp(Quat::from_slice(b), s);
            q.to_array().to_vec()
        } else {
            a.iter().zip(b).map(|(x, y)| x + (y - x) * s).collect()
        }
    }
}

/// What the file says about each node: static TRS, animation keys, mesh positions.
struct Node {
    name: String,
    translation: Vec3,
    rotation: Quat,
    scale: Vec3,
    moves: Option<Keys>,
    turns: Option<Keys>,
    positions: Vec<Vec3>,
}

impl Node {
    /// The node's animated translation and rotation at time `t` (its rest values when it has
    /// no channel).
    fn pose(&self, t: f32) -> (Vec3, Quat) {
        let p = self
            .moves
            .as_ref()
            .map_or(self.translation, |k| Vec3::from_slice(&k.eval(t)));
        let q = self
            .turns
            .as_ref()
            .map_or(self.rotation, |k| Quat::from_slice(&k.eval(t)));
        (p, q)
    }
}

/// The nodes of a bake; `exact`: its keys are the simulation's floats (not quantised), so
/// no run of three equal keys is left.
fn read_back(bytes: &[u8], exact: bool) -> Vec<Node> {
    let file = gltf::Gltf::from_slice(bytes).expect("gltf crate parses the bake");
    let blob = file.blob.as_deref().expect("BIN chunk");
    let buffers = |b: gltf::Buffer| (b.index() == 0).then_some(blob);
    assert_eq!(
        file.document.as_json().asset.generator.as_deref(),
        Some("blastfield")
    );
    assert_eq!(file.document.scenes().count(), 1);
    let mut nodes: Vec<Node> = file
        .document
        .nodes()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            Node {
                name: n.name().unwrap_or_default().to_owned(),
                translation: Vec3::from(t),
                rotation: Quat::from_array(r),
                scale: Vec3::from(s),
                moves: None,
                turns: None,
                positions: n.mesh().map_or_else(Vec::new, |m| mesh_positions(&m, blob)),
            }
        })
        .collect();
    for anim in file.document.animations() {
        for ch in anim.channels() {
            attach_channel(&mut nodes, &ch, buffers, exact);
        }
    }
    nodes
}

/// A float array of the JSON as a `Vec3`.
fn json_vec3(v: &gltf::json::Value) -> Vec3 {
    Vec3::from_slice(
        &v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect::<Vec<_>>(),
    )
}

/// Every primitive's positions, each checked: indexed, with normals, accessor bounds equal to
/// the data's.
fn mesh_positions(mesh: &gltf::Mesh<'_>, blob: &[u8]) -> Vec<Vec3> {
    let buffers = |b: gltf::Buffer| (b.index() == 0).then_some(blob);
    let mut positions = Vec::new();
    for p in mesh.primitives() {
        let pos = p.get(&gltf::Semantic::Positions).expect("POSITION");
        let (lo, hi) = (pos.min().expect("min"), pos.max().expect("max"));
        let reader = p.reader(buffers);
        let pts: Vec<Vec3> = reader
            .read_positions()
            .expect("positions")
            .map(Vec3::from)
            .collect();
        assert!(p.get(&gltf::Semantic::Normals).is_some(), "NORMAL");
        assert!(reader.read_indices().is_some(), "indexed");
        let (mut mn, mut mx) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for q in &pts {
            mn = mn.min(*q);
            mx = mx.max(*q);
        }
        assert_eq!(json_vec3(&lo), mn, "POSITION min");
        assert_eq!(json_vec3(&hi), mx, "POSITION max");
        positions.extend(pts);
    }
    positions
}

/// Reads one animation channel, checks its keys and hands them to the node it targets.
fn attach_channel<'a, 's, F>(
    nodes: &mut [Node],
    ch: &gltf::animation::Channel<'a>,
    buffers: F,
    exact: bool,
) where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
{
    let input = ch.sampler().input();
    let reader = ch.reader(buffers);
    let times: Vec<f32> = reader.read_inputs().expect("inputs").collect();
    let (lo, hi) = (input.min().expect("min"), input.max().expect("max"));
    assert_eq!(lo.as_array().unwrap()[0].as_f64().unwrap() as f32, times[0]);
    assert_eq!(
        hi.as_array().unwrap()[0].as_f64().unwrap() as f32,
        *times.last().unwrap()
    );
    assert!(times.windows(2).all(|w| w[0] < w[1]), "increasing times");
    assert_eq!(
        ch.sampler().interpolation(),
        gltf::animation::Interpolation::Linear
    );
    let values: Vec<Vec<f32>> = match reader.read_outputs().expect("outputs") {
        ReadOutputs::Translations(it) => it.map(|v| v.to_vec()).collect(),
        ReadOutputs::Rotations(r) => r.into_f32().map(|v| v.to_vec()).collect(),
        _ => panic!("only translation and rotation channels"),
    };
    assert_eq!(values.len(), times.len());
    // Runs of equal keys keep only their ends.
    assert!(
        !exact || values.windows(3).all(|w| !(w[0] == w[1] && w[1] == w[2])),
        "a run of three equal keys"
    );
    let node = &mut nodes[ch.target().node().index()];
    let keys = Some(Keys { times, values });
    match ch.target().property() {
        Property::Translation => {
            assert!(node.moves.is_none());
            node.moves = keys;
        }
        Property::Rotation => {
            assert!(node.turns.is_none());
            let k = keys.as_ref().unwrap();
            for w in k.values.windows(2) {
                let d = Quat::from_slice(&w[0]).dot(Quat::from_slice(&w[1]));
                assert!(d >= 0.0, "rotation keys in one hemisphere");
            }
            node.turns = keys;
        }
        p => panic!("unexpected channel {p:?}"),
    }
}

#[test]
fn baked_teapot_matches_the_simulation() {
    let mut scene = teapot_scene(86, &[]);
    let opts = BakeOptions::default();
    let t0 = std::time::Instant::now();
    let (bytes, stats) = bake_glb_with_stats(&mut scene, &opts).expect("bake");
    println!(
        "baked teapot, 86 pieces, 3 s at 30 fps: {} bytes, {} nodes, {} keys in {} channels, {:.0} ms",
        bytes.len(),
        stats.nodes,
        stats.keys,
        stats.channels,
        t0.elapsed().as_secs_f64() * 1e3
    );
    // The compact form (quantised, meshopt-compressed) meets the requirement of 2 MB.
    assert!(bytes.len() <= 2_000_000, "{} bytes", bytes.len());
    assert_eq!(stats.samples, 91);
    // Within 10⁻³ of the model's diagonal: the quantisation's bound (positions to S / 1023,
    // rotations to 16 bits, translations to 20-bit mantissas).
    let diagonal = {
        let b = teapot_default().bounds().expect("bounds");
        (b.max - b.min).length()
    };
    let nodes = read_back(&decompress(&bytes), false);
    matches_the_simulation(&nodes, &scene, 1e-3 * diagonal);

    // The plain form: float vertices and keys, exact to 1e-5 m.
    let plain = BakeOptions {
        uncompressed: true,
        ..opts
    };
    let (plain_bytes, plain_stats) = bake_glb_with_stats(&mut scene, &plain).unwrap();
    println!("uncompressed: {} bytes", plain_bytes.len());
    assert!(
        plain_bytes.len() < 10_000_000,
        "{} bytes",
        plain_bytes.len()
    );
    let plain_nodes = read_back(&plain_bytes, true);
    matches_the_simulation(&plain_nodes, &scene, 1e-5);
    // The loader reads both forms as the same scene at rest: the same triangles, within the
    // tolerance.
    let compact_mesh = load_gltf(&bytes, &NoResources).expect("the loader decodes the bake");
    let plain_mesh = load_gltf(&plain_bytes, &NoResources).unwrap();
    assert!(
        compact_mesh.warnings.is_empty(),
        "{:?}",
        compact_mesh.warnings
    );
    assert_eq!(compact_mesh.stats.source_triangles, stats.triangles);
    assert_eq!(plain_mesh.stats.source_triangles, plain_stats.triangles);
    // Only slivers thinner than the quantisation step are dropped (the compact form has no
    // zero-area triangle).
    assert!(stats.triangles * 100 >= plain_stats.triangles * 99);
    let (a, b) = (
        compact_mesh.mesh.bounds().unwrap(),
        plain_mesh.mesh.bounds().unwrap(),
    );
    assert!((a.min - b.min).abs().max_element() <= 1e-3 * diagonal);
    assert!((a.max - b.max).abs().max_element() <= 1e-3 * diagonal);
    // The compact meshes are the plain ones, within the tolerance (vertices reordered).
    for (c, p) in nodes.iter().zip(&plain_nodes) {
        assert!(c.positions.len() <= p.positions.len(), "{}", c.name);
        for x in c.positions.iter().step_by(37) {
            let nearest = p
                .positions
                .iter()
                .map(|y| x.distance(*y))
                .fold(f32::MAX, f32::min);
            assert!(
                nearest <= 1e-3 * diagonal,
                "{}: {x} is {nearest} m off",
                c.name
            );
        }
    }

    // Deterministic: the same scene baked again, and a fresh identical scene, give the same bytes.
    let mut reference = teapot_scene(86, &[]);
    assert_eq!(bake_glb(&mut scene, &opts).unwrap(), bytes);
    assert_eq!(bake_glb(&mut reference, &opts).unwrap(), bytes);
    assert_eq!(bake_glb(&mut reference, &plain).unwrap(), plain_bytes);
}

/// Every node's animated transform puts its mesh's vertices where an identical scene's
/// simulation has them at the sample times, within `tolerance` (m); the rest pose is the
/// fragment's centre; exactly the fragments that move have channels.
fn matches_the_simulation(nodes: &[Node], scene: &Scene, tolerance: f32) {
    let n = scene.fractured.fragments.len();
    assert_eq!(nodes.len(), n);
    // Reference: an identical scene stepped to each sample's step.
    let mut reference = teapot_scene(86, &[]);
    let tau = f64::from(reference.sim.params().tau);
    let centres = reference.sim.fragments().rest_centre.clone();
    for (i, node) in nodes.iter().enumerate() {
        assert_eq!(node.name, format!("fragment_{i}"));
        assert_eq!(node.translation, centres[i], "rest pose");
        assert_eq!(node.rotation, Quat::IDENTITY);
        assert_eq!(node.scale, Vec3::ONE);
        let frag = &scene.fractured.fragments[i];
        assert!(!node.positions.is_empty());
        assert!(node.positions.len() <= frag.vertices.len());
    }
    let mut checked = 0;
    for k in [0usize, 1, 2, 7, 15, 29, 30, 45, 61, 90] {
        let t = (k as f64 / 30.0) as f32;
        let step = (k as f64 / 30.0 / tau + 1e-6).floor() as u64;
        while reference.sim.steps() < step {
            reference.sim.step();
        }
        let f = reference.sim.fragments();
        for (i, node) in nodes.iter().enumerate() {
            let (p, q) = node.pose(t);
            let (tr, rot) = f.transform(i);
            let stride = (node.positions.len() / 7).max(1);
            for x in node.positions.iter().step_by(stride) {
                let baked = p + q * *x;
                let simulated = tr + rot * (*x + centres[i]);
                let err = (baked - simulated).abs().max_element();
                assert!(
                    err <= tolerance,
                    "fragment {i} at t = {t}: baked {baked} vs simulated {simulated} ({err:e} m)"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 5000, "{checked}");
    // Every fragment this blast reaches moves, so each has both channels here.
    let moving = nodes.iter().filter(|n| n.moves.is_some()).count();
    let still = reference.sim.fragments().count(FragmentState::Still);
    assert_eq!(
        moving,
        n - still,
        "channels for exactly the fragments that moved"
    );
}

#[test]
fn fragments_at_rest_have_no_channels() {
    // A blast off the spout side: after 0.05 s its front has reached only the near fragments.
    let side = [BlastSpec::at(Vec3::new(0.4, 0.08, 0.0))];
    let mut scene = teapot_scene(40, &side);
    let opts = BakeOptions {
        seconds: 0.05,
        fps: 60.0,
        every_step: false,
        uncompressed: true,
    };
    let bytes = bake_glb(&mut scene, &opts).unwrap();
    let nodes = read_back(&bytes, true);
    let f = scene.sim.fragments();
    let still = f.count(FragmentState::Still);
    assert!(still > 0 && still < f.len(), "{still} of {} still", f.len());
    for (i, node) in nodes.iter().enumerate() {
        let moved = f.state[i] != FragmentState::Still;
        assert_eq!(node.moves.is_some(), moved, "fragment {i} translation");
        assert_eq!(node.turns.is_some(), moved, "fragment {i} rotation");
    }

    // A blast that goes off after the bake's end: nothing moves, no animation at all.
    let late = [BlastSpec {
        point: Vec3::new(0.0, 0.05, 0.0),
        delay: 5.0,
    }];
    let mut quiet = teapot_scene(40, &late);
    let plain = BakeOptions {
        uncompressed: true,
        ..BakeOptions::default()
    };
    let bytes = bake_glb(&mut quiet, &plain).unwrap();
    let file = gltf::Gltf::from_slice(&bytes).unwrap();
    assert_eq!(file.document.animations().count(), 0);
    assert_eq!(
        file.document.nodes().count(),
        quiet.fractured.fragments.len()
    );
}

#[test]
fn every_step_samples_each_step() {
    let mut scene = teapot_scene(20, &[]);
    let opts = BakeOptions {
        seconds: 0.5,
        fps: f32::NAN, // ignored
        every_step: true,
        uncompressed: true,
    };
    let (bytes, stats) = bake_glb_with_stats(&mut scene, &opts).unwrap();
    assert_eq!(stats.samples, 51);
    assert_eq!(stats.steps, 50);
    let nodes = read_back(&bytes, true);
    let mut reference = teapot_scene(20, &[]);
    let centres = reference.sim.fragments().rest_centre.clone();
    for step in [0u64, 1, 10, 33, 50] {
        while reference.sim.steps() < step {
            reference.sim.step();
        }
        let t = (step as f64 * f64::from(reference.sim.params().tau)) as f32;
        let f = reference.sim.fragments();
        for (i, node) in nodes.iter().enumerate() {
            let (p, q) = node.pose(t);
            let (tr, rot) = f.transform(i);
            let x = node.positions[0];
            let err = ((p + q * x) - (tr + rot * (x + centres[i])))
                .abs()
                .max_element();
            assert!(err <= 1e-5, "fragment {i}, step {step}: {err:e}");
        }
    }
}

#[test]
fn bad_options_and_empty_scenes_are_errors() {
    let mut scene = teapot_scene(10, &[]);
    let with = |seconds: f32, fps: f32| BakeOptions {
        seconds,
        fps,
        every_step: false,
        uncompressed: false,
    };
    for s in [0.0, -1.0, f32::NAN, f32::INFINITY, 600.5] {
        let e = bake_glb(&mut scene, &with(s, 30.0)).unwrap_err();
        assert!(matches!(e, BakeError::Seconds(_)), "{s}: {e:?}");
        assert!(e.to_string().contains("seconds"), "{e}");
    }
    for fps in [0.0, -30.0, f32::NAN, f32::INFINITY] {
        let e = bake_glb(&mut scene, &with(3.0, fps)).unwrap_err();
        assert!(matches!(e, BakeError::Fps(_)), "{fps}: {e:?}");
        assert!(e.to_string().contains("frames per second"), "{e}");
    }
    let e = bake_glb(&mut scene, &with(600.0, 1000.0)).unwrap_err();
    assert_eq!(e, BakeError::TooManyKeys { keys: 600_001 });
    assert!(e.to_string().contains("keys per channel"), "{e}");

    let mut empty = Scene {
        bounds: scene.bounds,
        fractured: Fractured {
            render: RenderMesh::default(),
            fragments: Vec::new(),
            materials: scene.fractured.materials.clone(),
            interior_material: scene.fractured.interior_material,
            seeds: Vec::new(),
            report: FractureReport::default(),
        },
        sim: Simulation::new(
            BlastParams::default(),
            &[] as &[blastfield::sim::FragmentShape],
            &[BlastSpec::at(Vec3::ZERO)],
        )
        .unwrap(),
        scale: scene.scale,
        start_view: scene.start_view,
        default_blast: Vec3::ZERO,
        settings: Settings::default(),
    };
    let e = bake_glb(&mut empty, &BakeOptions::default()).unwrap_err();
    assert_eq!(e, BakeError::EmptyScene);
    assert!(!e.to_string().is_empty());
}

#[test]
fn the_file_holds_what_the_stats_count() {
    let mut scene = teapot_scene(20, &[]);
    // A name that JSON must escape survives the trip.
    let name = "outer \"shell\" \\ \n\t\u{1} é";
    scene.fractured.materials[0].name = name.to_owned();
    let opts = BakeOptions {
        seconds: 0.5,
        fps: 20.0,
        every_step: false,
        uncompressed: true,
    };
    let (bytes, stats) = bake_glb_with_stats(&mut scene, &opts).unwrap();
    let file = gltf::Gltf::from_slice(&bytes).expect("gltf crate parses and validates the bake");
    let doc = &file.document;
    let fr = &scene.fractured;

    // Nodes, the scene, meshes.
    assert_eq!(stats.nodes, fr.fragments.len());
    assert_eq!(doc.nodes().count(), stats.nodes);
    let blast = doc.default_scene().expect("a default scene");
    assert_eq!(blast.name(), Some("blast"));
    assert_eq!(blast.nodes().count(), stats.nodes);
    let with_mesh: Vec<_> = doc
        .nodes()
        .filter_map(|n| Some((n.name()?, n.mesh()?)))
        .collect();
    assert_eq!(with_mesh.len(), doc.meshes().count());
    assert!(with_mesh
        .iter()
        .all(|(node, mesh)| mesh.name() == Some(node)));

    // Materials: one per fracture material, as the module docs describe them.
    assert_eq!(doc.materials().count(), fr.materials.len());
    for (m, src) in doc.materials().zip(&fr.materials) {
        assert_eq!(m.name(), Some(src.name.as_str()));
        let pbr = m.pbr_metallic_roughness();
        let base = src.base_color.clamp(Vec4::ZERO, Vec4::ONE).to_array();
        assert_eq!(pbr.base_color_factor(), base);
        assert_eq!((pbr.metallic_factor(), pbr.roughness_factor()), (0.0, 0.8));
        assert_eq!(m.double_sided(), src.double_sided);
    }
    assert_eq!(doc.materials().next().unwrap().name(), Some(name));

    // Primitives: the vertices and triangles the stats count.
    let (mut vertices, mut triangles) = (0, 0);
    for p in doc.meshes().flat_map(|m| m.primitives()) {
        assert_eq!(p.mode(), gltf::mesh::Mode::Triangles);
        assert!(p.material().index().is_some());
        vertices += p.get(&gltf::Semantic::Positions).unwrap().count();
        triangles += p.indices().expect("indexed").count() / 3;
    }
    assert_eq!((vertices, triangles), (stats.vertices, stats.triangles));

    // One animation with the channels and keys the stats count.
    assert_eq!(doc.animations().count(), 1);
    let anim = doc.animations().next().unwrap();
    assert_eq!(anim.name(), Some("blast"));
    assert_eq!(anim.channels().count(), stats.channels);
    assert!(stats.channels > 0);
    let keys: usize = anim.channels().map(|c| c.sampler().input().count()).sum();
    assert_eq!(keys, stats.keys);
    for c in anim.channels() {
        assert_eq!(c.sampler().output().count(), c.sampler().input().count());
    }

    // One buffer: the BIN chunk; views 4-byte aligned inside it; every accessor on a view.
    let blob = file.blob.as_deref().expect("BIN chunk");
    assert_eq!(doc.buffers().count(), 1);
    assert_eq!(doc.buffers().next().unwrap().length(), blob.len());
    for v in doc.views() {
        assert_eq!(v.offset() % 4, 0);
        assert!(v.length() > 0 && v.offset() + v.length() <= blob.len());
    }
    assert!(doc.accessors().all(|a| a.view().is_some()));
}

/// The compact bake as the plain file a decoder gives: each meshopt view decoded (with
/// meshoptimizer-rs, as the loader does), each quantised accessor back to floats (normalised
/// integers ÷ their maximum, positions times their node's scale, which becomes 1), and
/// rotation keys flipped into one hemisphere as a shortest-path slerp reads them (the
/// quaternion filter keeps the largest component positive).
fn decompress(glb: &[u8]) -> Vec<u8> {
    use meshoptimizer_rs::codec::{self, Filter, Mode};
    let word = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    let json_len = word(12);
    let mut doc: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let bin = &glb[28 + json_len..28 + json_len + word(20 + json_len)];
    assert_eq!(
        doc["extensionsRequired"],
        serde_json::json!(["EXT_meshopt_compression", "KHR_mesh_quantization"])
    );
    assert_eq!(
        doc["buffers"][1]["extensions"]["EXT_meshopt_compression"]["fallback"],
        true
    );
    let views: Vec<(Vec<u8>, usize)> = doc["bufferViews"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| {
            let e = &v["extensions"]["EXT_meshopt_compression"];
            let n = |k: &str| e[k].as_u64().unwrap() as usize;
            let src = &bin[n("byteOffset")..n("byteOffset") + n("byteLength")];
            let mode = Mode::parse(e["mode"].as_str().unwrap()).unwrap();
            let filter = Filter::parse(e["filter"].as_str().unwrap_or("NONE")).unwrap();
            let mut ws = meshoptimizer_rs::Workspace::default();
            let stride = n("byteStride");
            let data = codec::decode_buffer_view(mode, filter, n("count"), stride, src, &mut ws)
                .expect("the bake's views decode");
            (data, stride)
        })
        .collect();
    let scales = node_scales(&mut doc);
    let mut blob = Vec::new();
    let accessors = doc["accessors"].as_array_mut().unwrap();
    let mut new_views = Vec::new();
    for (a, accessor) in accessors.iter_mut().enumerate() {
        let (data, stride) = &views[accessor["bufferView"].as_u64().unwrap() as usize];
        let bytes = plain_accessor(accessor, data, *stride, scales.get(&a).copied());
        while blob.len() % 4 != 0 {
            blob.push(0);
        }
        new_views.push(
            serde_json::json!({"buffer": 0, "byteOffset": blob.len(), "byteLength": bytes.len()}),
        );
        accessor["bufferView"] = new_views.len().checked_sub(1).unwrap().into();
        accessor["byteOffset"] = 0.into();
        blob.extend_from_slice(&bytes);
    }
    doc["bufferViews"] = new_views.into();
    doc["buffers"] = serde_json::json!([{ "byteLength": blob.len() }]);
    let object = doc.as_object_mut().unwrap();
    object.remove("extensionsUsed");
    object.remove("extensionsRequired");
    blastfield::model::glb::write(&serde_json::to_vec(&doc).unwrap(), &[&blob])
}

/// Each POSITION accessor's node scale (the nodes' scales are then set to 1).
fn node_scales(doc: &mut serde_json::Value) -> std::collections::HashMap<usize, f32> {
    let mut scales = std::collections::HashMap::new();
    let meshes = doc["meshes"].clone();
    for node in doc["nodes"].as_array_mut().unwrap() {
        let Some(mesh) = node["mesh"].as_u64() else {
            continue;
        };
        let s = node["scale"][0].as_f64().unwrap() as f32;
        let axes = node["scale"].as_array().unwrap();
        assert!(axes.iter().all(|a| *a == axes[0]), "a uniform scale");
        node.as_object_mut().unwrap().remove("scale");
        for p in meshes[mesh as usize]["primitives"].as_array().unwrap() {
            scales.insert(p["attributes"]["POSITION"].as_u64().unwrap() as usize, s);
        }
    }
    scales
}

/// One accessor's decoded bytes (a view of elements `stride` bytes apart) as the plain file
/// stores them (floats, or the indices as they are); `scale` multiplies positions.
fn plain_accessor(
    accessor: &mut serde_json::Value,
    data: &[u8],
    stride: usize,
    scale: Option<f32>,
) -> Vec<u8> {
    let count = accessor["count"].as_u64().unwrap() as usize;
    let dims = match accessor["type"].as_str().unwrap() {
        "SCALAR" => 1,
        "VEC3" => 3,
        _ => 4,
    };
    let component = accessor["componentType"].as_u64().unwrap();
    let (size, max) = match component {
        5120 => (1, 127.0),
        5121 => (1, 255.0),
        5122 => (2, 32767.0),
        5123 => (2, 65535.0),
        _ => (4, 1.0),
    };
    let offset = accessor["byteOffset"].as_u64().unwrap_or(0) as usize;
    if accessor["normalized"] != true {
        let end = offset + count * dims * size;
        return data[offset..end].to_vec();
    }
    let mut values: Vec<f32> = (0..count * dims)
        .map(|k| {
            let at = offset + (k / dims) * stride + (k % dims) * size;
            let v = match component {
                5120 => f32::from(data[at] as i8),
                5121 => f32::from(data[at]),
                _ => f32::from(i16::from_le_bytes([data[at], data[at + 1]])),
            };
            (v / max).max(-1.0) * scale.unwrap_or(1.0)
        })
        .collect();
    if dims == 4 && component == 5122 {
        for k in 1..count {
            let (done, rest) = values.split_at_mut(4 * k);
            let (prev, q) = (&done[4 * k - 4..], &mut rest[..4]);
            if prev.iter().zip(q.iter()).map(|(a, b)| a * b).sum::<f32>() < 0.0 {
                q.iter_mut().for_each(|x| *x = -*x);
            }
        }
    }
    if scale.is_some() {
        let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for p in values.chunks_exact(3) {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        accessor["min"] = serde_json::json!(lo);
        accessor["max"] = serde_json::json!(hi);
    }
    accessor["componentType"] = 5126.into();
    accessor.as_object_mut().unwrap().remove("normalized");
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}
