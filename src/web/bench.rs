//! Benchmarks callable from the page (`make bench` runs them in headless Chromium): the
//! native criterion benches' workloads ([`crate::workload`]), timed with `performance.now()`.

use wasm_bindgen::prelude::*;

use super::{err, now_ms};
use crate::workload::{self, mean_ms};

/// Mean ms of one Douglas step on an `n`³ grid, over `iters` steps.
#[wasm_bindgen]
pub fn bench_douglas(n: u32, iters: u32) -> f64 {
    let mut f = workload::warm_field(n as usize);
    mean_ms(now_ms, iters, || f.douglas())
}

/// Mean ms of one explicit 7-point sweep on an `n`³ grid (the memory-bound pass the Douglas
/// step is measured against), over `iters` sweeps.
#[wasm_bindgen]
pub fn bench_explicit_sweep(n: u32, iters: u32) -> f64 {
    let mut f = workload::warm_field(n as usize);
    mean_ms(now_ms, iters, || f.explicit_sweep())
}

/// Mean ms of one full `step()` of the paper's scene ([`workload::paper_scene`]) over
/// `iters` consecutive steps.
#[wasm_bindgen]
pub fn bench_paper_scene(iters: u32) -> Result<f64, JsValue> {
    let mut sim = workload::paper_scene().map_err(err)?;
    Ok(mean_ms(now_ms, iters, || sim.step()))
}

/// ms to cut the teapot into `pieces` fragments.
#[wasm_bindgen]
pub fn bench_fracture_teapot(pieces: u32) -> Result<f64, JsValue> {
    let t0 = now_ms();
    workload::cut_teapot(pieces).map_err(err)?;
    Ok(now_ms() - t0)
}

/// Mean ms of one full `step()` with `count` small moving fragments on a 21³ grid, over ten.
#[wasm_bindgen]
pub fn bench_fragments_step(count: u32) -> f64 {
    let Ok(mut sim) = workload::woken_plates(count as usize) else {
        return f64::NAN;
    };
    mean_ms(now_ms, 10, || sim.step())
}

/// Mean ms of one step of `count` smoke and dust particles in the paper scene's air
/// ([`workload::particle_cloud`], the native `particles_step_ms` bench's), over ten steps.
#[wasm_bindgen]
pub fn bench_particles_step(count: u32) -> Result<f64, JsValue> {
    let (sim, law, mut cloud) = workload::particle_cloud(count as usize).map_err(err)?;
    Ok(mean_ms(now_ms, 10, || {
        workload::step_particles(&sim, &law, &mut cloud)
    }))
}

/// Mean ms of one Douglas step with its gradient in compute shaders on an `n`³ grid, on the
/// browser's WebGPU ([`workload::gpu_douglas_ms`]). Resolves to `[ms, adapter]`; rejects
/// where WebGPU yields no adapter or device.
#[wasm_bindgen]
pub async fn bench_gpu_douglas(n: u32, steps: u32) -> Result<js_sys::Array, JsValue> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::BROWSER_WEBGPU,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let (ms, name) = workload::gpu_douglas_ms(&instance, n as usize, steps, now_ms)
        .await
        .map_err(err)?;
    let name = if name.is_empty() {
        "WebGPU (the browser hides the adapter's name)".to_owned()
    } else {
        name
    };
    Ok(js_sys::Array::of2(&ms.into(), &name.into()))
}
