//! Browser tests (`make test-wasm`: `cargo test --target wasm32-unknown-unknown`, wasm-bindgen's
//! test runner driving headless Chromium): the core runs in
//! wasm with the same bits as natively, the renderer draws the teapot on WebGL2 and on
//! WebGPU, read back from an offscreen texture, and the Douglas step and the whole simulation
//! step in compute shaders follow the CPU's on WebGPU.
#![cfg(target_arch = "wasm32")]

#[path = "common/golden.rs"]
mod golden;

use blastfield::compute::{GpuField, GpuSimulation};
use blastfield::fracture::FractureParams;
use blastfield::gpu::device::{self, Opened, Wanted};
use blastfield::model::teapot_default;
use blastfield::render::{Offscreen, OrbitCamera, Renderer, View, OFFSCREEN_FORMAT};
use blastfield::scene::{Scene, Settings};
use blastfield::sim::{Field, FragmentState, Grid};
use glam::Vec3;
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
fn golden_hash_matches_native() {
    assert_eq!(golden::golden_run(), golden::GOLDEN_HASH);
}

#[wasm_bindgen_test]
fn douglas_is_second_order_in_space_in_wasm() {
    // The decaying mode sin(πx)sin(2πy)sin(3πz) at fixed r, as in the native test.
    let k = [1.0f64, 2.0, 3.0];
    let rate = std::f64::consts::PI.powi(2) * k.iter().map(|q| q * q).sum::<f64>();
    let t_end = 0.7 / rate;
    let mut errors = Vec::new();
    for n in [9usize, 17, 33] {
        let grid = Grid::centred(Vec3::splat(0.5), 0.5, n);
        let h = f64::from(grid.h);
        let steps = (t_end / (0.1 * h * h)).round() as usize;
        let mut f = Field::new(grid, 1.0, 0.0, (t_end / steps as f64) as f32);
        f.set_clamp(false);
        let mode = |p: Vec3| {
            let s = |q: f64, x: f32| (q * std::f64::consts::PI * f64::from(x)).sin();
            s(k[0], p.x) * s(k[1], p.y) * s(k[2], p.z)
        };
        f.set_with(|p| mode(p) as f32);
        for _ in 0..steps {
            f.step();
        }
        let decay = (-rate * t_end).exp();
        let mut err = 0.0f64;
        for kk in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let e = mode(grid.node_position(i, j, kk)) * decay;
                    err = err.max((f64::from(f.speed()[grid.index(i, j, kk)]) - e).abs());
                }
            }
        }
        errors.push(err / decay);
    }
    let last = (errors[1] / errors[2]).log2();
    assert!(last >= 1.8, "order {last} from {errors:?}");
}

async fn render_teapot(backend: wgpu::Backends) -> (String, f32) {
    let document = web_sys::window().unwrap().document().unwrap();
    let canvas: web_sys::HtmlCanvasElement = document
        .create_element("canvas")
        .unwrap()
        .dyn_into()
        .unwrap();
    canvas.set_width(96);
    canvas.set_height(72);
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: backend,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    // WebGL2 adapters come from a canvas; the surface is only used to find the adapter.
    let surface = instance
        .create_surface(wgpu::SurfaceTarget::Canvas(canvas))
        .expect("surface");
    let wanted = Wanted {
        surface: Some(&surface),
        power: wgpu::PowerPreference::default(),
        limits: Some(wgpu::Limits::downlevel_webgl2_defaults()),
        ..Wanted::default()
    };
    let Opened {
        device,
        queue,
        info,
        ..
    } = device::open(&instance, wanted)
        .await
        .unwrap_or_else(|e| panic!("no {backend:?} device: {e}"));
    let scene = Scene::new(
        &teapot_default(),
        &FractureParams::default(),
        &Settings::default(),
        &[],
    )
    .unwrap();
    let view = View {
        camera: OrbitCamera::framing(scene.bounds.center(), scene.bounds.radius()),
        show_ground: false,
        ..View::default()
    };
    let target = Offscreen::new(&device, 96, 72);
    let mut renderer = Renderer::new(&device, &queue, OFFSCREEN_FORMAT, 1);
    renderer.set_model(&scene.fractured, &[]);
    renderer.update(&scene.sim, false);
    renderer.render(&target.view, 96, 72, &scene.sim, &view);
    let px = target.read_rgba(&device, &queue).await.expect("read back");
    let bg = view.background * 255.0;
    let covered: Vec<&[u8]> = px
        .chunks_exact(4)
        .filter(|p| (0..3).any(|c| (f32::from(p[c]) - bg[c]).abs() > 12.0))
        .collect();
    let coverage = covered.len() as f32 / (96.0 * 72.0);
    // Where the model is, it is lit ceramic: brighter than the background.
    let mean = covered.iter().map(|p| f32::from(p[0])).sum::<f32>() / covered.len().max(1) as f32;
    assert!(mean > 60.0, "model pixels too dark: {mean}");
    (format!("{:?}", info.backend), coverage)
}

#[wasm_bindgen_test]
async fn teapot_renders_on_webgl2() {
    let (backend, coverage) = render_teapot(wgpu::Backends::GL).await;
    assert_eq!(backend, "Gl");
    assert!((0.08..0.6).contains(&coverage), "coverage {coverage}");
}

#[wasm_bindgen_test]
async fn teapot_renders_on_webgpu() {
    let (backend, coverage) = render_teapot(wgpu::Backends::BROWSER_WEBGPU).await;
    assert_eq!(backend, "BrowserWebGpu");
    assert!((0.08..0.6).contains(&coverage), "coverage {coverage}");
}

/// Chromium's WebGPU adapter (SwiftShader here), and a device with WebGPU's default limits.
async fn webgpu() -> (wgpu::Adapter, wgpu::Device, wgpu::Queue) {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::BROWSER_WEBGPU,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let wanted = Wanted {
        power: wgpu::PowerPreference::default(),
        limits: Some(wgpu::Limits::default()),
        ..Wanted::default()
    };
    let o = device::open(&instance, wanted)
        .await
        .unwrap_or_else(|e| panic!("WebGPU: {e}"));
    (o.adapter, o.device, o.queue)
}

/// A whole step in compute shaders (`blastfield::compute::GpuSimulation`: wake-up, Douglas,
/// gradient, the fragments' motion) on Chromium's WebGPU against `Simulation::step` in wasm, on
/// the default teapot after 100 steps: the same wake-up time and state for every fragment,
/// positions within 1e-4 of the diagonal, orientations within 1e-3 rad (`tests/compute_sim.rs`
/// natively).
#[wasm_bindgen_test]
async fn the_whole_step_in_compute_shaders_follows_the_cpu_on_webgpu() {
    let (_, device, queue) = webgpu().await;
    let scene = Scene::new(
        &teapot_default(),
        &FractureParams::default(),
        &Settings::default(),
        &[],
    )
    .expect("the default scene");
    let mut gpu = GpuSimulation::new(&device, &scene.sim).expect("a GPU simulation");
    gpu.step(&device, &queue, 100);
    let got = gpu
        .read_checkpoint(&device, &queue)
        .await
        .expect("read back");
    let mut cpu = scene.sim.clone();
    for _ in 0..100 {
        cpu.step();
    }
    let f = cpu.fragments();
    let diagonal = scene.scale.diagonal;
    let (mut position, mut angle) = (0.0f32, 0.0f64);
    for i in 0..f.len() {
        assert_eq!(f.state[i], got.state[i], "fragment {i}'s state");
        assert_eq!(
            f.wake_time[i].to_bits(),
            got.wake_time[i].to_bits(),
            "fragment {i}'s wake-up"
        );
        position = position.max((got.position[i] - f.position[i]).length() / diagonal);
        let r = f.rotation[i].conjugate().as_dquat() * got.rotation[i].as_dquat();
        angle = angle.max(2.0 * glam::DVec3::new(r.x, r.y, r.z).length().atan2(r.w.abs()));
    }
    web_sys::console::log_1(
        &format!(
            "WebGPU: {} fragments, 100 whole steps: position {position:.2e} of the diagonal, orientation {angle:.2e} rad",
            f.len()
        )
        .into(),
    );
    assert!(f.count(FragmentState::Resting) > 0, "nothing came to rest");
    assert!(
        position <= 1e-4,
        "position error {position:e} of the diagonal"
    );
    assert!(angle <= 1e-3, "orientation error {angle:e} rad");
}

/// The Douglas step in compute shaders (`blastfield::compute::GpuField`) on Chromium's WebGPU
/// (SwiftShader here) against the CPU field in wasm: after 100 steps at 65³ the speed and
/// `(v, ∇v)` agree within 1e-4 of their peaks, as natively on lavapipe (`tests/compute.rs`).
#[wasm_bindgen_test]
async fn douglas_in_compute_shaders_equals_the_cpu_on_webgpu() {
    let (adapter, device, queue) = webgpu().await;
    let grid = Grid::centred(Vec3::new(0.3, -1.0, 2.0), 0.6, 65);
    let mut cpu = Field::new(grid, 0.1, -10.0, 0.002);
    cpu.set_sphere(60.0, 0.2);
    let mut gpu = GpuField::new(&device, &cpu).expect("a GPU field");
    let perf = web_sys::window().unwrap().performance().unwrap();
    let t0 = perf.now();
    gpu.step(&device, &queue, 100);
    let speed = gpu.read_speed(&device, &queue).await.expect("read back");
    let ms = (perf.now() - t0) / 100.0;
    let sampled = gpu.read_sampled(&device, &queue).await.expect("read back");
    for _ in 0..100 {
        cpu.step();
    }
    let worst = |a: &[f32], b: &[f32]| {
        a.iter().zip(b).fold((0.0f32, 0.0f32), |(e, m), (x, y)| {
            (e.max((x - y).abs()), m.max(y.abs()))
        })
    };
    let (e, peak) = worst(&speed, cpu.speed());
    let flat = |s: &[glam::Vec4]| s.iter().flat_map(|q| [q.y, q.z, q.w]).collect::<Vec<_>>();
    let (eg, gpeak) = worst(&flat(&sampled), &flat(cpu.sampled()));
    web_sys::console::log_1(
        &format!(
            "WebGPU adapter {:?}: 65³, 100 steps, {ms:.2} ms a step (read-back included): speed error {:.2e} of {peak:.3}, gradient {:.2e} of {gpeak:.3}",
            adapter.get_info().name,
            e / peak,
            eg / gpeak
        )
        .into(),
    );
    assert!(peak > 1.0, "the CPU field vanished: peak {peak}");
    assert!(e <= 1e-4 * peak, "speed error {e} of {peak}");
    assert!(eg <= 1e-4 * gpeak, "gradient error {eg} of {gpeak}");
}
