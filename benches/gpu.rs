//! GPU benchmarks (`make bench-gpu`, also run by `make bench`): one Douglas step of the speed
//! field with its gradient in compute shaders (`blastfield::compute::GpuField`) at 65³ and
//! 129³, and a whole simulation step (`GpuSimulation`: wake-up, Douglas, gradient, the
//! fragments' motion and transforms) at 129³ with 100 000 moving fragments, next to the same
//! step on the CPU, and a step of 100 000 smoke and dust particles, on whatever adapter the machine has (lavapipe when there is no GPU). Writes
//! target/bench-gpu.json (ms per step, and the adapter they were taken on), which
//! scripts/bench_summary.py merges into the summary.
//!
//! A run: `WARM` steps, waited for; then `ROUNDS` submissions of `steps` steps each, each
//! waited for; the figure is the median round's time divided by its steps (the wait for the
//! queue to drain included, so it is what a caller stepping that many at a time pays).

#[path = "../tests/common/gpu.rs"]
mod gpu;

use std::time::Instant;

use blastfield::compute::{GpuField, GpuSimulation};
use blastfield::sim::{
    BlastParams, BlastSpec, Field, FragmentShape, FragmentState, Grid, Simulation,
};
use glam::Vec3;

const WARM: u32 = 10;
const ROUNDS: usize = 7;

/// The 100 000-fragment preset: plates on shells around a blast at their centre, a 129³ grid,
/// the ground below; stepped `warm` steps so that every piece has woken and is moving.
fn debris(count: usize, nodes: u32, warm: u32) -> Simulation {
    let lift = Vec3::new(0.0, 0.3, 0.0);
    let shapes: Vec<FragmentShape> = FragmentShape::plate_cloud(count)
        .into_iter()
        .map(|s| FragmentShape {
            vertices: s.vertices.iter().map(|v| *v + lift).collect(),
            ..s
        })
        .collect();
    let params = BlastParams {
        grid_nodes: nodes,
        ..BlastParams::default()
    };
    let mut sim =
        Simulation::new(params, &shapes, &[BlastSpec::at(lift)]).expect("the debris preset builds");
    for _ in 0..warm {
        sim.step();
    }
    sim
}

/// The median over `ROUNDS` of `round()`'s time divided by `steps` (ms a step).
fn median_ms(steps: u32, mut round: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..ROUNDS)
        .map(|_| {
            let t = Instant::now();
            round();
            t.elapsed().as_secs_f64() * 1e3 / f64::from(steps)
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[ROUNDS / 2]
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --all-targets` runs this without it: a quick
    // check that the benchmark still runs, which writes nothing.
    let benching = std::env::args().any(|a| a == "--bench");
    let Some((device, queue, adapter_name)) = gpu::device(wgpu::Limits::default()) else {
        return;
    };
    let mut out = serde_json::Map::new();
    let sizes: &[(usize, u32)] = if benching {
        &[(65, 50), (129, 20)]
    } else {
        &[(9, 2)]
    };
    for &(n, steps) in sizes {
        let grid = Grid::centred(Vec3::ZERO, 0.6, n);
        let mut field = Field::new(grid, 0.5, -10.0, 0.004);
        field.set_sphere(60.0, 0.2);
        let mut gpu = GpuField::new(&device, &field).expect("a GPU field");
        gpu.step(&device, &queue, WARM);
        wait(&device);
        let ms = median_ms(steps, || {
            gpu.step(&device, &queue, steps);
            wait(&device);
        });
        println!("gpu_douglas_step_ms_{n}: {ms:.4} ms ({steps} steps a round, {ROUNDS} rounds; {adapter_name})");
        out.insert(
            format!("gpu_douglas_step_ms_{n}"),
            serde_json::json!((ms * 1e4).round() / 1e4),
        );
    }
    // A whole step (wake, Douglas, gradient, fragments, transforms) at 129³ with 100 000
    // fragments, every one of them moving.
    let (count, nodes, steps) = if benching {
        (100_000, 129, 10)
    } else {
        (500, 9, 2)
    };
    let sim = debris(count, nodes, 12);
    let mut gpu = GpuSimulation::new(&device, &sim).expect("a GPU simulation");
    gpu.step(&device, &queue, 3);
    wait(&device);
    let ms = median_ms(steps, || {
        gpu.step(&device, &queue, steps);
        wait(&device);
    });
    let moving = sim.fragments().count(FragmentState::Moving);
    println!(
        "gpu_step_ms_{count}_fragments: {ms:.4} ms ({nodes}³, {moving} moving; {adapter_name})"
    );
    out.insert(
        format!("gpu_step_ms_{count}_fragments"),
        serde_json::json!((ms * 1e4).round() / 1e4),
    );
    // The same step on the CPU, for comparison (one thread).
    let mut cpu = sim.clone();
    let cpu_ms = median_ms(1, || cpu.step());
    println!("cpu_step_ms_{count}_fragments: {cpu_ms:.4} ms (this machine's CPU, one thread)");
    out.insert(
        format!("cpu_step_ms_{count}_fragments"),
        serde_json::json!((cpu_ms * 1e4).round() / 1e4),
    );
    // Smoke and dust: the paper scene's step with a ring of 100 000 particles spread through
    // its grid, less the same step without them.
    let (count, steps) = if benching { (100_000, 20) } else { (500, 2) };
    let (scene, _, cloud) = blastfield::workload::particle_cloud(count).expect("the teapot scene");
    let params = BlastParams {
        particles: count as u32,
        ..scene.params().clone()
    };
    let blasts = [BlastSpec::at(scene.blast(0).point)];
    let sim = Simulation::from_bodies(params, scene.bodies(), &blasts, scene.scale())
        .expect("the teapot scene");
    let step_ms = |with: bool| {
        let mut gpu = GpuSimulation::new(&device, &sim).expect("a GPU simulation");
        if with {
            gpu.attach_particles(&device, &sim)
                .expect("particles on this device");
            gpu.particles_mut().unwrap().emit_cpu(&queue, &cloud);
        }
        gpu.step(&device, &queue, 3);
        wait(&device);
        median_ms(steps, || {
            gpu.step(&device, &queue, steps);
            wait(&device);
        })
    };
    let (without, with) = (step_ms(false), step_ms(true));
    let ms = (with - without).max(0.0);
    println!("gpu_particles_step_ms_{count}: {ms:.4} ms ({with:.4} with them, {without:.4} without; {adapter_name})");
    out.insert(
        format!("gpu_particles_step_ms_{count}"),
        serde_json::json!((ms * 1e4).round() / 1e4),
    );
    if !benching {
        return;
    }
    out.insert("gpu_adapter".into(), serde_json::json!(adapter_name));
    let target = std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into());
    let path = std::path::Path::new(&target).join("bench-gpu.json");
    std::fs::write(&path, serde_json::to_string_pretty(&out).unwrap() + "\n")
        .expect("writing bench-gpu.json");
    println!("wrote {}", path.display());
}

/// Waits until the GPU has finished what was submitted.
fn wait(device: &wgpu::Device) {
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("the GPU finished");
}
