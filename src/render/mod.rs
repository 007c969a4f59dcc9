//! The wgpu renderer: every fragment in one static vertex buffer and one draw, with per-frame
//! uploads of only the fragment transforms (a float texture, which WebGL2 can read too).
//!
//! Runs on WebGPU, on WebGL2 (wgpu's downlevel path: no storage buffers, no compute) and
//! natively (offscreen, e.g. lavapipe in tests). Shaders live in `shaders/`.

//!
//! By concern: [`pipelines`] (shader module, layout, one pipeline per thing drawn),
//! [`bindings`] (the uniform, textures and sampler bound to it), [`uploads`] (what changes every
//! frame: the fragment transforms as [`FragmentRaw`] blocks, the field slice, the globals) and
//! [`frame`] (targets and the pass: ground, fragments, overlays).

mod bindings;
mod frame;
pub mod offscreen;
pub mod particles;
mod pipelines;
pub mod uploads;
mod vertices;

pub use crate::camera::OrbitCamera;
use crate::fracture::Fractured;
use crate::model::Aabb;
use crate::sim::Simulation;
pub use crate::view::View;

#[cfg(not(target_arch = "wasm32"))]
pub mod figure;
pub use crate::gpu::transforms::{
    FragmentRaw, TEXELS_PER_FRAGMENT, TRANSFORMS_PER_ROW, TRANSFORM_TEX_WIDTH,
};
pub use offscreen::{Offscreen, OFFSCREEN_FORMAT};

use bindings::Bindings;
use frame::{Geometry, Pass, Targets};
use pipelines::Pipelines;
use uploads::{FrameInputs, GlobalsRaw, Slice};
use vertices::vertex;
pub use vertices::{VertexRaw, MAX_TEXTURE_LAYERS};

/// Largest field slice the renderer keeps (the largest grid allowed, 257 nodes).
const MAX_SLICE: u32 = 257;
/// Depth format of the main pass.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// A model being uploaded a slice at a time ([`Renderer::begin_model`]).
struct Upload {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    layers: Vec<Option<u32>>,
    next_vertex: usize,
    next_index: usize,
    /// The bounds of the vertices written so far.
    bounds: Option<Aabb>,
}

/// The model as uploaded.
struct Model {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    fragment_count: u32,
}

/// The renderer. Owns its pipelines and buffers; the device and queue are shared handles.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    format: wgpu::TextureFormat,
    sample_count: u32,
    pipelines: Pipelines,
    bindings: Bindings,
    model: Option<Model>,
    /// The model being uploaded, while [`Renderer::continue_model`] has more to write.
    upload: Option<Upload>,
    staging: Vec<FragmentRaw>,
    slice: Slice,
    targets: Option<Targets>,
    /// What the frame [`Renderer::prepare`] found new is made of, until it is drawn.
    prepared: Option<FrameKey>,
    /// What the last frame drawn after [`Renderer::prepare`] was made of (with the transforms
    /// and the slice it uploaded, kept in `drawn_transforms` / `drawn_slice`); `None` after
    /// anything else that changes the picture (a model, a texture, [`Renderer::update`]).
    drawn: Option<FrameKey>,
    drawn_transforms: Vec<FragmentRaw>,
    drawn_slice: Vec<f32>,
    /// The steps of the frame prepared by [`Renderer::prepare_gpu_moved`]; `None` when the
    /// transforms are `sim`'s.
    gpu_steps: Option<u64>,
    /// The rest pose's bounds, for [`Renderer::prepare`]: once the front is past all of it,
    /// how much farther it is changes nothing drawn unless the shell is shown.
    rest_bounds: Option<Aabb>,
    /// The smoke and dust drawn ([`Renderer::update_particles`]).
    particles: particles::ParticleBuffer,
    /// The GPU solver's smoke and dust, drawn instead while it has them.
    gpu_particles: Option<(wgpu::Buffer, u32)>,
}

/// Fragments moved by the GPU solver, for [`Renderer::prepare_gpu_moved`].
pub struct GpuMoved<'a> {
    /// Their transforms, a [`FragmentRaw`] each in rows of [`TRANSFORMS_PER_ROW`].
    pub transforms: &'a wgpu::Buffer,
    /// How many.
    pub count: u32,
    /// The steps they have taken.
    pub steps: u64,
    /// Whether they moved since the last frame.
    pub moved: bool,
}

/// Everything a frame's picture depends on besides the uploaded model and texture, the
/// transforms and the slice (whose node count is in the globals).
#[derive(Clone, Copy, PartialEq)]
struct FrameKey {
    globals: GlobalsRaw,
    view: View,
    size: (u32, u32),
    ground: bool,
}

impl Renderer {
    /// Creates the pipelines for colour `format` with `sample_count` samples (1 or 4).
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let pipelines = Pipelines::new(device, format, sample_count);
        let bindings = Bindings::new(device, &pipelines.layout);
        Self {
            device: device.clone(),
            queue: queue.clone(),
            format,
            sample_count,
            pipelines,
            bindings,
            model: None,
            upload: None,
            staging: Vec::new(),
            slice: Slice::default(),
            targets: None,
            prepared: None,
            drawn: None,
            drawn_transforms: Vec::new(),
            gpu_steps: None,
            drawn_slice: Vec::new(),
            rest_bounds: None,
            particles: particles::ParticleBuffer::new(),
            gpu_particles: None,
        }
    }

    /// Colour format the pipelines were built for.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Uploads a fractured model: one vertex buffer, one index buffer, and room for its
    /// fragments' transforms. Replaces the previous model. `material_layers[m]` is the
    /// base-colour layer ([`Renderer::set_texture_layer`]) of material `m`, if it has one;
    /// materials whose layer holds no image yet are drawn with their base colour.
    pub fn set_model(&mut self, model: &Fractured, material_layers: &[Option<u32>]) {
        self.begin_model(model, material_layers);
        self.continue_model(model, &mut || true);
    }

    /// [`Renderer::set_model`] in steps, so that a large model's upload can be spread over
    /// frames: this drops the old model and makes the new buffers; [`Renderer::continue_model`]
    /// (with the same `model`) fills them. Nothing of the model is drawn until it is done.
    pub fn begin_model(&mut self, model: &Fractured, material_layers: &[Option<u32>]) {
        self.drawn = None;
        self.rest_bounds = None;
        let ready = &self.bindings.layers_ready;
        let layers: Vec<Option<u32>> = material_layers
            .iter()
            .map(|l| l.filter(|&l| ready.get(l as usize) == Some(&true)))
            .collect();
        // The old buffers go before the new ones are made.
        self.model = None;
        self.upload = None;
        let buffer = |label, bytes: usize, usage| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes.max(4) as u64,
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let vertex_bytes = model.render.positions.len() * std::mem::size_of::<VertexRaw>();
        self.upload = Some(Upload {
            vertices: buffer(
                "blastfield fragment vertices",
                vertex_bytes,
                wgpu::BufferUsages::VERTEX,
            ),
            indices: buffer(
                "blastfield fragment indices",
                model.render.indices.len() * 4,
                wgpu::BufferUsages::INDEX,
            ),
            layers,
            next_vertex: 0,
            next_index: 0,
            bounds: None,
        });
    }

    /// Whether a model upload begun by [`Renderer::begin_model`] has more to write.
    pub fn uploading(&self) -> bool {
        self.upload.is_some()
    }

    /// Writes the next slices of the model [`Renderer::begin_model`] began, one slice and
    /// then as many more as `more()` allows, and returns whether the model is complete (then
    /// it is drawn from the next frame on). The vertices are converted a slice at a time: a
    /// million-triangle cut has 1.5 M vertices (87 MB), which a whole converted copy would
    /// double in the wasm heap for good.
    pub fn continue_model(&mut self, model: &Fractured, more: &mut dyn FnMut() -> bool) -> bool {
        let done = self.write_model(model, more);
        if done {
            self.finish_model(model);
        }
        done
    }

    fn write_model(&mut self, model: &Fractured, more: &mut dyn FnMut() -> bool) -> bool {
        const VERTICES: usize = 1 << 15;
        const INDICES: usize = 1 << 18;
        let Some(up) = self.upload.as_mut() else {
            return true;
        };
        let (n, indices) = (model.render.positions.len(), &model.render.indices);
        let size = std::mem::size_of::<VertexRaw>();
        let mut first = true;
        let mut go_on = || std::mem::take(&mut first) || more();
        let mut chunk = Vec::new();
        let mut copies = Copies::new(&self.device);
        while up.next_vertex < n {
            if !go_on() {
                copies.submit(&self.queue);
                return false;
            }
            let (start, end) = (up.next_vertex, (up.next_vertex + VERTICES).min(n));
            chunk.clear();
            chunk.extend((start..end).map(|i| vertex(model, &up.layers, i)));
            copies.add(&up.vertices, start * size, bytemuck::cast_slice(&chunk));
            up.next_vertex = end;
            let part = Aabb::of_points(&model.render.positions[start..end]);
            up.bounds = match (up.bounds, part) {
                (Some(a), Some(b)) => Some(Aabb {
                    min: a.min.min(b.min),
                    max: a.max.max(b.max),
                }),
                (a, b) => a.or(b),
            };
        }
        while up.next_index < indices.len() {
            if !go_on() {
                copies.submit(&self.queue);
                return false;
            }
            let (start, end) = (up.next_index, (up.next_index + INDICES).min(indices.len()));
            copies.add(
                &up.indices,
                start * 4,
                bytemuck::cast_slice(&indices[start..end]),
            );
            up.next_index = end;
        }
        copies.submit(&self.queue);
        true
    }

    fn finish_model(&mut self, model: &Fractured) {
        let Some(up) = self.upload.take() else {
            return;
        };
        self.rest_bounds = up.bounds;
        self.model = Some(Model {
            vertices: up.vertices,
            indices: up.indices,
            index_count: model.render.indices.len() as u32,
            fragment_count: model.fragments.len() as u32,
        });
        self.drawn = None;
        if self
            .bindings
            .reserve(&self.device, model.fragments.len() as u32)
        {
            self.bindings.rebind(&self.device, &self.pipelines.layout);
        }
    }

    /// Sets base-colour image `layer` of `layers` from decoded RGBA8 pixels (sRGB-encoded,
    /// as in glTF). Every layer has one size, `width × height`: a call with another size or
    /// layer count starts the set again, every other layer empty. [`Renderer::set_model`]
    /// then draws the materials of the layers set. Returns false (and keeps what it had)
    /// when the size is zero or too large for the device, the layer is out of range
    /// (at most [`MAX_TEXTURE_LAYERS`]), or the data has the wrong length.
    pub fn set_texture_layer(
        &mut self,
        (layers, layer): (u32, u32),
        (width, height): (u32, u32),
        rgba: &[u8],
    ) -> bool {
        let limits = self.device.limits();
        let max = limits.max_texture_dimension_2d;
        let max_layers = MAX_TEXTURE_LAYERS.min(limits.max_texture_array_layers);
        if width == 0
            || height == 0
            || width > max
            || height > max
            || layer >= layers
            || bindings::array_layers(layers) > max_layers.max(2)
            || rgba.len() as u64 != u64::from(width) * u64::from(height) * 4
        {
            return false;
        }
        self.drawn = None;
        let remade = self.bindings.set_layer(
            &self.device,
            &self.queue,
            (layers, layer),
            (width, height),
            rgba,
        );
        // Writing a layer of the texture already bound needs no new bind group.
        if remade {
            self.bindings.rebind(&self.device, &self.pipelines.layout);
        }
        true
    }

    /// Drops every base-colour image.
    pub fn clear_base_texture(&mut self) {
        self.drawn = None;
        self.bindings.clear_layers(&self.device);
        self.bindings.rebind(&self.device, &self.pipelines.layout);
    }

    /// Uploads the fragments' current transforms ([`FragmentRaw`] each) and, when `slice` is
    /// set, the speed on the horizontal plane through blast 0.
    pub fn update(&mut self, sim: &Simulation, slice: bool) {
        self.gpu_steps = None;
        self.drawn = None;
        self.prepared = None;
        uploads::fill_transforms(&mut self.staging, self.bindings.transform_capacity, sim);
        uploads::write_transforms(&self.queue, &self.bindings.transforms, &self.staging);
        if slice && sim.blast_count() > 0 {
            self.slice.fill(sim);
            self.slice.write(&self.queue, &self.bindings.slice_texture);
        }
    }

    /// [`Renderer::update`] for a frame of `sim` seen through `view` at `size`, when that frame
    /// would differ from the last one drawn after a `prepare`: returns false, and uploads
    /// nothing, when it would not — the canvas already shows it, so [`Renderer::render`] can
    /// be skipped and a paused, settled or untouched view costs no GPU time.
    pub fn prepare(&mut self, sim: &Simulation, view: &View, size: (u32, u32)) -> bool {
        self.gpu_steps = None;
        uploads::fill_transforms(&mut self.staging, self.bindings.transform_capacity, sim);
        let slice = view.show_slice && sim.blast_count() > 0;
        if slice {
            self.slice.fill(sim);
        }
        let key = self.key(sim, view, size);
        let same = self.drawn == Some(key)
            && self.drawn_transforms == self.staging
            && (!slice || self.drawn_slice == self.slice.data());
        if same {
            return false;
        }
        uploads::write_transforms(&self.queue, &self.bindings.transforms, &self.staging);
        if slice {
            self.slice.write(&self.queue, &self.bindings.slice_texture);
        }
        self.prepared = Some(key);
        true
    }

    /// [`Renderer::prepare`] for a frame whose fragments the GPU solver has moved: their
    /// transforms are copied from `moved.transforms` (`crate::compute::GpuSimulation`'s, in
    /// the transform texture's layout) on the GPU, and the front is drawn after `moved.steps`
    /// steps. The field slice, if shown, is `sim`'s (its last checkpoint). Returns false, and
    /// copies nothing, when nothing has changed since the last frame drawn.
    pub fn prepare_gpu_moved(
        &mut self,
        sim: &Simulation,
        view: &View,
        size: (u32, u32),
        moved: &GpuMoved<'_>,
    ) -> bool {
        self.gpu_steps = Some(moved.steps);
        // The next CPU frame finds its transforms new.
        self.staging.clear();
        let slice = view.show_slice && sim.blast_count() > 0;
        if slice {
            self.slice.fill(sim);
        }
        let key = self.key(sim, view, size);
        let same = !moved.moved
            && self.drawn == Some(key)
            && self.drawn_transforms.is_empty()
            && (!slice || self.drawn_slice == self.slice.data());
        if same {
            return false;
        }
        uploads::copy_transforms(
            &self.device,
            &self.queue,
            &self.bindings.transforms,
            moved.transforms,
            moved.count.min(self.bindings.transform_capacity),
        );
        if slice {
            self.slice.write(&self.queue, &self.bindings.slice_texture);
        }
        self.prepared = Some(key);
        true
    }

    fn key(&self, sim: &Simulation, view: &View, size: (u32, u32)) -> FrameKey {
        let size = (size.0.max(1), size.1.max(1));
        let mut globals = GlobalsRaw::new(sim, view, &self.inputs(size));
        // The front radius shows as crack lines where it has passed, and as the shell if shown:
        // with the shell hidden, radii beyond the farthest point of the model look the same (a
        // settled blast then draws nothing while its clock runs on).
        if let Some(b) = self.rest_bounds.filter(|_| !view.show_front) {
            let centre = glam::Vec3::from_slice(&globals.blast[..3]);
            let reach = (centre - b.min).abs().max((centre - b.max).abs()).length() * 1.001;
            globals.blast[3] = globals.blast[3].min(reach);
        }
        FrameKey {
            globals,
            view: *view,
            size,
            ground: sim.params().ground_enabled,
        }
    }

    fn inputs(&self, size: (u32, u32)) -> FrameInputs {
        FrameInputs {
            steps: self.gpu_steps,
            aspect: size.0 as f32 / size.1 as f32,
            has_texture: self.bindings.has_texture(),
            slice: (self.slice.scale, self.slice.n),
            srgb_target: self.format.is_srgb(),
        }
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
        let size = (width.max(1), height.max(1));
        if !self.targets.as_ref().is_some_and(|t| t.fits(size)) {
            let targets = Targets::new(&self.device, size, self.format, self.sample_count);
            self.targets = Some(targets);
        }
        let globals = GlobalsRaw::new(sim, view, &self.inputs(size));
        self.queue
            .write_buffer(&self.bindings.globals, 0, bytemuck::bytes_of(&globals));
        let pass = Pass {
            pipelines: &self.pipelines,
            bind_group: &self.bindings.group,
            geometry: self.model.as_ref().map(|m| Geometry {
                vertices: &m.vertices,
                indices: &m.indices,
                index_count: m.index_count,
                arrows: m.fragment_count.min(self.bindings.transform_capacity),
            }),
            slice_nodes: self.slice.n,
            front_radius: uploads::front_of(sim, self.gpu_steps).1,
            fireballs: globals.effects[2] as u32,
            particles: match &self.gpu_particles {
                Some((b, n)) => Some((b, *n)),
                None => self
                    .particles
                    .buffer
                    .as_ref()
                    .map(|b| (b, self.particles.count)),
            },
        };
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("blastfield frame"),
            });
        if let Some(targets) = &self.targets {
            pass.record(&mut encoder, targets, target, sim, view);
        }
        self.queue.submit(Some(encoder.finish()));
        if let Some(key) = self.prepared.take() {
            self.drawn = Some(key);
            // The next prepare refills `staging`: keep these without a copy.
            std::mem::swap(&mut self.drawn_transforms, &mut self.staging);
            self.drawn_slice.clear();
            self.drawn_slice.extend_from_slice(self.slice.data());
        }
    }

    /// Uploads the smoke and dust to draw with the next frames ([`Smoke::rows`], stepped
    /// beside the simulation wherever it steps: natively, or in the step worker).
    ///
    /// [`Smoke::rows`]: crate::sim::smoke::Smoke::rows
    pub fn update_particles(&mut self, rows: &[crate::sim::smoke::ParticleRow]) {
        self.drawn = None;
        let rows = particles::ParticleRaw::cast(rows);
        self.particles.write(&self.device, &self.queue, rows);
    }

    /// Draws the GPU solver's smoke and dust (`compute::particles`: a billboard per slot, as
    /// `VERTEX`) instead of those uploaded, while `buffer` is `Some`.
    pub fn use_gpu_particles(&mut self, buffer: Option<(&wgpu::Buffer, u32)>) {
        self.gpu_particles = buffer.map(|(b, n)| (b.clone(), n));
    }

    /// Forgets the last frame drawn: the next [`Renderer::prepare`] finds its frame new (after
    /// the surface was reconfigured, which clears it).
    pub fn forget_drawn(&mut self) {
        self.drawn = None;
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

/// Slices of a model upload, each through a small staging buffer mapped at creation and
/// copied on the GPU: in a browser such a mapping is memory shared with the GPU process,
/// whereas a queue write of a slice waited on that process (100 ms frames on SwiftShader) and
/// a whole buffer mapped at creation took as long to allocate.
struct Copies<'a> {
    device: &'a wgpu::Device,
    encoder: Option<wgpu::CommandEncoder>,
}

impl<'a> Copies<'a> {
    fn new(device: &'a wgpu::Device) -> Self {
        Self {
            device,
            encoder: None,
        }
    }

    /// Copies `bytes` (whole 4-byte words) to byte `at` of `dest`.
    fn add(&mut self, dest: &wgpu::Buffer, at: usize, bytes: &[u8]) {
        if bytes.is_empty() {
            return;
        }
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("blastfield upload slice"),
            size: bytes.len() as u64,
            usage: wgpu::BufferUsages::MAP_WRITE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: true,
        });
        if let Ok(mut view) = staging.get_mapped_range_mut(..) {
            view.copy_from_slice(bytes);
        }
        staging.unmap();
        let device = self.device;
        self.encoder
            .get_or_insert_with(|| device.create_command_encoder(&Default::default()))
            .copy_buffer_to_buffer(&staging, 0, dest, at as u64, bytes.len() as u64);
    }

    fn submit(self, queue: &wgpu::Queue) {
        if let Some(e) = self.encoder {
            queue.submit(Some(e.finish()));
        }
    }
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
