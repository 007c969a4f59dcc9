//! The wgpu renderer: every fragment in one static vertex buffer and one draw, with per-frame
//! uploads of only the fragment transforms (a float texture, which WebGL2 can read too).
//!
//! Runs on WebGPU, on WebGL2 (wgpu's downlevel path: no storage buffers, no compute) and
//! natively (offscreen, e.g. lavapipe in tests). Shaders live in `shaders/`.

pub mod offscreen;

use bytemuck::{Pod, Zeroable};
use glam::{Vec3, Vec4};

pub use crate::camera::OrbitCamera;
use crate::fracture::{Fractured, SurfaceKind};
use crate::sim::Simulation;
pub use crate::view::View;

#[cfg(not(target_arch = "wasm32"))]
pub mod figure;
pub use offscreen::{Offscreen, OFFSCREEN_FORMAT};

/// WGSL of the renderer (mesh, ground, wave front, field slice).
pub const MESH_WGSL: &str = include_str!("../../shaders/mesh.wgsl");

/// Fragments per transform-texture row; must match `PER_ROW` in `shaders/mesh.wgsl`.
pub const TRANSFORMS_PER_ROW: u32 = 256;
/// RGBA32F texels per fragment: translation, rotation, (centre, moving), (velocity, 0).
const TEXELS_PER_FRAGMENT: u32 = 4;
const TRANSFORM_TEX_WIDTH: u32 = TRANSFORMS_PER_ROW * TEXELS_PER_FRAGMENT;
/// Largest field slice the renderer keeps (the largest grid allowed, 257 nodes).
const MAX_SLICE: u32 = 257;
/// Depth format of the main pass.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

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
    /// Bits 0–1: surface kind; bit 2: uses the base texture.
    pub flags: u32,
}

/// The uniform block (`Globals` in `shaders/mesh.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct GlobalsRaw {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
    blast: [f32; 4],
    misc: [f32; 4],
    interior: [f32; 4],
    ground: [f32; 4],
    slice: [f32; 4],
    background: [f32; 4],
}

/// Converts a fractured model to GPU vertices. Material base colours are multiplied into the
/// vertex colours; `textured_material` (if any) is the one material whose base texture the
/// renderer binds.
pub fn vertices(model: &Fractured, textured_material: Option<u32>) -> Vec<VertexRaw> {
    let r = &model.render;
    (0..r.positions.len())
        .map(|i| {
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
            let textured =
                textured_material == Some(r.material[i]) && r.kind[i] == SurfaceKind::Outer;
            VertexRaw {
                position: r.positions[i].to_array(),
                normal: r.normals[i].to_array(),
                uv: r.uvs[i].to_array(),
                color: [c.x as u8, c.y as u8, c.z as u8, c.w as u8],
                crack: r.crack[i].to_array(),
                fragment: r.fragment[i],
                flags: kind | if textured { 4 } else { 0 },
            }
        })
        .collect()
}

struct Targets {
    width: u32,
    height: u32,
    depth: wgpu::TextureView,
    msaa: Option<wgpu::TextureView>,
}

/// The renderer. Owns its pipelines and buffers; the device and queue are shared handles.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    format: wgpu::TextureFormat,
    sample_count: u32,
    mesh: wgpu::RenderPipeline,
    ground: wgpu::RenderPipeline,
    front: wgpu::RenderPipeline,
    slice: wgpu::RenderPipeline,
    arrows: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    globals: wgpu::Buffer,
    transforms: wgpu::Texture,
    transform_capacity: u32,
    base_texture: wgpu::Texture,
    has_texture: bool,
    slice_texture: wgpu::Texture,
    bind_group: wgpu::BindGroup,
    vertex_buffer: Option<wgpu::Buffer>,
    index_buffer: Option<wgpu::Buffer>,
    index_count: u32,
    fragment_count: u32,
    staging: Vec<f32>,
    slice_data: Vec<f32>,
    slice_n: u32,
    slice_scale: f32,
    targets: Option<Targets>,
}

impl Renderer {
    /// Creates the pipelines for colour `format` with `sample_count` samples (1 or 4).
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blastfield mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(MESH_WGSL.into()),
        });
        let tex_entry = |binding, filterable| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blastfield globals layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                tex_entry(1, false),
                tex_entry(2, true),
                wgpu::BindGroupLayoutEntry {
                    binding: 3,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
                tex_entry(4, false),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blastfield pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let vertex_attributes = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Unorm8x4,
            4 => Float32x3, 5 => Uint32, 6 => Uint32
        ];
        let vertex_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<VertexRaw>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &vertex_attributes,
        };
        let depth = |write: bool| wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(write),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        };
        let pipeline = |label: &str,
                        topology: wgpu::PrimitiveTopology,
                        vs: &str,
                        fs: &str,
                        buffers: &[Option<wgpu::VertexBufferLayout>],
                        blend: Option<wgpu::BlendState>,
                        depth_write: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(depth(depth_write)),
                multisample: wgpu::MultisampleState {
                    count: sample_count,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let premultiplied = Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING);
        let mesh = pipeline(
            "blastfield fragments",
            wgpu::PrimitiveTopology::TriangleList,
            "vs_main",
            "fs_main",
            &[Some(vertex_layout)],
            None,
            true,
        );
        let ground = pipeline(
            "blastfield ground",
            wgpu::PrimitiveTopology::TriangleList,
            "vs_ground",
            "fs_ground",
            &[],
            None,
            true,
        );
        let front = pipeline(
            "blastfield wave front",
            wgpu::PrimitiveTopology::TriangleList,
            "vs_front",
            "fs_front",
            &[],
            premultiplied,
            false,
        );
        let slice = pipeline(
            "blastfield field slice",
            wgpu::PrimitiveTopology::TriangleList,
            "vs_slice",
            "fs_slice",
            &[],
            premultiplied,
            false,
        );
        let arrows = pipeline(
            "blastfield velocity arrows",
            wgpu::PrimitiveTopology::LineList,
            "vs_arrow",
            "fs_arrow",
            &[],
            None,
            true,
        );

        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("blastfield globals"),
            size: std::mem::size_of::<GlobalsRaw>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("blastfield base sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let transforms = transform_texture(device, 1);
        let base_texture = rgba_texture(device, queue, 1, 1, &[255; 4]);
        let slice_texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("blastfield field slice"),
            size: wgpu::Extent3d {
                width: MAX_SLICE,
                height: MAX_SLICE,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::R32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let bind_group = make_bind_group(
            device,
            &layout,
            &globals,
            &transforms,
            &base_texture,
            &sampler,
            &slice_texture,
        );
        Self {
            device: device.clone(),
            queue: queue.clone(),
            format,
            sample_count,
            mesh,
            ground,
            front,
            slice,
            arrows,
            layout,
            sampler,
            globals,
            transforms,
            transform_capacity: TRANSFORMS_PER_ROW,
            base_texture,
            has_texture: false,
            slice_texture,
            bind_group,
            vertex_buffer: None,
            index_buffer: None,
            index_count: 0,
            fragment_count: 0,
            staging: Vec::new(),
            slice_data: Vec::new(),
            slice_n: 0,
            slice_scale: 1.0,
            targets: None,
        }
    }

    /// Colour format the pipelines were built for.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Uploads a fractured model: one vertex buffer, one index buffer, and room for its
    /// fragments' transforms. Replaces the previous model.
    pub fn set_model(&mut self, model: &Fractured, textured_material: Option<u32>) {
        let verts = vertices(model, textured_material.filter(|_| self.has_texture));
        self.vertex_buffer = Some(buffer_init(
            &self.device,
            "blastfield fragment vertices",
            bytemuck::cast_slice(&verts),
            wgpu::BufferUsages::VERTEX,
        ));
        self.index_buffer = Some(buffer_init(
            &self.device,
            "blastfield fragment indices",
            bytemuck::cast_slice(&model.render.indices),
            wgpu::BufferUsages::INDEX,
        ));
        self.index_count = model.render.indices.len() as u32;
        self.fragment_count = model.fragments.len() as u32;
        let needed = (model.fragments.len() as u32).max(1);
        if needed > self.transform_capacity {
            let rows = needed.div_ceil(TRANSFORMS_PER_ROW);
            self.transforms = transform_texture(&self.device, rows);
            self.transform_capacity = rows * TRANSFORMS_PER_ROW;
            self.rebind();
        }
    }

    /// Sets the base-colour texture from decoded RGBA8 pixels (sRGB-encoded, as in glTF).
    /// Returns false (and keeps the previous one) when the size is zero, too large for the
    /// device, or the data has the wrong length.
    pub fn set_base_texture(&mut self, width: u32, height: u32, rgba: &[u8]) -> bool {
        let max = self.device.limits().max_texture_dimension_2d;
        if width == 0
            || height == 0
            || width > max
            || height > max
            || rgba.len() != (width * height * 4) as usize
        {
            return false;
        }
        self.base_texture = rgba_texture(&self.device, &self.queue, width, height, rgba);
        self.has_texture = true;
        self.rebind();
        true
    }

    /// Drops the base-colour texture.
    pub fn clear_base_texture(&mut self) {
        self.base_texture = rgba_texture(&self.device, &self.queue, 1, 1, &[255; 4]);
        self.has_texture = false;
        self.rebind();
    }

    fn rebind(&mut self) {
        self.bind_group = make_bind_group(
            &self.device,
            &self.layout,
            &self.globals,
            &self.transforms,
            &self.base_texture,
            &self.sampler,
            &self.slice_texture,
        );
    }

    /// Uploads the fragments' current transforms (8 floats each) and, when `slice` is set,
    /// the speed on the horizontal plane through blast 0.
    pub fn update(&mut self, sim: &Simulation, slice: bool) {
        let f = sim.fragments();
        let n = f.len().min(self.transform_capacity as usize);
        let rows = (n as u32).div_ceil(TRANSFORMS_PER_ROW).max(1);
        self.staging.clear();
        self.staging
            .resize((rows * TRANSFORM_TEX_WIDTH * 4) as usize, 0.0);
        let stride = (TEXELS_PER_FRAGMENT * 4) as usize;
        for i in 0..n {
            let (t, q) = f.transform(i);
            let o = i * stride;
            let moving = f.state[i] == crate::sim::FragmentState::Moving;
            self.staging[o..o + 3].copy_from_slice(&t.to_array());
            self.staging[o + 4..o + 8].copy_from_slice(&q.to_array());
            self.staging[o + 8..o + 11].copy_from_slice(&f.position[i].to_array());
            self.staging[o + 11] = if moving { 1.0 } else { 0.0 };
            self.staging[o + 12..o + 15].copy_from_slice(&f.velocity[i].to_array());
        }
        if n == 0 {
            self.staging[7] = 1.0;
        }
        self.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.transforms,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&self.staging),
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
        if slice && sim.blast_count() > 0 {
            self.upload_slice(sim);
        }
    }

    fn upload_slice(&mut self, sim: &Simulation) {
        let field = sim.field(0);
        let g = *field.grid();
        let n = g.n.min(MAX_SLICE as usize);
        let mid = (g.n - 1) / 2;
        self.slice_data.clear();
        let mut max = 0.0f32;
        for k in 0..n {
            for i in 0..n {
                let v = field.speed()[g.index(i, mid, k)];
                max = max.max(v);
                self.slice_data.push(v);
            }
        }
        // A slowly decaying scale keeps the colours readable as the field weakens.
        self.slice_scale = 1.0 / max.max(1e-3).max(0.2 / self.slice_scale.max(1e-6));
        self.slice_n = n as u32;
        self.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.slice_texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&self.slice_data),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(n as u32 * 4),
                rows_per_image: Some(n as u32),
            },
            wgpu::Extent3d {
                width: n as u32,
                height: n as u32,
                depth_or_array_layers: 1,
            },
        );
    }

    fn ensure_targets(&mut self, width: u32, height: u32) {
        if self
            .targets
            .as_ref()
            .is_some_and(|t| t.width == width && t.height == height)
        {
            return;
        }
        let make = |label, format, samples| {
            self.device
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
        let depth = make("blastfield depth", DEPTH_FORMAT, self.sample_count);
        let msaa = (self.sample_count > 1)
            .then(|| make("blastfield msaa colour", self.format, self.sample_count));
        self.targets = Some(Targets {
            width,
            height,
            depth,
            msaa,
        });
    }

    /// Draws one frame into `target` (a view of a `width × height` texture of the renderer's
    /// format): ground, fragments, then the translucent overlays.
    pub fn render(
        &mut self,
        target: &wgpu::TextureView,
        width: u32,
        height: u32,
        sim: &Simulation,
        view: &View,
    ) {
        let (width, height) = (width.max(1), height.max(1));
        self.ensure_targets(width, height);
        let cam = &view.camera;
        let aspect = width as f32 / height as f32;
        let blast = if sim.blast_count() > 0 {
            sim.blast(0).point
        } else {
            Vec3::ZERO
        };
        let front_radius = if sim.blast_count() > 0 && sim.steps() > 0 {
            sim.front_radius(0)
        } else {
            0.0
        };
        let extent = if sim.blast_count() > 0 {
            sim.field(0).grid().half_extent()
        } else {
            1.0
        };
        let ground_y = sim.params().ground_height().unwrap_or(0.0);
        let light = Vec3::new(0.4, 0.9, 0.3).normalize();
        let g = GlobalsRaw {
            view_proj: cam.view_proj(aspect).to_cols_array_2d(),
            eye: cam.eye().extend(1.0).to_array(),
            light: light.extend(0.28).to_array(),
            blast: blast.extend(front_radius).to_array(),
            misc: [
                view.crack_width,
                self.has_texture as u32 as f32,
                ground_y,
                (cam.distance * 4.0).max(extent * 4.0),
            ],
            interior: [0.62, 0.58, 0.52, 1.0],
            ground: [cam.target.x, ground_y, cam.target.z, extent],
            slice: [
                self.slice_scale,
                0.75,
                self.slice_n as f32,
                if self.format.is_srgb() { 0.0 } else { 1.0 },
            ],
            background: view.background.extend(1.0).to_array(),
        };
        self.queue
            .write_buffer(&self.globals, 0, bytemuck::bytes_of(&g));

        let targets = self.targets.as_ref().expect("targets were just ensured");
        let (color_view, resolve) = match &targets.msaa {
            Some(m) => (m, Some(target)),
            None => (target, None),
        };
        let bg = view.background;
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("blastfield frame"),
            });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("blastfield main pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: color_view,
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
            pass.set_bind_group(0, &self.bind_group, &[]);
            if view.show_ground && sim.params().ground_enabled {
                pass.set_pipeline(&self.ground);
                pass.draw(0..6, 0..1);
            }
            if let (Some(vb), Some(ib)) = (&self.vertex_buffer, &self.index_buffer) {
                if self.index_count > 0 {
                    pass.set_pipeline(&self.mesh);
                    pass.set_vertex_buffer(0, vb.slice(..));
                    pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..self.index_count, 0, 0..1);
                }
            }
            if view.show_arrows && self.fragment_count > 0 {
                pass.set_pipeline(&self.arrows);
                pass.draw(0..2, 0..self.fragment_count.min(self.transform_capacity));
            }
            if view.show_slice && self.slice_n > 0 {
                pass.set_pipeline(&self.slice);
                pass.draw(0..6, 0..1);
            }
            if view.show_front && front_radius > 0.0 {
                pass.set_pipeline(&self.front);
                pass.draw(0..16 * 32 * 6, 0..1);
            }
        }
        self.queue.submit(Some(encoder.finish()));
    }

    /// The device.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }
}

fn buffer_init(
    device: &wgpu::Device,
    label: &str,
    data: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    // Buffers must not be empty.
    let fallback = [0u8; 4];
    let contents = if data.is_empty() { &fallback[..] } else { data };
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents,
        usage,
    })
}

fn transform_texture(device: &wgpu::Device, rows: u32) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("blastfield fragment transforms"),
        size: wgpu::Extent3d {
            width: TRANSFORM_TEX_WIDTH,
            height: rows.max(1),
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

fn rgba_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    width: u32,
    height: u32,
    rgba: &[u8],
) -> wgpu::Texture {
    let size = wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("blastfield base colour"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: &texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        rgba,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(width * 4),
            rows_per_image: Some(height),
        },
        size,
    );
    texture
}

fn make_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    globals: &wgpu::Buffer,
    transforms: &wgpu::Texture,
    base: &wgpu::Texture,
    sampler: &wgpu::Sampler,
    slice: &wgpu::Texture,
) -> wgpu::BindGroup {
    let view = |t: &wgpu::Texture| t.create_view(&Default::default());
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("blastfield globals"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&view(transforms)),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::TextureView(&view(base)),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: wgpu::BindingResource::TextureView(&view(slice)),
            },
        ],
    })
}

/// Chooses 4× MSAA when the adapter supports it for `format`, else 1.
pub fn sample_count_for(adapter: &wgpu::Adapter, format: wgpu::TextureFormat) -> u32 {
    let flags = adapter.get_texture_format_features(format).flags;
    let depth = adapter.get_texture_format_features(DEPTH_FORMAT).flags;
    if flags.sample_count_supported(4) && depth.sample_count_supported(4) {
        4
    } else {
        1
    }
}
