//! Fracture of the built-in teapot (123,552 triangles, open, handle and spout piercing the
//! body) and of a generated closed unit sphere with about as many triangles (124,002), at 86
//! and 1000 pieces, default shell: the sphere shows what the cut costs without the teapot's
//! open borders and islands.
//!
//! Ids: `fracture_teapot_{86,1000}_ms`, `fracture_sphere124k_{86,1000}_ms`.

use std::hint::black_box;

use blastfield::fracture::{fracture, FractureParams};
use blastfield::model::teapot::teapot_default;
use blastfield::model::Mesh;
use criterion::{criterion_group, criterion_main, Criterion};

#[path = "../tests/common/meshes.rs"]
mod meshes;

fn cut(c: &mut Criterion, name: &str, mesh: &Mesh) {
    for pieces in [86, 1000] {
        let p = FractureParams {
            pieces,
            ..FractureParams::default()
        };
        c.bench_function(&format!("fracture_{name}_{pieces}_ms"), |b| {
            b.iter(|| fracture(black_box(mesh), black_box(&p)).unwrap())
        });
    }
}

fn teapot(c: &mut Criterion) {
    cut(c, "teapot", &teapot_default());
}

fn sphere(c: &mut Criterion) {
    cut(c, "sphere124k", &meshes::sphere_with_triangles(124_000));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = teapot, sphere
}
criterion_main!(benches);
