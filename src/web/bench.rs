//! Benchmarks callable from the page (`make bench` runs them in headless Chromium): the same
//! workloads as the native criterion benches, timed with `performance.now()`.

use glam::Vec3;
use wasm_bindgen::prelude::*;

use super::now_ms;
use crate::fracture::{fracture, FractureParams};
use crate::model::teapot_default;
use crate::scene::{Scene, Settings};
use crate::sim::{BlastParams, BlastSpec, Field, FragmentShape, Grid, Simulation};

/// Mean ms of one Douglas step on an `n`³ grid, over `iters` steps.
#[wasm_bindgen]
pub fn bench_douglas(n: u32, iters: u32) -> f64 {
    field_step_ms(n, iters, Field::douglas)
}

/// Mean ms of one explicit 7-point sweep on an `n`³ grid (the memory-bound pass the Douglas
/// step is measured against), over `iters` sweeps.
#[wasm_bindgen]
pub fn bench_explicit_sweep(n: u32, iters: u32) -> f64 {
    field_step_ms(n, iters, Field::explicit_sweep)
}

fn field_step_ms(n: u32, iters: u32, step: fn(&mut Field)) -> f64 {
    let n = (n as usize | 1).clamp(5, 257);
    let mut f = Field::new(Grid::centred(Vec3::ZERO, 0.6, n), 0.2, -15.0, 0.01);
    f.set_sphere(80.0, 0.2);
    step(&mut f);
    let t0 = now_ms();
    for _ in 0..iters.max(1) {
        step(&mut f);
    }
    (now_ms() - t0) / f64::from(iters.max(1))
}

/// Mean ms of one full `step()` of the paper's scene (teapot, 86 pieces, 21³ grid), measured
/// over `iters` steps right after detonation.
#[wasm_bindgen]
pub fn bench_paper_scene(iters: u32) -> Result<f64, JsValue> {
    let scene = Scene::new(
        &teapot_default(),
        &FractureParams::default(),
        &Settings::default(),
        &[],
    )
    .map_err(|e| JsValue::from_str(&e.to_string()))?;
    let mut sim = scene.sim;
    for _ in 0..3 {
        sim.step();
    }
    let t0 = now_ms();
    for _ in 0..iters.max(1) {
        sim.step();
    }
    Ok((now_ms() - t0) / f64::from(iters.max(1)))
}

/// ms to cut the teapot into `pieces` fragments.
#[wasm_bindgen]
pub fn bench_fracture_teapot(pieces: u32) -> Result<f64, JsValue> {
    let mesh = teapot_default();
    let t0 = now_ms();
    fracture(
        &mesh,
        &FractureParams {
            pieces,
            ..FractureParams::default()
        },
    )
    .map_err(|e| JsValue::from_str(&e.to_string()))?;
    Ok(now_ms() - t0)
}

/// Mean ms of one full `step()` with `count` small moving fragments on a 21³ grid.
#[wasm_bindgen]
pub fn bench_fragments_step(count: u32) -> f64 {
    let shapes = FragmentShape::plate_cloud(count as usize);
    let params = BlastParams {
        ground_enabled: false,
        ..BlastParams::default()
    };
    let Ok(mut sim) = Simulation::new(params, &shapes, &[BlastSpec::at(Vec3::ZERO)]) else {
        return f64::NAN;
    };
    for _ in 0..5 {
        sim.step();
    }
    let iters = 10;
    let t0 = now_ms();
    for _ in 0..iters {
        sim.step();
    }
    (now_ms() - t0) / f64::from(iters)
}

/// Mean ms of one Douglas step with its gradient in compute shaders
/// ([`crate::compute::GpuField`]) on an `n`³ grid, on the browser's WebGPU: `steps` steps
/// recorded in one submission, waited for by reading the speed back (included). Resolves to
/// `[ms, adapter]`; rejects where WebGPU yields no adapter or device.
#[wasm_bindgen]
pub async fn bench_gpu_douglas(n: u32, steps: u32) -> Result<js_sys::Array, JsValue> {
    let fail = |what: &str, e: &dyn std::fmt::Display| JsValue::from_str(&format!("{what}: {e}"));
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::BROWSER_WEBGPU,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let opened = crate::gpu::device::open(&instance, Default::default())
        .await
        .map_err(|e| fail("no WebGPU device", &e))?;
    let (device, queue) = (opened.device, opened.queue);
    let n = (n as usize | 1).clamp(5, 257);
    let mut f = Field::new(Grid::centred(Vec3::ZERO, 0.6, n), 0.2, -15.0, 0.01);
    f.set_sphere(80.0, 0.2);
    let mut gpu =
        crate::compute::GpuField::new(&device, &f).map_err(|e| fail("no GPU field", &e))?;
    gpu.step(&device, &queue, 5);
    gpu.read_speed(&device, &queue)
        .await
        .map_err(|e| fail("read-back", &e))?;
    let steps = steps.max(1);
    let t0 = now_ms();
    gpu.step(&device, &queue, steps);
    gpu.read_speed(&device, &queue)
        .await
        .map_err(|e| fail("read-back", &e))?;
    let ms = (now_ms() - t0) / f64::from(steps);
    let info = opened.info;
    let name = format!("{} {}", info.name, info.driver).trim().to_owned();
    let name = if name.is_empty() {
        "WebGPU (the browser hides the adapter's name)".to_owned()
    } else {
        name
    };
    Ok(js_sys::Array::of2(
        &JsValue::from_f64(ms),
        &JsValue::from_str(&name),
    ))
}
