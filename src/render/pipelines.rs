//! The render pipelines: one shader module (`shaders/mesh.wgsl`), one bind-group layout, and
//! a pipeline per thing drawn (fragments, ground, fireballs, smoke and dust, wave front, field
//! slice, velocity lines).
//!
//! The overlays' pipelines (the wave front's, the field slice's, the velocity lines') are
//! built the first time one is drawn: a view shows none of them by default, and on WebGL2 each
//! pipeline is a GLSL program translated, compiled and linked while the GPU context is made
//! (the five of 2026-12-20 took 110–190 ms of a 190–290 ms context in headless Chromium). The
//! fireballs' and the smoke's are built with the view: every blast draws them (see
//! `Pipelines::fireball`).

use std::sync::OnceLock;

use super::{VertexRaw, DEPTH_FORMAT};
use crate::gpu::shader::Shader;

/// The bind-group layout and the pipelines built on it.
pub(super) struct Pipelines {
    pub layout: wgpu::BindGroupLayout,
    pub mesh: wgpu::RenderPipeline,
    pub ground: wgpu::RenderPipeline,
    front: OnceLock<wgpu::RenderPipeline>,
    fireball: wgpu::RenderPipeline,
    particles: wgpu::RenderPipeline,
    slice: OnceLock<wgpu::RenderPipeline>,
    arrows: OnceLock<wgpu::RenderPipeline>,
    common: Common,
}

/// The smoke and dust billboards' pipeline: one instance per particle.
fn particles(common: &Common) -> wgpu::RenderPipeline {
    let attributes = super::particles::ParticleRaw::ATTRIBUTES;
    let layout = wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<super::particles::ParticleRaw>() as u64,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &attributes,
    };
    common.build(&Stage {
        buffers: &[Some(layout)],
        ..stage("blastfield particles", "vs_particle", "fs_particle", true)
    })
}

/// One pipeline's shader entry points and fixed-function state.
struct Stage<'a> {
    label: &'a str,
    topology: wgpu::PrimitiveTopology,
    vs: &'a str,
    fs: &'a str,
    buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    /// Premultiplied-alpha blending (translucent overlays) instead of opaque.
    translucent: bool,
}

/// What every pipeline shares.
struct Common {
    device: wgpu::Device,
    shader: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    samples: u32,
}

impl Pipelines {
    /// The pipelines for colour `format` with `samples` samples per pixel.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, samples: u32) -> Self {
        let layout = bind_group_layout(device);
        let common = Common {
            device: device.clone(),
            shader: Shader::Mesh.module(device, "blastfield mesh.wgsl"),
            layout: device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("blastfield pipeline layout"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            }),
            format,
            samples,
        };
        let vertex_attributes = VertexRaw::ATTRIBUTES;
        let vertex_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<VertexRaw>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &vertex_attributes,
        };
        Self {
            mesh: common.build(&Stage {
                buffers: &[Some(vertex_layout)],
                ..stage("blastfield fragments", "vs_main", "fs_main", false)
            }),
            ground: common.build(&stage("blastfield ground", "vs_ground", "fs_ground", false)),
            front: OnceLock::new(),
            fireball: common.build(&stage(
                "blastfield fireball",
                "vs_fireball",
                "fs_fireball",
                true,
            )),
            particles: particles(&common),
            slice: OnceLock::new(),
            arrows: OnceLock::new(),
            common,
            layout,
        }
    }

    /// The translucent wave front (built on first use).
    pub fn front(&self) -> &wgpu::RenderPipeline {
        self.front.get_or_init(|| {
            self.common.build(&stage(
                "blastfield wave front",
                "vs_front",
                "fs_front",
                true,
            ))
        })
    }

    /// The blasts' fireballs: built with the view, as every blast draws them (built at the
    /// detonation, its GLSL program's compile waited for the GPU process to finish the frames
    /// queued: 50 ms in the e2e page, 2.2 s on the demo's 335 000-triangle teapot in
    /// SwiftShader).
    pub fn fireball(&self) -> &wgpu::RenderPipeline {
        &self.fireball
    }

    /// The smoke and dust billboards, one instance per particle: built with the view, as the
    /// fireballs' (built at their first frame, the GLSL compile held the demo page's thread
    /// for 2.3 s in SwiftShader).
    pub fn particles(&self) -> &wgpu::RenderPipeline {
        &self.particles
    }

    /// The translucent field slice (built on first use).
    pub fn slice(&self) -> &wgpu::RenderPipeline {
        self.slice.get_or_init(|| {
            self.common.build(&stage(
                "blastfield field slice",
                "vs_slice",
                "fs_slice",
                true,
            ))
        })
    }

    /// The velocity lines (built on first use).
    pub fn arrows(&self) -> &wgpu::RenderPipeline {
        self.arrows.get_or_init(|| {
            self.common.build(&Stage {
                topology: wgpu::PrimitiveTopology::LineList,
                ..stage("blastfield velocity arrows", "vs_arrow", "fs_arrow", false)
            })
        })
    }
}

/// A triangle-list stage without vertex buffers.
fn stage<'a>(label: &'a str, vs: &'a str, fs: &'a str, translucent: bool) -> Stage<'a> {
    Stage {
        label,
        topology: wgpu::PrimitiveTopology::TriangleList,
        vs,
        fs,
        buffers: &[],
        translucent,
    }
}

impl Common {
    fn build(&self, stage: &Stage<'_>) -> wgpu::RenderPipeline {
        let blend = stage
            .translucent
            .then_some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING);
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(stage.label),
                layout: Some(&self.layout),
                vertex: wgpu::VertexState {
                    module: &self.shader,
                    entry_point: Some(stage.vs),
                    compilation_options: Default::default(),
                    buffers: stage.buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: stage.topology,
                    cull_mode: None,
                    ..Default::default()
                },
                // Translucent overlays test depth but do not write it.
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(!stage.translucent),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: self.samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &self.shader,
                    entry_point: Some(stage.fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: self.format,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }
}

/// Group 0 of `shaders/mesh.wgsl`: 0 the globals, 1 the fragment transforms, 2 the base
/// colours (one layer per image), 3 their sampler, 4 the field slice.
fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let texture = |binding, filterable, view_dimension| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension,
            multisampled: false,
        },
        count: None,
    };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
            texture(1, false, wgpu::TextureViewDimension::D2),
            texture(2, true, wgpu::TextureViewDimension::D2Array),
            wgpu::BindGroupLayoutEntry {
                binding: 3,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
            texture(4, false, wgpu::TextureViewDimension::D2),
        ],
    })
}
