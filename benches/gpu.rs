//! GPU benchmarks (`make bench-gpu`, also run by `make bench`): one Douglas step of the speed
//! field with its gradient in compute shaders (`blastfield::compute::GpuField`) at 65³ and
//! 129³, on whatever adapter the machine has (lavapipe when there is no GPU). Writes
//! target/bench-gpu.json (ms per step, and the adapter they were taken on), which
//! scripts/bench_summary.py merges into the summary.
//!
//! A run: `WARM` steps, waited for; then `ROUNDS` submissions of `steps` steps each, each
//! waited for; the figure is the median round's time divided by its steps (the wait for the
//! queue to drain included, so it is what a caller stepping that many at a time pays).

use std::time::Instant;

use blastfield::compute::GpuField;
use blastfield::sim::{Field, Grid};
use glam::Vec3;

const WARM: u32 = 10;
const ROUNDS: usize = 7;

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --all-targets` runs this without it: a quick
    // check that the benchmark still runs, which writes nothing.
    let benching = std::env::args().any(|a| a == "--bench");
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::VULKAN | wgpu::Backends::METAL | wgpu::Backends::DX12,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        ..Default::default()
    }))
    .expect("a wgpu adapter with compute (lavapipe: mesa-vulkan-drivers)");
    let info = adapter.get_info();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("blastfield bench-gpu"),
        required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
        ..Default::default()
    }))
    .expect("device");
    let adapter_name = format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type);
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
        let wait = || {
            device
                .poll(wgpu::PollType::wait_indefinitely())
                .expect("the GPU finished");
        };
        gpu.step(&device, &queue, WARM);
        wait();
        let mut times: Vec<f64> = (0..ROUNDS)
            .map(|_| {
                let t = Instant::now();
                gpu.step(&device, &queue, steps);
                wait();
                t.elapsed().as_secs_f64() * 1e3 / f64::from(steps)
            })
            .collect();
        times.sort_by(f64::total_cmp);
        let ms = times[ROUNDS / 2];
        println!("gpu_douglas_step_ms_{n}: {ms:.4} ms ({steps} steps a round, {ROUNDS} rounds; {adapter_name})");
        out.insert(
            format!("gpu_douglas_step_ms_{n}"),
            serde_json::json!((ms * 1e4).round() / 1e4),
        );
    }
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
