//! Model benchmarks: building the built-in teapot, and loading a generated 1 M-triangle glb.
//!
//! Ids are read by the summary script: `teapot_build_ms`, `gltf_load_ms_1m_tris`.

use std::hint::black_box;
use std::time::Duration;

use blastfield::model::{load_gltf, teapot_default, NoResources};
use criterion::{criterion_group, criterion_main, Criterion};

#[path = "../tests/model_support/mod.rs"]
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

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(Duration::from_secs(6));
    targets = teapot_build, gltf_load_1m
}
criterion_main!(benches);
