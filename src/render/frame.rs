//! One frame: the depth (and multisample) targets sized to the output, then one pass that
//! draws the ground, the fragments and the overlays (fireballs, velocity lines, field slice,
//! wave front).

use super::pipelines::Pipelines;
use super::{View, DEPTH_FORMAT};
use crate::sim::Simulation;

/// The depth and multisample colour targets of one output size.
pub(super) struct Targets {
    width: u32,
    height: u32,
    depth: wgpu::TextureView,
    msaa: Option<wgpu::TextureView>,
}

impl Targets {
    /// Targets for `width × height` with `samples` samples of colour `format`.
    pub fn new(
        device: &wgpu::Device,
        (width, height): (u32, u32),
        format: wgpu::TextureFormat,
        samples: u32,
    ) -> Self {
        let make = |label, format, samples| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width,
                        height,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        Self {
            width,
            height,
            depth: make("blastfield depth", DEPTH_FORMAT, samples),
            msaa: (samples > 1).then(|| make("blastfield msaa colour", format, samples)),
        }
    }

    /// Whether these targets are `width × height`.
    pub fn fits(&self, (width, height): (u32, u32)) -> bool {
        self.width == width && self.height == height
    }
}

/// The model's buffers as the pass draws them.
pub(super) struct Geometry<'a> {
    pub vertices: &'a wgpu::Buffer,
    pub indices: &'a wgpu::Buffer,
    pub index_count: u32,
    /// Velocity lines to draw (one per fragment).
    pub arrows: u32,
}

/// Everything one pass draws with.
pub(super) struct Pass<'a> {
    pub pipelines: &'a Pipelines,
    pub bind_group: &'a wgpu::BindGroup,
    pub geometry: Option<Geometry<'a>>,
    pub slice_nodes: u32,
    pub front_radius: f32,
    /// Fireballs to draw.
    pub fireballs: u32,
    /// The smoke and dust billboards and how many.
    pub particles: Option<(&'a wgpu::Buffer, u32)>,
}

impl Pass<'_> {
    /// Records the pass into `encoder`, drawing into `target` (resolved from the multisample
    /// target when there is one).
    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        target: &wgpu::TextureView,
        sim: &Simulation,
        view: &View,
    ) {
        let (color, resolve) = match &targets.msaa {
            Some(m) => (m, Some(target)),
            None => (target, None),
        };
        let bg = view.background;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("blastfield main pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: f64::from(bg.x),
                        g: f64::from(bg.y),
                        b: f64::from(bg.z),
                        a: 1.0,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, self.bind_group, &[]);
        if view.show_ground && sim.params().ground_enabled {
            pass.set_pipeline(&self.pipelines.ground);
            pass.draw(0..6, 0..1);
        }
        if let Some(g) = self.geometry.as_ref().filter(|g| g.index_count > 0) {
            pass.set_pipeline(&self.pipelines.mesh);
            pass.set_vertex_buffer(0, g.vertices.slice(..));
            pass.set_index_buffer(g.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..g.index_count, 0, 0..1);
        }
        self.overlays(&mut pass, view);
    }

    /// The fireballs, the velocity lines, then the translucent field slice and wave front.
    fn overlays(&self, pass: &mut wgpu::RenderPass<'_>, view: &View) {
        if view.show_flash && self.fireballs > 0 {
            pass.set_pipeline(self.pipelines.fireball());
            // The same UV sphere as the wave front's, once per fireball.
            pass.draw(0..16 * 32 * 6, 0..self.fireballs);
        }
        if let Some((buffer, n)) = self.particles.filter(|&(_, n)| view.show_smoke && n > 0) {
            pass.set_pipeline(self.pipelines.particles());
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..6, 0..n);
        }
        let arrows = self.geometry.as_ref().map_or(0, |g| g.arrows);
        if view.show_arrows && arrows > 0 {
            pass.set_pipeline(self.pipelines.arrows());
            pass.draw(0..2, 0..arrows);
        }
        if view.show_slice && self.slice_nodes > 0 {
            pass.set_pipeline(self.pipelines.slice());
            pass.draw(0..6, 0..1);
        }
        if view.show_front && self.front_radius > 0.0 {
            pass.set_pipeline(self.pipelines.front());
            // 16 × 32 quads of a UV sphere.
            pass.draw(0..16 * 32 * 6, 0..1);
        }
    }
}
