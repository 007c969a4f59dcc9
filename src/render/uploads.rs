//! What changes every frame: the fragments' transforms (a float texture, which WebGL2 can read
//! too), the field slice, and the globals uniform. The layouts here are the shader's
//! (`shaders/mesh.wgsl`); the tests below check them against its source.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use super::{View, MAX_SLICE};
use crate::gpu::transforms::{FragmentRaw, TRANSFORMS_PER_ROW, TRANSFORM_TEX_WIDTH};
use crate::sim::effects::{self, MAX_FIREBALLS};
use crate::sim::Simulation;

/// The uniform block (`Globals` in `shaders/mesh.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(super) struct GlobalsRaw {
    pub view_proj: [[f32; 4]; 4],
    pub eye: [f32; 4],
    pub light: [f32; 4],
    pub blast: [f32; 4],
    pub misc: [f32; 4],
    pub interior: [f32; 4],
    pub ground: [f32; 4],
    pub slice: [f32; 4],
    pub background: [f32; 4],
    pub flash: [f32; 4],
    pub effects: [f32; 4],
    pub fireballs: [[f32; 4]; MAX_FIREBALLS],
    pub fire_looks: [[f32; 4]; MAX_FIREBALLS],
}

/// What the renderer knows of the field slice it uploaded.
#[derive(Clone, Debug)]
pub(super) struct Slice {
    data: Vec<f32>,
    /// Nodes per side (0: none uploaded).
    pub n: u32,
    /// Colour scale, 1 / (a slowly decaying maximum speed).
    pub scale: f32,
}

impl Default for Slice {
    fn default() -> Self {
        Self {
            data: Vec::new(),
            n: 0,
            scale: 1.0,
        }
    }
}

/// Fills `staging` with the transforms of `sim`'s first `capacity` fragments, padded to whole
/// rows of the transform texture.
pub(super) fn fill_transforms(staging: &mut Vec<FragmentRaw>, capacity: u32, sim: &Simulation) {
    let n = sim.fragments().len().min(capacity as usize);
    FragmentRaw::fill_rows(staging, sim, n, FragmentRaw::IDENTITY);
}

/// Writes `staging` (whole rows, as [`fill_transforms`] leaves it) into `texture`.
pub(super) fn write_transforms(
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    staging: &[FragmentRaw],
) {
    let rows = (staging.len() as u32 / TRANSFORMS_PER_ROW).max(1);
    queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        bytemuck::cast_slice(staging),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(TRANSFORM_TEX_WIDTH * 16),
            rows_per_image: Some(rows),
        },
        wgpu::Extent3d {
            width: TRANSFORM_TEX_WIDTH,
            height: rows,
            depth_or_array_layers: 1,
        },
    );
}

/// Copies the first `count` fragments' transforms from `source` (whole rows, as
/// [`write_transforms`] writes them) into `texture`, on the GPU.
pub(super) fn copy_transforms(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    source: &wgpu::Buffer,
    count: u32,
) {
    let rows = count.div_ceil(TRANSFORMS_PER_ROW).max(1);
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("blastfield transforms from the GPU solver"),
    });
    encoder.copy_buffer_to_texture(
        wgpu::TexelCopyBufferInfo {
            buffer: source,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(TRANSFORM_TEX_WIDTH * 16),
                rows_per_image: Some(rows),
            },
        },
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::Extent3d {
            width: TRANSFORM_TEX_WIDTH,
            height: rows,
            depth_or_array_layers: 1,
        },
    );
    queue.submit(Some(encoder.finish()));
}

impl Slice {
    /// Takes the speed on the horizontal plane through blast 0 (and the colour scale) from
    /// `sim`, for [`Slice::write`].
    pub fn fill(&mut self, sim: &Simulation) {
        let field = sim.field(0);
        let g = *field.grid();
        let n = g.n.min(MAX_SLICE as usize);
        let mid = (g.n - 1) / 2;
        self.data.clear();
        let mut max = 0.0f32;
        for k in 0..n {
            for i in 0..n {
                let v = field.speed()[g.index(i, mid, k)];
                max = max.max(v);
                self.data.push(v);
            }
        }
        // A slowly decaying scale keeps the colours readable as the field weakens.
        self.scale = 1.0 / max.max(1e-3).max(0.2 / self.scale.max(1e-6));
        self.n = n as u32;
    }

    /// The speeds taken by [`Slice::fill`], `n × n` row by row.
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// Writes the speeds taken by [`Slice::fill`] into `texture`.
    pub fn write(&self, queue: &wgpu::Queue, texture: &wgpu::Texture) {
        let n = self.n;
        if n == 0 {
            return;
        }
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&self.data),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(n * 4),
                rows_per_image: Some(n),
            },
            wgpu::Extent3d {
                width: n,
                height: n,
                depth_or_array_layers: 1,
            },
        );
    }
}

/// What the frame's globals depend on besides the view.
pub(super) struct FrameInputs {
    pub aspect: f32,
    pub has_texture: bool,
    pub slice: (f32, u32),
    pub srgb_target: bool,
    /// The steps the fragments drawn have taken, where that is not `sim`'s own (the GPU
    /// solver leads it): the front is drawn where it stands then.
    pub steps: Option<u64>,
}

/// Where the blast is and how far its front has gone (0 before the first step) after `steps`
/// steps (`sim`'s own when `None`).
pub(super) fn front_of(sim: &Simulation, steps: Option<u64>) -> (Vec3, f32, f32) {
    if sim.blast_count() == 0 {
        return (Vec3::ZERO, 0.0, 1.0);
    }
    // The simulation's time after n steps is step_time(n), its own steps' included.
    let steps = steps.unwrap_or(sim.steps());
    let radius = if steps > 0 {
        let time = crate::sim::step_time(steps, sim.params().tau);
        sim.front(0).radius(time - sim.blast(0).delay)
    } else {
        0.0
    };
    (
        sim.blast(0).point,
        radius,
        sim.field(0).grid().half_extent(),
    )
}

impl GlobalsRaw {
    /// The uniform block for drawing `sim` as `view` shows it.
    pub fn new(sim: &Simulation, view: &View, frame: &FrameInputs) -> Self {
        let cam = &view.camera;
        let (blast, front_radius, extent) = front_of(sim, frame.steps);
        let ground_y = sim.params().ground_height().unwrap_or(0.0);
        let light = Vec3::new(0.4, 0.9, 0.3).normalize();
        Self {
            view_proj: cam.view_proj(frame.aspect).to_cols_array_2d(),
            eye: cam.eye().extend(1.0).to_array(),
            light: light.extend(0.28).to_array(),
            blast: blast.extend(front_radius).to_array(),
            misc: [
                view.crack_width,
                f32::from(u8::from(frame.has_texture)),
                ground_y,
                (cam.distance * 4.0).max(extent * 4.0),
            ],
            interior: [0.62, 0.58, 0.52, 1.0],
            ground: [cam.target.x, ground_y, cam.target.z, extent],
            slice: [
                frame.slice.0,
                0.75,
                frame.slice.1 as f32,
                if frame.srgb_target { 0.0 } else { 1.0 },
            ],
            background: view.background.extend(1.0).to_array(),
            ..Self::effects(sim, view, frame.steps, extent)
        }
    }

    /// The flash and the fireballs `sim` shows after `steps` steps (its own when `None`), when
    /// `view` shows them; the rest of the block zeroed.
    fn effects(sim: &Simulation, view: &View, steps: Option<u64>, extent: f32) -> Self {
        let mut g = Self::zeroed();
        if !view.show_flash || sim.blast_count() == 0 {
            return g;
        }
        let steps = steps.unwrap_or(sim.steps());
        if steps == 0 {
            return g;
        }
        let time = crate::sim::step_time(steps, sim.params().tau);
        // Three flashes a real second at most, whatever the playback rate.
        let gap = FLASH_GAP
            * if view.playback > 0.0 {
                view.playback
            } else {
                1.0
            };
        let flash = effects::flash(sim, time, gap);
        g.flash = flash.point.extend(flash.intensity).to_array();
        let mut count = 0;
        for i in 0..sim.blast_count() {
            let Some(b) = effects::fireball(sim, i, time).filter(|_| count < MAX_FIREBALLS) else {
                continue;
            };
            g.fireballs[count] = b.centre.extend(b.radius).to_array();
            g.fire_looks[count] = [b.heat, b.opacity, 0.0, 0.0];
            count += 1;
        }
        // The time only while something moves with it, so a settled frame stays the same.
        let live = count > 0 || flash.intensity > 0.0;
        // The flash reaches twice the grid's half width (the model and the ground round it).
        g.effects = [
            2.0 * extent,
            if live { time } else { 0.0 },
            count as f32,
            0.0,
        ];
        g
    }
}

/// The least real time between two flashes (s; × the view's playback rate in simulated
/// time): at most three a second (WCAG 2.3.1).
pub(super) const FLASH_GAP: f32 = 1.0 / 3.0;

#[cfg(test)]
mod tests {
    //! The Rust layouts against `shaders/mesh.wgsl`, read with naga (wgpu's own front end).
    use super::*;
    use crate::gpu::shader::naga_layout::struct_size;
    use crate::gpu::shader::{naga_layout, Shader};
    use crate::render::VertexRaw;

    fn module() -> naga::Module {
        naga_layout::module(Shader::Mesh)
    }

    #[test]
    fn the_flash_limit_is_three_a_real_second_at_any_playback_rate() {
        use crate::sim::{BlastParams, BlastSpec, FragmentShape};
        let plate = FragmentShape::plate_cloud(4);
        let blasts = [
            BlastSpec::at(Vec3::ZERO),
            BlastSpec {
                point: Vec3::new(0.1, 0.0, 0.0),
                delay: 0.2,
            },
        ];
        let sim = Simulation::new(BlastParams::default(), &plate, &blasts).unwrap();
        let steps = crate::sim::steps_to_reach(0.21, sim.params().tau);
        let flash = |playback: f32| {
            let view = View {
                playback,
                ..View::default()
            };
            GlobalsRaw::effects(&sim, &view, Some(steps), 1.0).flash[3]
        };
        // 0.2 s of simulated time apart: a third of a real second at 0.6 s a second and
        // slower, so the second charge flashes; at real time it is only 0.2 s after the first.
        assert!(flash(0.5) > 0.5, "{}", flash(0.5));
        assert!(flash(1.0) < 0.1, "{}", flash(1.0));
        assert!(flash(10.0) < 0.1, "{}", flash(10.0));
    }

    #[test]
    fn the_globals_block_is_the_shaders() {
        let m = module();
        assert_eq!(
            struct_size(&m, "Globals") as usize,
            std::mem::size_of::<GlobalsRaw>()
        );
    }

    #[test]
    fn the_vertex_layout_is_the_shaders() {
        let m = module();
        let (_, vertex_in) = m
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some("VertexIn"))
            .expect("mesh.wgsl has struct VertexIn");
        let naga::TypeInner::Struct { members, .. } = &vertex_in.inner else {
            panic!("VertexIn is not a struct");
        };
        let locations: Vec<u32> = members
            .iter()
            .filter_map(|mem| match mem.binding {
                Some(naga::Binding::Location { location, .. }) => Some(location),
                _ => None,
            })
            .collect();
        let ours: Vec<u32> = VertexRaw::ATTRIBUTES
            .iter()
            .map(|a| a.shader_location)
            .collect();
        assert_eq!(locations, ours);
    }
}
