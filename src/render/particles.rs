//! Smoke and dust as soft camera-facing billboards (`vs_particle` / `fs_particle` in
//! `shaders/mesh.wgsl`): one instance per particle, drawn after the opaque pass, depth-tested
//! and blended, never written to depth.

use bytemuck::{Pod, Zeroable};

use crate::sim::smoke::ParticleRow;

/// One particle as the shader reads it (an instance of the billboard): a
/// [`ParticleRow`] (`Smoke::rows`), the same 32 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ParticleRaw {
    /// xyz: the centre (m); w: the half width (m).
    pub centre: [f32; 4],
    /// rgb: its colour, as displayed; a: its opacity.
    pub color: [f32; 4],
}

impl ParticleRaw {
    /// `rows` as the shader's instances, without a copy.
    pub fn cast(rows: &[ParticleRow]) -> &[ParticleRaw] {
        bytemuck::cast_slice(rows)
    }

    /// The instance attributes (locations 0 and 1 of `vs_particle`).
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 2] =
        wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];
}

/// The instance buffer and how many it holds.
pub(super) struct ParticleBuffer {
    pub buffer: Option<wgpu::Buffer>,
    capacity: usize,
    pub count: u32,
}

impl ParticleBuffer {
    pub fn new() -> Self {
        Self {
            buffer: None,
            capacity: 0,
            count: 0,
        }
    }

    /// Writes `rows`, growing the buffer (to the next power of two) when they do not fit.
    pub fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, rows: &[ParticleRaw]) {
        self.count = rows.len() as u32;
        if rows.is_empty() {
            return;
        }
        if rows.len() > self.capacity || self.buffer.is_none() {
            self.capacity = rows.len().next_power_of_two().max(256);
            self.buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("blastfield particles"),
                size: (self.capacity * std::mem::size_of::<ParticleRaw>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        if let Some(b) = &self.buffer {
            queue.write_buffer(b, 0, bytemuck::cast_slice(rows));
        }
    }
}
