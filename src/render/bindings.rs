//! What the shaders read besides the vertices: the globals uniform, the fragment-transform
//! texture, the base-colour images (one layer of an array texture per textured material) and
//! their sampler, the field slice; and the bind group that ties them to the layout.

use super::uploads::GlobalsRaw;
use super::{MAX_SLICE, TRANSFORMS_PER_ROW};
use crate::gpu::transforms::TRANSFORM_TEX_WIDTH;

/// The bound resources.
pub(super) struct Bindings {
    pub globals: wgpu::Buffer,
    pub sampler: wgpu::Sampler,
    pub transforms: wgpu::Texture,
    /// Fragments the transform texture has room for (whole rows).
    pub transform_capacity: u32,
    /// The base-colour images, one layer each, all of one size (the layer count is at least
    /// [`array_layers`] of the images held).
    pub base_texture: wgpu::Texture,
    /// Per image layer of `base_texture`: whether it holds the model's image yet.
    pub layers_ready: Vec<bool>,
    pub slice_texture: wgpu::Texture,
    pub group: wgpu::BindGroup,
}

impl Bindings {
    /// Resources for one row of fragments, no base-colour image and an empty slice.
    pub fn new(device: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> Self {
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
        let base_texture = layer_texture(device, 1, 1, 0);
        let slice_texture = slice_texture(device);
        let group = bind_group(
            device,
            layout,
            [&transforms, &base_texture, &slice_texture],
            &globals,
            &sampler,
        );
        Self {
            globals,
            sampler,
            transforms,
            transform_capacity: TRANSFORMS_PER_ROW,
            base_texture,
            layers_ready: Vec::new(),
            slice_texture,
            group,
        }
    }

    /// Makes room for `fragments` transforms (whole rows); true when the texture changed.
    pub fn reserve(&mut self, device: &wgpu::Device, fragments: u32) -> bool {
        let needed = fragments.max(1);
        if needed <= self.transform_capacity {
            return false;
        }
        let rows = needed.div_ceil(TRANSFORMS_PER_ROW);
        self.transforms = transform_texture(device, rows);
        self.transform_capacity = rows * TRANSFORMS_PER_ROW;
        true
    }

    /// Whether any layer holds an image.
    pub fn has_texture(&self) -> bool {
        self.layers_ready.contains(&true)
    }

    /// Writes `rgba` (`width × height` RGBA8) into layer `layer` of `layers`; the texture is
    /// made again, every layer empty, when its size or layer count differs. True when the
    /// texture was made again (the bind group must follow).
    pub fn set_layer(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        (layers, layer): (u32, u32),
        (width, height): (u32, u32),
        rgba: &[u8],
    ) -> bool {
        let size = self.base_texture.size();
        let remade = size.width != width
            || size.height != height
            || self.layers_ready.len() != layers as usize;
        if remade {
            self.base_texture = layer_texture(device, width, height, layers);
            self.layers_ready = vec![false; layers as usize];
        }
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.base_texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: layer,
                },
                aspect: wgpu::TextureAspect::All,
            },
            rgba,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(width * 4),
                rows_per_image: Some(height),
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        self.layers_ready[layer as usize] = true;
        remade
    }

    /// Drops every base-colour image.
    pub fn clear_layers(&mut self, device: &wgpu::Device) {
        self.base_texture = layer_texture(device, 1, 1, 0);
        self.layers_ready.clear();
    }

    /// Rebuilds the bind group after a texture changed.
    pub fn rebind(&mut self, device: &wgpu::Device, layout: &wgpu::BindGroupLayout) {
        self.group = bind_group(
            device,
            layout,
            [&self.transforms, &self.base_texture, &self.slice_texture],
            &self.globals,
            &self.sampler,
        );
    }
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

fn slice_texture(device: &wgpu::Device) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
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
    })
}

/// Layers an array texture for `images` images gets: at least two, and never a multiple of
/// six, because the GL back end makes a one-layer texture a `TEXTURE_2D` and a square one
/// with 6·k layers a cube map, neither of which binds as the shader's `texture_2d_array`.
pub(super) fn array_layers(images: u32) -> u32 {
    let n = images.max(2);
    if n.is_multiple_of(6) {
        n + 1
    } else {
        n
    }
}

/// An sRGB array texture for `images` base-colour images of `width × height`.
fn layer_texture(device: &wgpu::Device, width: u32, height: u32, images: u32) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("blastfield base colours"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: array_layers(images),
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

/// Bindings 0–4: globals, transforms, base colour, sampler, slice.
fn bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    [transforms, base, slice]: [&wgpu::Texture; 3],
    globals: &wgpu::Buffer,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    let view = |t: &wgpu::Texture| t.create_view(&Default::default());
    let layers = base.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    });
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
                resource: wgpu::BindingResource::TextureView(&layers),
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
