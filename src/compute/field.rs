//! [`GpuField`]: the Douglas step of [`crate::sim::Field`] in compute shaders.

use glam::Vec4;
use wgpu::util::DeviceExt;

use super::{buffer_entry, compute_pipelines, Shader};
use crate::gpu::readback::read_buffer;
use crate::sim::Field;

/// Invocations per workgroup of the line solves (`solve_x`, `solve_y`, `solve_z`).
const LINE_GROUP: u32 = 64;
/// Workgroup edge of the node passes (`rhs`, `gradient`: 8 × 8 × 1).
const NODE_GROUP: u32 = 8;

/// The uniform block of `douglas.wgsl` (`Params`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ParamsRaw {
    n: u32,
    r: f32,
    tc: f32,
    half_r: f32,
    inv_h: f32,
    half_inv_h: f32,
    clamp: u32,
    _pad: u32,
}

impl ParamsRaw {
    fn of(field: &Field) -> Self {
        let grid = field.grid();
        let inv_h = 1.0 / grid.h;
        Self {
            n: grid.n as u32,
            r: field.mesh_ratio(),
            tc: field.source_per_step(),
            half_r: field.factors().half_r,
            inv_h,
            half_inv_h: 0.5 * inv_h,
            clamp: u32::from(field.clamps()),
            _pad: 0,
        }
    }
}

/// The bindings' layout (the uniform, then the speed, the scratch, the factors and `(v, ∇v)`)
/// and the five passes of a step, in the order a step runs them.
fn passes(device: &wgpu::Device) -> (wgpu::BindGroupLayout, [wgpu::ComputePipeline; 5]) {
    let rw = wgpu::BufferBindingType::Storage { read_only: false };
    let ro = wgpu::BufferBindingType::Storage { read_only: true };
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("blastfield field layout"),
        entries: &[
            buffer_entry(0, wgpu::BufferBindingType::Uniform, false),
            buffer_entry(1, rw, false),
            buffer_entry(2, rw, false),
            buffer_entry(3, ro, false),
            buffer_entry(4, rw, false),
        ],
    });
    let passes = compute_pipelines(
        device,
        "blastfield douglas.wgsl",
        Shader::Douglas,
        &layout,
        ["rhs", "solve_x", "solve_y", "solve_z", "gradient"],
    );
    (layout, passes)
}

/// One blast's speed field on the GPU: the speed `v`, the solves' scratch and `(v, ∇v)` per
/// node in storage buffers, advanced by [`GpuField::encode_step`] without any read-back. Its z
/// lines always run up the planes, where the CPU's alternate from step to step: the same
/// system, solved with other rounding on every other step (the tests compare within 10⁻⁴ of
/// the peak).
pub struct GpuField {
    n: u32,
    steps: u64,
    speed: wgpu::Buffer,
    sampled: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    /// `rhs`, `solve_x`, `solve_y`, `solve_z`, `gradient`, in the order a step runs them.
    passes: [wgpu::ComputePipeline; 5],
}

impl GpuField {
    /// Uploads `field`'s speed and Thomas factors; the GPU field then steps as `field` would
    /// (the same r, τ c, clamping and faces).
    ///
    /// # Errors
    /// The grid is too large for the device: `(v, ∇v)` takes 16 bytes a node in one storage
    /// binding (129³: 34 MB; the 128 MiB WebGPU guarantees hold grids up to 203³).
    pub fn new(device: &wgpu::Device, field: &Field) -> Result<Self, String> {
        let limits = device.limits();
        let need = field.grid().len() as u64 * 16;
        let most = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        if need > most {
            return Err(format!(
                "a {n}³ grid needs {need} bytes in one storage buffer; this device allows {most}",
                n = field.grid().n
            ));
        }
        let params = ParamsRaw::of(field);
        let n = params.n;
        let storage = |label: &str, contents: &[u8], copy: bool| {
            let mut usage = wgpu::BufferUsages::STORAGE;
            if copy {
                usage |= wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
            }
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("blastfield field params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let speed = storage(
            "blastfield field speed",
            bytemuck::cast_slice(field.speed()),
            true,
        );
        let len = field.speed().len();
        let delta = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("blastfield field scratch"),
            size: (len * 4) as u64,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let factors = field.factors();
        // The inverted pivots, then the back-substitution factors: one buffer, so that the
        // passes need four storage buffers, the least a device offers (WebGL2-class limits).
        let both: Vec<f32> = factors
            .inv_pivot
            .iter()
            .chain(&factors.back)
            .copied()
            .collect();
        let factors = storage(
            "blastfield field factors",
            bytemuck::cast_slice(&both),
            false,
        );
        let sampled = storage(
            "blastfield field (v, grad v)",
            bytemuck::cast_slice(&field.sampled_now()),
            true,
        );
        let (layout, passes) = passes(device);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blastfield field bindings"),
            layout: &layout,
            entries: &[&uniform, &speed, &delta, &factors, &sampled]
                .iter()
                .enumerate()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
                .collect::<Vec<_>>(),
        });
        Ok(Self {
            n,
            steps: field.steps(),
            speed,
            sampled,
            bind_group,
            passes,
        })
    }

    /// Nodes per axis.
    pub fn n(&self) -> u32 {
        self.n
    }

    /// Steps taken (those of the field it was made from included).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The speed buffer, 4 bytes a node (read back for checkpoints).
    pub(super) fn speed_buffer(&self) -> &wgpu::Buffer {
        &self.speed
    }

    /// The `(v, ∇v)` buffer, 16 bytes a node (bound by the fragment passes).
    pub(super) fn sampled_buffer(&self) -> &wgpu::Buffer {
        &self.sampled
    }

    /// Records `count` Douglas steps, each with its gradient, into `encoder`.
    pub fn encode_steps(&mut self, encoder: &mut wgpu::CommandEncoder, count: u32) {
        let m = self.n - 2;
        let lines = (m * m).div_ceil(LINE_GROUP);
        let node_groups = |k: u32| [k.div_ceil(NODE_GROUP), k.div_ceil(NODE_GROUP), k];
        let sizes = [
            node_groups(m),
            [lines, 1, 1],
            [lines, 1, 1],
            [lines, 1, 1],
            node_groups(self.n),
        ];
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("blastfield douglas"),
            timestamp_writes: None,
        });
        pass.set_bind_group(0, &self.bind_group, &[]);
        for _ in 0..count {
            for (pipeline, [x, y, z]) in self.passes.iter().zip(sizes) {
                pass.set_pipeline(pipeline);
                pass.dispatch_workgroups(x, y, z);
            }
        }
        self.steps += u64::from(count);
    }

    /// Records one step ([`GpuField::encode_steps`] with 1).
    pub fn encode_step(&mut self, encoder: &mut wgpu::CommandEncoder) {
        self.encode_steps(encoder, 1);
    }

    /// Runs `count` steps (one submission).
    pub fn step(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, count: u32) {
        let mut encoder = device.create_command_encoder(&Default::default());
        self.encode_steps(&mut encoder, count);
        queue.submit(Some(encoder.finish()));
    }

    /// The speed at every node, read back ([`crate::sim::Grid::index`] order).
    ///
    /// # Errors
    /// When the read-back fails (device lost).
    pub async fn read_speed(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<f32>, String> {
        let bytes = read_buffer(device, queue, &self.speed).await?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// `(v, ∂v/∂x, ∂v/∂y, ∂v/∂z)` at every node, read back.
    ///
    /// # Errors
    /// When the read-back fails (device lost).
    pub async fn read_sampled(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<Vec4>, String> {
        let bytes = read_buffer(device, queue, &self.sampled).await?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }
}

#[cfg(test)]
mod tests {
    //! The Douglas passes' Rust layout against `douglas.wgsl`, read with naga: the `Params`
    //! block's size and the workgroup sizes the dispatches assume.
    use super::{ParamsRaw, LINE_GROUP, NODE_GROUP};
    use crate::gpu::shader::naga_layout::{module, struct_size, workgroup_size};
    use crate::gpu::shader::Shader;

    #[test]
    fn the_douglas_passes_are_laid_out_as_the_shader() {
        let m = module(Shader::Douglas);
        assert_eq!(
            struct_size(&m, "Params") as usize,
            std::mem::size_of::<ParamsRaw>()
        );
        for entry in ["solve_x", "solve_y", "solve_z"] {
            assert_eq!(workgroup_size(&m, entry), [LINE_GROUP, 1, 1], "{entry}");
        }
        for entry in ["rhs", "gradient"] {
            let n = NODE_GROUP;
            assert_eq!(workgroup_size(&m, entry), [n, n, 1], "{entry}");
        }
    }
}
