//! The simulation on the GPU (WebGPU compute, through wgpu): the paper's closing step, "solving
//! the speed model is naturally parallel ... implementing the method on the GPU". The CPU core
//! in [`crate::sim`] stays the reference; what runs here is checked against it
//! (`tests/compute.rs`).
//!
//! - [`GpuField`]: one blast's speed field advanced by the Douglas ADI step in compute shaders
//!   (`shaders/douglas.wgsl`: the right-hand side, the x-, y- and z-line Thomas solves with
//!   the update, the gradient), starting from a [`crate::sim::Field`]'s state and factors.
//! - [`GpuSimulation`]: a whole [`crate::sim::Simulation`] step: the wake-up, every blast's
//!   [`GpuField`], and the fragments' motion (`shaders/fragments.wgsl`: trilinear sampling,
//!   push, exact drag with sub-steps, gravity, tumbling, ground contact), the transforms
//!   written in the renderer's layout.

mod field;
mod simulation;

pub use field::{GpuField, DOUGLAS_WGSL};
pub use simulation::{GpuSimulation, FRAGMENTS_WGSL, MAX_GPU_BLASTS};

/// A compute-capable device on this machine (natively: Vulkan, Metal or DX12, the
/// high-performance adapter first; lavapipe where there is no GPU) with `limits` (raised to
/// the adapter's texture sizes), its queue, and the adapter's name, back end and type.
///
/// # Errors
/// No adapter with compute, or a device with those limits refused.
#[cfg(not(target_arch = "wasm32"))]
pub fn native_device(limits: wgpu::Limits) -> Result<(wgpu::Device, wgpu::Queue, String), String> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::VULKAN | wgpu::Backends::METAL | wgpu::Backends::DX12,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        ..Default::default()
    }))
    .map_err(|e| {
        format!("no GPU adapter with compute ({e}); without a GPU, Mesa's lavapipe (mesa-vulkan-drivers) provides one")
    })?;
    let info = adapter.get_info();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("blastfield compute device"),
        required_limits: limits.using_resolution(adapter.limits()),
        ..Default::default()
    }))
    .map_err(|e| format!("the GPU refused a device: {e}"))?;
    let name = format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type);
    Ok((device, queue, name))
}
