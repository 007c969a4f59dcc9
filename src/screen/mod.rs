//! A session on a screen: a wgpu surface with its device, renderer and GPU solver, drawn a
//! frame at a time ([`Screen`]), and the view that holds a session and, while it has one, a
//! screen ([`Viewer`]). Nothing here knows the platform: the browser (`src/web`) makes the
//! surface from a canvas and hands in the clock, a spawner and a console ([`Platform`]).

mod viewer;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::compute::{GpuSolver, Spawn, Stepped};
use crate::gpu::device::{DeviceError, Opened, Wanted};
use crate::render::{self, GpuMoved, Renderer};
use crate::session::{Revision, Session, Solver};

pub use viewer::{Viewer, ViewerStats};

/// Milliseconds of a frame a model upload may take (a million-triangle cut is about 100 MB:
/// written whole, it held the page's thread for a third of a second).
const UPLOAD_MS: f64 = 12.0;

/// Slices (about 2 MB each) a model upload may write per frame, however fast they go.
const UPLOAD_SLICES: u32 = 8;

/// What a screen takes from its platform.
#[derive(Clone)]
pub struct Platform {
    /// Milliseconds from some fixed origin (the page's `performance.now()`).
    pub now: fn() -> f64,
    /// Runs a future to its end (the GPU solver's read-backs).
    pub spawn: Spawn,
    /// Tells the developer something went wrong that the view worked around.
    pub warn: fn(&str),
}

/// Why a screen could not be opened or drawn.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ScreenError {
    /// No adapter fits the surface (wgpu's words).
    NoAdapter(String),
    /// The adapter refused a device (wgpu's words).
    Device(String),
    /// The surface offers no colour format.
    NoFormat,
    /// The surface could not provide a frame (a GPU validation error).
    Frame,
}

impl std::fmt::Display for ScreenError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NoAdapter(e) => write!(f, "no GPU adapter ({e})"),
            Self::Device(e) => write!(f, "the GPU refused a device: {e}"),
            Self::NoFormat => f.write_str("the canvas offers no colour format"),
            Self::Frame => {
                f.write_str("the canvas could not provide a frame (GPU validation error)")
            }
        }
    }
}

impl std::error::Error for ScreenError {}

/// A surface, its device and renderer, and the GPU solver.
pub struct Screen {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    device: wgpu::Device,
    /// The renderer.
    pub renderer: Renderer,
    /// `"webgpu"`, `"webgl"`, or wgpu's name of a native back end.
    pub backend: String,
    /// The adapter's name and driver.
    pub adapter: String,
    platform: Platform,
    max_dim: u32,
    lost: Arc<AtomicBool>,
    /// What the renderer holds of the session.
    uploaded: Option<Revision>,
    /// A base-colour layer arrived since the mesh was uploaded: the next frame uploads it
    /// again, so that the layer's materials sample it (once for all layers handed over).
    layers_changed: bool,
    /// Frames drawn (not counting those skipped because nothing changed).
    pub frames_drawn: u64,
    /// The GPU has not yet done the upload work last submitted (the new model's buffers, a
    /// frame's slices): no more is written until it has. Writing on regardless queues work
    /// faster than the GPU process takes it, and the page's thread then waits for it: on
    /// WebGL (SwiftShader) making a million-triangle model's buffers held the next frame
    /// that wrote slices for half a second.
    upload_pending: Arc<AtomicBool>,
    /// The model being uploaded goes in whole in one frame, as on a canvas that shows
    /// nothing yet: the first model, or the first cut of a model shown whole
    /// (`Session::open_whole`), which the page had on screen for a moment only.
    at_once: bool,
    /// What the renderer holds is a model shown whole.
    holds_whole: bool,
    /// The GPU solver's copy of the simulation, while the session uses it.
    compute: GpuSolver,
    /// The revision of the session's smoke and dust the renderer holds.
    particles_uploaded: Option<u64>,
    /// Record the flash, fireballs, smoke and dust when the view shows them (true); false
    /// draws every frame as a build without them would, whatever the view shows (for tests
    /// that check that nothing of them is drawn while they are hidden).
    pub record_effects: bool,
}

impl Screen {
    /// Opens `surface` (made from `instance`, `size` device pixels) with a device and a
    /// renderer.
    ///
    /// # Errors
    /// No adapter, no device, or a surface that offers no colour format.
    pub async fn open(
        instance: &wgpu::Instance,
        surface: wgpu::Surface<'static>,
        size: (u32, u32),
        platform: Platform,
    ) -> Result<Self, ScreenError> {
        let wanted = Wanted {
            surface: Some(&surface),
            ..Wanted::default()
        };
        // WebGPU's defaults (every WebGPU adapter has them) hold the GPU solver's compute
        // passes; WebGL2 has no compute and gets its own.
        let Opened {
            adapter,
            device,
            queue,
            info,
            limits,
        } = crate::gpu::device::open(instance, wanted)
            .await
            .map_err(|e| match e {
                DeviceError::NoAdapter(e) => ScreenError::NoAdapter(e),
                DeviceError::Refused(e) => ScreenError::Device(e),
            })?;
        let max_dim = limits.max_texture_dimension_2d;
        let lost = Arc::new(AtomicBool::new(false));
        let flag = lost.clone();
        device.set_device_lost_callback(move |_reason, _msg| flag.store(true, Ordering::Relaxed));
        let config = surface_config(&surface.get_capabilities(&adapter), size, max_dim)?;
        surface.configure(&device, &config);
        let samples = render::sample_count_for(&adapter, config.format);
        Ok(Self {
            renderer: Renderer::new(&device, &queue, config.format, samples),
            surface,
            config,
            device,
            backend: match info.backend {
                wgpu::Backend::BrowserWebGpu => "webgpu".into(),
                wgpu::Backend::Gl => "webgl".into(),
                other => other.to_str().into(),
            },
            adapter: format!("{} {}", info.name, info.driver).trim().to_owned(),
            max_dim,
            lost,
            uploaded: None,
            layers_changed: false,
            frames_drawn: 0,
            upload_pending: Arc::new(AtomicBool::new(false)),
            particles_uploaded: None,
            record_effects: true,
            at_once: true,
            holds_whole: false,
            compute: GpuSolver::new(platform.spawn.clone()),
            platform,
        })
    }

    /// Resizes the drawing buffer to `width × height` device pixels, clamped to the device's
    /// largest texture; returns the size used.
    pub fn resize(&mut self, width: u32, height: u32) -> (u32, u32) {
        let (w, h) = (width.clamp(1, self.max_dim), height.clamp(1, self.max_dim));
        if (w, h) != (self.config.width, self.config.height) {
            self.config.width = w;
            self.config.height = h;
            self.surface.configure(&self.device, &self.config);
        }
        (w, h)
    }

    /// Width / height of the drawing buffer.
    pub fn aspect(&self) -> f32 {
        self.config.width as f32 / self.config.height.max(1) as f32
    }

    /// Whether this device can run the GPU solver (compute shaders: WebGPU). The builds with
    /// the GL back end (`webgl`, and `webgl2`: `www/pkg`, which draws only where there is no
    /// WebGPU) leave the solver out (72 KB).
    pub fn has_compute(&self) -> bool {
        cfg!(not(any(feature = "webgl", feature = "webgl2"))) && self.backend != "webgl"
    }

    /// Whether the device was lost (driver reset, tab in the background too long, a WebGL
    /// context taken away): nothing is drawn until a new `Screen` replaces this one.
    pub fn is_lost(&self) -> bool {
        self.lost.load(Ordering::Relaxed)
    }

    /// Marks the device lost (the page saw `webglcontextlost`, which wgpu does not report).
    pub fn mark_lost(&self) {
        self.lost.store(true, Ordering::Relaxed);
    }

    /// Destroys the device, as a driver reset would (for tests of the recovery).
    pub fn destroy_device(&self) {
        self.device.destroy();
        self.mark_lost();
    }

    /// Brings the renderer up to date with `session`'s model and cut: a new model drops the
    /// base-colour images, a new cut or a new image re-uploads the mesh ([`Screen::draw`] writes
    /// it over as many frames as it takes).
    pub fn sync(&mut self, session: &Session) {
        let now = session.revision();
        let before = self.uploaded.replace(now);
        if before.is_some_and(|b| b.model != now.model) {
            self.renderer.clear_base_texture();
        }
        if before != Some(now) || std::mem::take(&mut self.layers_changed) {
            // The whole teapot's cut replaces it at once: paced, its upload took 0.25–0.4 s
            // more in SwiftShader than in one frame (0.1 s). A new model is still paced.
            let recut_whole = self.holds_whole && before.is_some_and(|b| b.model == now.model);
            self.at_once = self.frames_drawn == 0 || recut_whole;
            self.holds_whole = session.is_whole();
            self.renderer
                .begin_model(session.fractured(), session.material_layers());
            self.renderer.queue().submit([]);
            self.await_upload();
        }
    }

    /// The GPU solver's part of the frame (it steps even while a model is uploading); `None`
    /// with the CPU solver. A blast it cannot run goes to the CPU.
    fn run_solver(&mut self, session: &mut Session) -> Option<Stepped> {
        if !self.has_compute() {
            return None;
        }
        let queue = self.renderer.queue().clone();
        let stepped = self
            .compute
            .run(&self.device, &queue, session, (self.platform.now)());
        stepped.unwrap_or_else(|e| {
            (self.platform.warn)(&format!(
                "blastfield: the GPU solver cannot run this blast ({e}); it runs on the CPU"
            ));
            session.set_solver(Solver::Cpu);
            None
        })
    }

    /// Marks the upload work submitted so far pending until the GPU reports it done.
    fn await_upload(&self) {
        let pending = Arc::clone(&self.upload_pending);
        pending.store(true, Ordering::Relaxed);
        self.renderer
            .queue()
            .on_submitted_work_done(move || pending.store(false, Ordering::Relaxed));
    }

    /// Whether the renderer holds `session`'s current cut in full (a large one is uploaded
    /// over several frames).
    pub fn model_ready(&self, session: &Session) -> bool {
        self.uploaded == Some(session.revision())
            && !self.layers_changed
            && !self.renderer.uploading()
    }

    /// The largest texture side the device allows.
    pub fn max_texture_side(&self) -> u32 {
        self.max_dim
    }

    /// Hands decoded base-colour image `layer` (RGBA8, `width × height`, the size
    /// [`crate::session::texture_layer_size`] gave) to the renderer; false when the device
    /// cannot hold it.
    pub fn set_texture(
        &mut self,
        session: &Session,
        layer: u32,
        (width, height): (u32, u32),
        rgba: &[u8],
    ) -> bool {
        self.sync(session);
        let layers = session.model().textures.images.len() as u32;
        let ok = self
            .renderer
            .set_texture_layer((layers, layer), (width, height), rgba);
        self.layers_changed |= ok;
        ok
    }

    /// Draws `session` into the surface, unless the frame would equal the last one drawn.
    ///
    /// # Errors
    /// The surface cannot provide a frame.
    pub fn draw(&mut self, session: &mut Session) -> Result<(), ScreenError> {
        self.sync(session);
        let stepped = self.run_solver(session);
        // A model upload takes at most UPLOAD_MS of each frame, and waits for the GPU to
        // have done the last frame's part; until it is complete, and in the frame that
        // completes it, the canvas keeps showing the last frame drawn. A canvas that shows
        // nothing yet (a new view, a new context) gets the whole model at once, and so does
        // the first cut of a model shown whole (see `at_once`).
        if self.renderer.uploading() {
            let first = self.at_once;
            if !first && self.upload_pending.load(Ordering::Relaxed) {
                // Without a submission this frame, only a poll lets WebGL's wgpu-core see the
                // work done (WebGPU reports it from the browser's event loop).
                let _ = self.device.poll(wgpu::PollType::Poll);
                return Ok(());
            }
            let now = self.platform.now;
            let t0 = now();
            let mut slices = 0;
            let mut more = || {
                slices += 1;
                first || (slices < UPLOAD_SLICES && now() - t0 < UPLOAD_MS)
            };
            // The frame that completes the upload does not also draw: the page learns that
            // the model is in (`model_ready`) before its first draw, which can be long.
            let done = self.renderer.continue_model(session.fractured(), &mut more);
            if !done {
                self.await_upload();
            }
            if !done || !first {
                return Ok(());
            }
        }
        let (rows, revision) = session.particles();
        if self.particles_uploaded != Some(revision) {
            self.renderer.update_particles(rows);
            self.particles_uploaded = Some(revision);
        }
        self.renderer.use_gpu_particles(self.compute.particles());
        let (w, h) = (self.config.width, self.config.height);
        let mut view = *session.view();
        view.playback = session.time_scale();
        if !self.record_effects {
            (view.show_flash, view.show_smoke) = (false, false);
        }
        let (sim, view) = (&session.scene().sim, &view);
        // Nothing new to show (paused, settled, untouched): the canvas keeps the last frame.
        let new = match (&stepped, self.compute.transforms()) {
            (Some(stepped), Some((transforms, count))) => {
                let moved = GpuMoved {
                    transforms,
                    count,
                    steps: stepped.steps,
                    moved: stepped.moved,
                };
                self.renderer.prepare_gpu_moved(sim, view, (w, h), &moved)
            }
            _ => self.renderer.prepare(sim, view, (w, h)),
        };
        if !new {
            return Ok(());
        }
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.device, &self.config);
                self.renderer.forget_drawn();
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(())
            }
            wgpu::CurrentSurfaceTexture::Validation => return Err(ScreenError::Frame),
        };
        let target = frame.texture.create_view(&Default::default());
        self.renderer.render(&target, w, h, sim, view);
        self.frames_drawn += 1;
        self.renderer.queue().present(frame);
        Ok(())
    }
}

/// The surface's configuration: a non-sRGB format (the shader encodes gamma itself, the same
/// on both backends), `size` clamped to the device, vsync.
fn surface_config(
    caps: &wgpu::SurfaceCapabilities,
    (width, height): (u32, u32),
    max_dim: u32,
) -> Result<wgpu::SurfaceConfiguration, ScreenError> {
    let format = caps
        .formats
        .iter()
        .copied()
        .find(|f| !f.is_srgb())
        .or_else(|| caps.formats.first().copied())
        .ok_or(ScreenError::NoFormat)?;
    Ok(wgpu::SurfaceConfiguration {
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        format,
        width: width.min(max_dim),
        height: height.min(max_dim),
        present_mode: wgpu::PresentMode::Fifo,
        desired_maximum_frame_latency: 2,
        alpha_mode: caps
            .alpha_modes
            .first()
            .copied()
            .unwrap_or(wgpu::CompositeAlphaMode::Auto),
        view_formats: vec![],
        color_space: wgpu::SurfaceColorSpace::Auto,
    })
}
