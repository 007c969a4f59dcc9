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

mod blocks;
pub mod driver;
mod field;
pub mod particles;
mod simulation;

#[cfg(not(target_arch = "wasm32"))]
use crate::gpu::device::{DeviceError, Wanted};
use crate::gpu::shader::Shader;

pub use driver::{GpuSolver, Spawn, Stepped};
pub use field::GpuField;

/// A compute-stage buffer binding `binding` of kind `ty` (with a dynamic offset when
/// `dynamic`), for the bind group layouts of the passes here.
fn buffer_entry(
    binding: u32,
    ty: wgpu::BufferBindingType,
    dynamic: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: dynamic,
            min_binding_size: None,
        },
        count: None,
    }
}

/// The compute pipelines of `shader`'s entry points `entries`, all with bind group `layout`.
fn compute_pipelines<const N: usize>(
    device: &wgpu::Device,
    name: &str,
    shader: Shader,
    layout: &wgpu::BindGroupLayout,
    entries: [&str; N],
) -> [wgpu::ComputePipeline; N] {
    let module = shader.module(device, name);
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(name),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    entries.map(|entry| {
        device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        })
    })
}
pub use simulation::{GpuSimulation, MAX_GPU_BLASTS};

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
    let wanted = Wanted {
        limits: Some(limits),
        label: "blastfield compute device",
        ..Wanted::default()
    };
    match pollster::block_on(crate::gpu::device::open(&instance, wanted)) {
        Ok(o) => {
            let name = o.name();
            Ok((o.device, o.queue, name))
        }
        Err(DeviceError::NoAdapter(e)) => Err(format!(
            "no GPU adapter with compute ({e}); without a GPU, Mesa's lavapipe (mesa-vulkan-drivers) provides one"
        )),
        Err(e) => Err(e.to_string()),
    }
}
