//! Model benchmarks: building the built-in teapot, loading a generated 1 M-triangle glb, and
//! baking the 86-piece teapot's blast (3 s at 30 fps, simulation included) into a `.glb`.
//!
//! Ids are read by the summary script: `teapot_build_ms`, `gltf_load_ms_1m_tris`,
//! `bake_teapot_3s_ms`; the baked file's size goes to `bake-size.json` in the target folder
//! (`bake_teapot_3s_bytes`), which the script merges in.

use std::hint::black_box;
use std::time::Duration;

use blastfield::bake::{bake_glb, BakeOptions};
use blastfield::fracture::FractureParams;
use blastfield::model::{load_gltf, teapot_default, NoResources};
use blastfield::scene::{Scene, Settings};

use criterion::{criterion_group, criterion_main, Criterion};

#[path = "../tests/common/gltf.rs"]
mod model_support;

fn teapot_build(c: &mut Criterion) {
    c.bench_function("teapot_build_ms", |b| {
        b.iter(|| black_box(teapot_default()))
    });
}

fn gltf_load_1m(c: &mut Criterion) {
    // A 708 × 708 grid: 1,002,528 indexed triangles, 502,681 vertices with normals (18 MB).
    let bytes = model_support::grid_glb(708);
    let loaded = load_gltf(&bytes, &NoResources).expect("generated file loads");
    assert_eq!(loaded.mesh.triangles.len(), 2 * 708 * 708);
    c.bench_function("gltf_load_ms_1m_tris", |b| {
        b.iter(|| black_box(load_gltf(black_box(&bytes), &NoResources).unwrap()))
    });
}

fn bake_teapot(c: &mut Criterion) {
    let mut scene = Scene::new(
        &teapot_default(),
        &FractureParams::default(),
        &Settings::default(),
        &[],
    )
    .expect("teapot scene");
    let opts = BakeOptions::default();
    let bytes = bake_glb(&mut scene, &opts).expect("bake");
    println!("bake_teapot_3s_bytes: {}", bytes.len());
    let target = std::env::var_os("CARGO_TARGET_DIR").unwrap_or_else(|| "target".into());
    let path = std::path::Path::new(&target).join("bake-size.json");
    if let Err(e) = std::fs::write(
        &path,
        format!("{{\"bake_teapot_3s_bytes\": {}}}\n", bytes.len()),
    ) {
        eprintln!("{}: {e}", path.display());
    }
    // `bake_glb` resets the simulation, so every iteration runs the same 300 steps.
    c.bench_function("bake_teapot_3s_ms", |b| {
        b.iter(|| black_box(bake_glb(&mut scene, &opts).unwrap()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(Duration::from_secs(6));
    targets = teapot_build, gltf_load_1m, bake_teapot
}
criterion_main!(benches);
