//! Smoke and dust as soft camera-facing billboards (`vs_particle` / `fs_particle` in
//! `shaders/mesh.wgsl`): one instance per particle, drawn after the opaque pass, depth-tested
//! and blended, never written to depth.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use crate::sim::particles::{ParticleKind, Particles};
use crate::sim::smoke::Smoke;

/// One particle as the shader reads it (an instance of the billboard).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ParticleRaw {
    /// xyz: the centre (m); w: the half width (m).
    pub centre: [f32; 4],
    /// rgb: its colour, as displayed; a: its opacity.
    pub color: [f32; 4],
}

impl ParticleRaw {
    /// The instance attributes (locations 0 and 1 of `vs_particle`).
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 2] =
        wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];
}

/// The most a billboard's opacity reaches: dozens overlap before the debris behind is hidden
/// (six at the peak leave a tenth of it, and they thin out as they spread).
pub const MAX_OPACITY: f32 = 0.35;

const SMOKE: Vec3 = Vec3::new(0.2, 0.19, 0.18);
const DUST: Vec3 = Vec3::new(0.66, 0.58, 0.47);
const EMBER: Vec3 = Vec3::new(1.0, 0.45, 0.12);

/// `smoke`'s particles as the shader draws them: smoke glowing like the fireball when young,
/// greying as it cools; dust the colour of dry earth.
pub fn rows(smoke: &Smoke) -> Vec<ParticleRaw> {
    let p: &Particles = &smoke.particles;
    (0..p.len())
        .map(|i| {
            let (size, opacity) = p.look(&smoke.law, i);
            let young = (1.0f32 - p.ages[i] / (0.08 * smoke.law.life.max(1e-6))).clamp(0.0, 1.0);
            let rgb = match p.kinds[i] {
                ParticleKind::Smoke => SMOKE.lerp(EMBER, young),
                ParticleKind::Dust => DUST,
            };
            ParticleRaw {
                centre: p.positions[i].extend(size).to_array(),
                color: rgb.extend(opacity * MAX_OPACITY).to_array(),
            }
        })
        .collect()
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
