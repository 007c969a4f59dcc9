//! The fragments' transforms as the GPU holds them: a [`FragmentRaw`] block of four RGBA32F
//! texels per fragment, [`TRANSFORMS_PER_ROW`] to a row. The compute passes write this layout
//! (`shaders/fragments.wgsl`), the renderer reads it (`shaders/mesh.wgsl`); the tests below
//! check both shaders against it.

use bytemuck::{Pod, Zeroable};

use crate::sim::{FragmentState, Simulation};

/// Fragments per transform-texture row (`PER_ROW` in `shaders/mesh.wgsl`; a test checks).
pub const TRANSFORMS_PER_ROW: u32 = 256;

/// One fragment's block of the transform texture: four RGBA32F texels, read by the shader's
/// `fragment_texel(i, TEXEL_*)`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FragmentRaw {
    /// Texel `TEXEL_TRANSLATION`: xyz translation from the rest pose (m), w unused.
    pub translation: [f32; 4],
    /// Texel `TEXEL_ROTATION`: the rotation quaternion (x, y, z, w).
    pub rotation: [f32; 4],
    /// Texel `TEXEL_CENTRE`: xyz the current centre (m), w 1 while moving.
    pub centre: [f32; 4],
    /// Texel `TEXEL_VELOCITY`: xyz velocity (m/s), w unused.
    pub velocity: [f32; 4],
}

/// RGBA32F texels per fragment.
pub const TEXELS_PER_FRAGMENT: u32 = (std::mem::size_of::<FragmentRaw>() / 16) as u32;
/// Width of the transform texture (texels).
pub const TRANSFORM_TEX_WIDTH: u32 = TRANSFORMS_PER_ROW * TEXELS_PER_FRAGMENT;

impl FragmentRaw {
    /// Fragment `i` of `sim` now.
    pub fn of(sim: &Simulation, i: usize) -> Self {
        let f = sim.fragments();
        let (t, q) = f.transform(i);
        let moving = f.state[i] == FragmentState::Moving;
        Self {
            translation: t.extend(0.0).to_array(),
            rotation: q.to_array(),
            centre: f.position[i]
                .extend(if moving { 1.0 } else { 0.0 })
                .to_array(),
            velocity: f.velocity[i].extend(0.0).to_array(),
        }
    }

    /// The identity transform of a fragment at rest.
    pub const IDENTITY: Self = Self {
        translation: [0.0; 4],
        rotation: [0.0, 0.0, 0.0, 1.0],
        centre: [0.0; 4],
        velocity: [0.0; 4],
    };

    /// Fills `out` with `sim`'s first `count` fragments now, padded with `pad` to whole rows
    /// of the transform texture (at least one row).
    pub fn fill_rows(out: &mut Vec<Self>, sim: &Simulation, count: usize, pad: Self) {
        let rows = (count as u32).div_ceil(TRANSFORMS_PER_ROW).max(1);
        out.clear();
        out.extend((0..count).map(|i| Self::of(sim, i)));
        out.resize((rows * TRANSFORMS_PER_ROW) as usize, pad);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::shader::naga_layout::{constant, module};
    use crate::gpu::shader::Shader;

    #[test]
    fn the_transform_texture_layout_is_the_shaders() {
        let m = module(Shader::Mesh);
        assert_eq!(constant(&m, "PER_ROW"), TRANSFORMS_PER_ROW);
        assert_eq!(constant(&m, "TEXELS_PER_FRAGMENT"), TEXELS_PER_FRAGMENT);
        let fields = [
            (
                "TEXEL_TRANSLATION",
                std::mem::offset_of!(FragmentRaw, translation),
            ),
            (
                "TEXEL_ROTATION",
                std::mem::offset_of!(FragmentRaw, rotation),
            ),
            ("TEXEL_CENTRE", std::mem::offset_of!(FragmentRaw, centre)),
            (
                "TEXEL_VELOCITY",
                std::mem::offset_of!(FragmentRaw, velocity),
            ),
        ];
        for (name, offset) in fields {
            assert_eq!(constant(&m, name) as usize, offset / 16, "{name}");
        }
        assert_eq!(std::mem::size_of::<FragmentRaw>(), 64);
    }
}
