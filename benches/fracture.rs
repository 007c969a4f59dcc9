//! Fracture of the built-in teapot (123,552 triangles) at 86 and 1000 pieces, default shell.

use std::hint::black_box;

use blastfield::fracture::{fracture, FractureParams};
use blastfield::model::teapot::teapot_default;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let teapot = teapot_default();
    for pieces in [86, 1000] {
        let p = FractureParams {
            pieces,
            ..FractureParams::default()
        };
        c.bench_function(&format!("fracture_teapot_{pieces}_ms"), |b| {
            b.iter(|| fracture(black_box(&teapot), black_box(&p)).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
