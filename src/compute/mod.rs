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

#[cfg(test)]
mod tests {
    //! The compute passes' Rust layouts against their shaders, read with naga: the structs'
    //! sizes, the constants and the workgroup sizes the dispatches assume.
    use super::blocks::tests_layout as simulation;
    use super::field::tests_layout as field;
    use crate::gpu::shader::naga_layout::{constant, module, struct_size, workgroup_size};
    use crate::gpu::shader::Shader;
    use crate::gpu::transforms::TEXELS_PER_FRAGMENT;

    #[test]
    fn the_douglas_passes_are_laid_out_as_the_shader() {
        let m = module(Shader::Douglas);
        assert_eq!(struct_size(&m, "Params") as usize, field::PARAMS_SIZE);
        for entry in ["solve_x", "solve_y", "solve_z"] {
            assert_eq!(
                workgroup_size(&m, entry),
                [field::LINE_GROUP, 1, 1],
                "{entry}"
            );
        }
        for entry in ["rhs", "gradient"] {
            let n = field::NODE_GROUP;
            assert_eq!(workgroup_size(&m, entry), [n, n, 1], "{entry}");
        }
    }

    #[test]
    fn the_fragment_passes_are_laid_out_as_the_shader() {
        let m = module(Shader::Fragments);
        for (name, size) in simulation::STRUCT_SIZES {
            assert_eq!(struct_size(&m, name) as usize, size, "struct {name}");
        }
        assert_eq!(struct_size(&m, "Transform"), 16 * TEXELS_PER_FRAGMENT);
        assert_eq!(constant(&m, "MAX_BLASTS") as usize, super::MAX_GPU_BLASTS);
        for (name, value) in simulation::STATES {
            assert_eq!(constant(&m, name), value, "const {name}");
        }
        for entry in ["wake", "move_fragments"] {
            assert_eq!(
                workgroup_size(&m, entry),
                [simulation::GROUP, 1, 1],
                "{entry}"
            );
        }
    }
}
