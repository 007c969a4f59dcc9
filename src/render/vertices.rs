//! The model's vertices as the GPU reads them: position, normal, UV, colour, rest centre,
//! fragment index and flags (`VertexIn` in `shaders/mesh.wgsl`; a test checks the locations).

use bytemuck::{Pod, Zeroable};
use glam::Vec4;

use crate::fracture::{Fractured, SurfaceKind};

/// One vertex as the GPU reads it (56 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct VertexRaw {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    /// Linear RGBA, 8 bits per channel (material factor × vertex colour).
    pub color: [u8; 4],
    pub crack: [f32; 3],
    pub fragment: u32,
    /// Bits 0–1: surface kind; bit 2: textured; bits 8–15: the base-colour layer.
    pub flags: u32,
}

impl VertexRaw {
    /// The attributes at shader locations 0–6 (`VertexIn` in `shaders/mesh.wgsl`).
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 7] = wgpu::vertex_attr_array![
        0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Unorm8x4,
        4 => Float32x3, 5 => Uint32, 6 => Uint32
    ];
}

/// Most base-colour images a model draws with (layers of the array texture; the vertex flags
/// hold eight bits of layer, and every browser allows 256 layers).
pub const MAX_TEXTURE_LAYERS: u32 = crate::model::MAX_TEXTURES as u32;

/// Vertex `i` of a fractured model as the GPU reads it. Material base colours are multiplied
/// into the vertex colours; `layers[m]` is the base-colour layer material `m` samples, where
/// it has one that holds its image.
pub(super) fn vertex(model: &Fractured, layers: &[Option<u32>], i: usize) -> VertexRaw {
    let r = &model.render;
    let m = r.material[i] as usize;
    let factor = model
        .materials
        .get(m)
        .map_or(Vec4::ONE, |mat| mat.base_color);
    let c = (r.colors[i] * factor).clamp(Vec4::ZERO, Vec4::ONE) * 255.0 + 0.5;
    let kind = match r.kind[i] {
        SurfaceKind::Outer => 0,
        SurfaceKind::Inner => 1,
        SurfaceKind::Side => 2,
    };
    let layer = layers
        .get(m)
        .copied()
        .flatten()
        .filter(|_| r.kind[i] == SurfaceKind::Outer);
    VertexRaw {
        position: r.positions[i].to_array(),
        normal: r.normals[i].to_array(),
        uv: r.uvs[i].to_array(),
        color: [c.x as u8, c.y as u8, c.z as u8, c.w as u8],
        crack: r.crack[i].to_array(),
        fragment: r.fragment[i],
        flags: kind | layer.map_or(0, |l| 4 | (l << 8)),
    }
}
