//! Simulation-core benchmarks: the Douglas step over grid sizes against the explicit
//! reference sweep, the fragment update, and the paper's scene (the teapot, as the browser
//! benchmark measures it).
//!
//! Ids map to the keys of `target/bench-summary.json` (`group/param` → `group_param`).

use std::time::{Duration, Instant};

use blastfield::workload;
use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};

fn douglas(c: &mut Criterion) {
    let mut g = c.benchmark_group("douglas_step_ms");
    for n in [21usize, 65, 129] {
        let mut f = workload::warm_field(n);
        g.throughput(Throughput::Elements((n * n * n) as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| f.douglas())
        });
    }
    g.finish();

    let mut g = c.benchmark_group("gradient_ms");
    let mut f = workload::warm_field(65);
    g.throughput(Throughput::Elements(65 * 65 * 65));
    g.bench_function(BenchmarkId::from_parameter(65), |b| {
        b.iter(|| f.update_gradient())
    });
    g.finish();

    let mut g = c.benchmark_group("explicit_sweep_ms");
    let mut f = workload::warm_field(65);
    g.throughput(Throughput::Elements(65 * 65 * 65));
    g.bench_function(BenchmarkId::from_parameter(65), |b| {
        b.iter(|| f.explicit_sweep())
    });
    g.finish();
}

fn fragments(c: &mut Criterion) {
    let mut g = c.benchmark_group("fragments_update_ms");
    for count in [86usize, 10_000, 100_000] {
        // Everything woken while the field is still strong; at the defaults the plates are
        // still inside the field, so every update samples it.
        let sim = workload::woken_plates(count).expect("plates");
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

fn particles(c: &mut Criterion) {
    let mut g = c.benchmark_group("particles_step_ms");
    // A loop over the counts, as the other groups: tests/e2e/benchmarks-doc.test.mjs reads
    // the keys from it.
    #[allow(clippy::single_element_loop)]
    for count in [20_000usize] {
        let (sim, law, cloud) = workload::particle_cloud(count).expect("the teapot scene");
        g.throughput(Throughput::Elements(count as u64));
        g.bench_with_input(BenchmarkId::from_parameter(count), &count, |b, _| {
            b.iter_batched_ref(
                || cloud.clone(),
                |p| workload::step_particles(&sim, &law, p),
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

/// The run whose mean step time is measured: `tests/e2e/bench.mjs` calls
/// `bench_paper_scene(200)`, 200 consecutive steps after the warm-up.
const PAPER_RUN_STEPS: u64 = 200;

fn paper_scene(c: &mut Criterion) {
    // The scene the wasm key of the same name measures, warmed up the same way.
    let warm = workload::paper_scene().expect("teapot scene");
    // One iteration is one step() of that 200-step run (the pieces fly out, fall and come to
    // rest); the steps taken follow each other through the run, which starts again from the
    // warm state (copied off the clock) when it ends, so every step of it is timed equally
    // often and the mean is the run's mean step, as in the browser.
    let mut sim = warm.clone();
    let mut taken = 0u64;
    c.bench_function("paper_scene_step_ms", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                if taken == PAPER_RUN_STEPS {
                    sim.clone_from(&warm);
                    taken = 0;
                }
                let n = left.min(PAPER_RUN_STEPS - taken);
                let t0 = Instant::now();
                for _ in 0..n {
                    sim.step();
                }
                total += t0.elapsed();
                taken += n;
                left -= n;
            }
            total
        })
    });
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(700))
        .measurement_time(Duration::from_secs(2))
        .sample_size(30)
}

criterion_group! { name = benches; config = config(); targets = douglas, fragments, particles, paper_scene }
criterion_main!(benches);
