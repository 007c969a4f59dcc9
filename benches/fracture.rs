//! Fracture timings: a generated 124k-triangle sphere (same size as the teapot) at 86 and
//! 1000 pieces, with the default 1 cm shell.

use std::hint::black_box;

use blastfield::fracture::{fracture, FractureParams};
use criterion::{criterion_group, criterion_main, Criterion};

#[path = "../tests/fracture_meshes.rs"]
mod meshes;

fn bench(c: &mut Criterion) {
    let sphere = meshes::sphere_with_triangles(124_000);
    for pieces in [86, 1000] {
        let p = FractureParams {
            pieces,
            ..FractureParams::default()
        };
        c.bench_function(&format!("fracture_sphere124k_{pieces}_ms"), |b| {
            b.iter(|| fracture(black_box(&sphere), black_box(&p)).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
