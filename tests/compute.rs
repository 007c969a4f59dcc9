//! The Douglas step in compute shaders (`blastfield::compute`, `shaders/douglas.wgsl`) against
//! the CPU reference (`blastfield::sim::Field`), on a real wgpu device (lavapipe natively): after
//! 100 steps the speed and `(v, ∇v)` agree within 1e-4 of their peaks, on the paper's sphere
//! at 65³ and on hostile fields (negative values without the clamp, a source term, odd sizes).

#![cfg(not(target_arch = "wasm32"))]

#[path = "common/gpu.rs"]
mod gpu;
#[path = "common/rng.rs"]
mod rng;

use blastfield::compute::GpuField;
use blastfield::sim::{Field, Grid};
use glam::{Vec3, Vec4};
use rng::Rng;

/// A device with the least limits a WebGL2-class device offers (four storage buffers): the
/// Douglas passes fit them.
fn device() -> Option<(wgpu::Device, wgpu::Queue, String)> {
    gpu::device(wgpu::Limits::downlevel_defaults())
}

/// Largest |a − b| over the pairs, and largest |b|.
fn worst(a: impl Iterator<Item = f32>, b: impl Iterator<Item = f32>) -> (f32, f32) {
    a.zip(b).fold((0.0f32, 0.0f32), |(e, m), (x, y)| {
        (e.max((x - y).abs()), m.max(y.abs()))
    })
}

/// Steps `field` `steps` times on the CPU and on the GPU; returns the speed's and the
/// gradient's largest error, each relative to its peak on the CPU (`None`: the GPU tests are
/// skipped).
fn compare(field: &Field, steps: u32) -> Option<(f32, f32)> {
    let (device, queue, adapter) = device()?;
    let mut gpu = GpuField::new(&device, field).expect("a GPU field");
    gpu.step(&device, &queue, steps);
    let mut cpu = field.clone();
    for _ in 0..steps {
        cpu.step();
    }
    assert_eq!(gpu.steps(), cpu.steps());
    let speed = pollster::block_on(gpu.read_speed(&device, &queue)).unwrap();
    let sampled = pollster::block_on(gpu.read_sampled(&device, &queue)).unwrap();
    assert!(
        speed.iter().all(|x| x.is_finite()),
        "{adapter}: a non-finite speed"
    );
    let (e, peak) = worst(speed.iter().copied(), cpu.speed().iter().copied());
    assert!(peak > 0.0, "the CPU field is zero");
    let grad = |s: &[Vec4]| s.iter().flat_map(|q| [q.y, q.z, q.w]).collect::<Vec<_>>();
    let (eg, gpeak) = worst(grad(&sampled).into_iter(), grad(cpu.sampled()).into_iter());
    let (ev, _) = worst(
        sampled.iter().map(|q| q.x),
        cpu.sampled().iter().map(|q| q.x),
    );
    assert!(ev <= e, "(v, ∇v) holds another v than the speed");
    eprintln!(
        "{adapter}: n = {}, {steps} steps: speed error {:.2e} of the peak {peak:.3}, gradient {:.2e} of {gpeak:.3}",
        field.grid().n,
        e / peak,
        eg / gpeak
    );
    Some((e / peak, eg / gpeak))
}

#[test]
fn the_gpu_douglas_step_is_the_cpu_one_on_the_paper_sphere_at_65_cubed() {
    let grid = Grid::centred(Vec3::new(0.3, -1.0, 2.0), 0.6, 65);
    let mut f = Field::new(grid, 0.1, -10.0, 0.002);
    f.set_sphere(60.0, 0.2);
    let Some((speed, gradient)) = compare(&f, 100) else {
        return;
    };
    assert!(speed <= 1e-4, "speed error {speed:e} of the peak");
    assert!(gradient <= 1e-4, "gradient error {gradient:e} of the peak");
}

#[test]
fn the_gpu_douglas_step_follows_the_cpu_on_hostile_fields() {
    let mut rng = Rng(0x5eed_0fd0_4a4a_9e37);
    for (n, clamp) in [(3, true), (5, false), (21, true), (33, false), (49, true)] {
        let grid = Grid::centred(Vec3::ZERO, 1.0 + n as f32 * 0.1, n);
        // A large mesh ratio (r ≫ 1: stable for the implicit scheme) and a source term.
        let a = 0.2 + (rng.below(1000) as f32) * 0.01;
        let mut f = Field::new(grid, a, if clamp { 3.0 } else { -2.0 }, 0.01);
        f.set_clamp(clamp);
        // Rough data, negative values and faces included (the faces are Dirichlet data; with
        // the clamp they are speeds, ≥ 0: the CPU clamps a negative one on the edges of the
        // interior planes, the GPU leaves every face as given).
        let face = |p: Vec3| {
            let q = (p - grid.origin) / grid.h;
            [q.x, q.y, q.z]
                .iter()
                .any(|&c| c.round() == 0.0 || c.round() == (n - 1) as f32)
        };
        f.set_with(|p| {
            let x = (rng.below(2001) as f32 - 1000.0) * 0.05;
            if clamp && face(p) {
                x.abs()
            } else {
                x
            }
        });
        let Some((speed, gradient)) = compare(&f, 100) else {
            return;
        };
        assert!(speed <= 1e-4, "n = {n}: speed error {speed:e} of the peak");
        assert!(
            gradient <= 1e-4,
            "n = {n}: gradient error {gradient:e} of the peak"
        );
    }
}

#[test]
fn a_gpu_field_keeps_stepping_where_it_left_off() {
    let Some((device, queue, _)) = device() else {
        return;
    };
    let grid = Grid::centred(Vec3::ZERO, 0.5, 21);
    let mut f = Field::new(grid, 0.5, 0.0, 0.002);
    f.set_sphere(40.0, 0.15);
    for _ in 0..7 {
        f.step();
    }
    // Made from a field already under way: it continues from that state.
    let mut gpu = GpuField::new(&device, &f).expect("a GPU field");
    assert_eq!(gpu.steps(), 7);
    gpu.step(&device, &queue, 3);
    gpu.step(&device, &queue, 2);
    for _ in 0..5 {
        f.step();
    }
    let speed = pollster::block_on(gpu.read_speed(&device, &queue)).unwrap();
    let (e, peak) = worst(speed.iter().copied(), f.speed().iter().copied());
    assert!(e <= 1e-4 * peak, "error {e} of {peak}");
    assert_eq!(gpu.steps(), 12);
}

#[test]
fn a_grid_too_large_for_the_device_is_refused_not_a_panic() {
    let Some((device, _, _)) = device() else {
        return;
    };
    // (v, ∇v) at 205³ is 137.8 MB in one binding: over the 128 MiB the test device asks for.
    let f = Field::new(Grid::centred(Vec3::ZERO, 1.0, 205), 0.1, 0.0, 0.01);
    let e = GpuField::new(&device, &f).err().expect("refused");
    assert!(e.contains("205³"), "{e}");
}
