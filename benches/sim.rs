//! Simulation-core benchmarks: the Douglas step over grid sizes against the explicit
//! reference sweep, the fragment update, and the paper's scene.
//!
//! Ids map to the keys of `target/bench-summary.json` (`group/param` → `group_param`).

use std::time::Duration;

use blastfield::sim::{BlastParams, BlastSpec, Field, FragmentShape, Grid, Simulation};
use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};
use glam::Vec3;

/// A field a few steps after detonation (values spread over the grid, as in use).
fn warm_field(n: usize) -> Field {
    let grid = Grid::centred(Vec3::ZERO, 0.6, n);
    let mut f = Field::new(grid, 0.2, -15.0, 0.01);
    f.set_sphere(80.0, 0.2);
    for _ in 0..3 {
        f.step();
    }
    f
}

fn douglas(c: &mut Criterion) {
    let mut g = c.benchmark_group("douglas_step_ms");
    for n in [21usize, 65, 129] {
        let mut f = warm_field(n);
        g.throughput(Throughput::Elements((n * n * n) as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| f.douglas())
        });
    }
    g.finish();

    let mut g = c.benchmark_group("gradient_ms");
    let mut f = warm_field(65);
    g.throughput(Throughput::Elements(65 * 65 * 65));
    g.bench_function(BenchmarkId::from_parameter(65), |b| {
        b.iter(|| f.update_gradient())
    });
    g.finish();

    let mut g = c.benchmark_group("explicit_sweep_ms");
    let mut f = warm_field(65);
    g.throughput(Throughput::Elements(65 * 65 * 65));
    g.bench_function(BenchmarkId::from_parameter(65), |b| {
        b.iter(|| f.explicit_sweep())
    });
    g.finish();
}

fn plates(count: usize) -> Vec<FragmentShape> {
    FragmentShape::plate_cloud(count)
}

fn fragments(c: &mut Criterion) {
    let mut g = c.benchmark_group("fragments_update_ms");
    for count in [86usize, 10_000, 100_000] {
        let params = BlastParams {
            ground_enabled: false,
            ..Default::default()
        };
        let mut sim =
            Simulation::new(params, &plates(count), &[BlastSpec::at(Vec3::ZERO)]).unwrap();
        // Wake everything (front past 0.25 m) while the field is still strong; at the
        // defaults the plates are still inside the field, so every update samples it.
        for _ in 0..5 {
            sim.step();
        }
        g.throughput(Throughput::Elements(count as u64));
        g.bench_with_input(BenchmarkId::from_parameter(count), &count, |b, _| {
            b.iter_batched_ref(
                || sim.clone(),
                |s| s.move_fragments(),
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

fn paper_scene(c: &mut Criterion) {
    // The paper's scale: a 21³ grid (20 cells) and 86 fragments, one full step().
    let mut sim = Simulation::new(
        BlastParams::default(),
        &plates(86),
        &[BlastSpec::at(Vec3::ZERO)],
    )
    .unwrap();
    for _ in 0..3 {
        sim.step();
    }
    c.bench_function("paper_scene_step_ms", |b| {
        b.iter_batched_ref(|| sim.clone(), |s| s.step(), BatchSize::SmallInput)
    });
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(700))
        .measurement_time(Duration::from_secs(2))
        .sample_size(30)
}

criterion_group! { name = benches; config = config(); targets = douglas, fragments, paper_scene }
criterion_main!(benches);
