//! What the shaders read besides the vertices: the globals uniform, the fragment-transform
//! texture, the base-colour texture and its sampler, the field slice; and the bind group that
//! ties them to the layout.

use super::uploads::{GlobalsRaw, TRANSFORM_TEX_WIDTH};
use super::{MAX_SLICE, TRANSFORMS_PER_ROW};

/// The bound resources.
pub(super) struct Bindings {
    pub globals: wgpu::Buffer,
    pub sampler: wgpu::Sampler,
    pub transforms: wgpu::Texture,
    /// Fragments the transform texture has room for (whole rows).
    pub transform_capacity: u32,
    pub base_texture: wgpu::Texture,
    /// Whether `base_texture` is a model's image (else one white texel).
    pub has_texture: bool,
    pub slice_texture: wgpu::Texture,
    pub group: wgpu::BindGroup,
}

impl Bindings {
    /// Resources for one row of fragments, a white base texture and an empty slice.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, layout: &wgpu::BindGroupLayout) -> Self {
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
            has_texture: false,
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

    /// Replaces the base-colour texture (`None`: one white texel).
    pub fn set_base(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        image: Option<(u32, u32, &[u8])>,
    ) {
        let (w, h, rgba) = image.unwrap_or((1, 1, &[255; 4]));
        self.base_texture = rgba_texture(device, queue, w, h, rgba);
        self.has_texture = image.is_some();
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

/// Bindings 0–4: globals, transforms, base colour, sampler, slice.
fn bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    [transforms, base, slice]: [&wgpu::Texture; 3],
    globals: &wgpu::Buffer,
    sampler: &wgpu::Sampler,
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
