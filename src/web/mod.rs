//! The browser handle: one `#[wasm_bindgen]` type, [`BlastView`], that owns a canvas's wgpu
//! surface, the renderer and the scene. Plain scalars, typed arrays and plain objects cross
//! the boundary; every fallible call returns `Result<_, JsValue>` whose error is a message a
//! user can read.

pub mod bench;

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use glam::Vec3;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

use crate::fracture::FractureParams;
use crate::model::{self, Mesh};
use crate::render::{self, Renderer, View};
use crate::scene::{default_blast_point, Scene, Settings};
use crate::sim::{BlastSpec, FragmentState, ScaleMode, Units, FIELDS};

/// Installs the panic hook so that a panic, if one ever happens, reaches the console and the
/// page (through [`last_panic`]) instead of an opaque `unreachable`.
#[wasm_bindgen(start)]
pub fn start() {
    std::panic::set_hook(Box::new(|info| {
        let msg = info.to_string();
        *PANIC.lock().unwrap_or_else(|e| e.into_inner()) = Some(msg.clone());
        web_sys::console::error_1(&JsValue::from_str(&format!("blastfield panicked: {msg}")));
    }));
}

static PANIC: Mutex<Option<String>> = Mutex::new(None);

/// The message of the last panic, if any.
#[wasm_bindgen]
pub fn last_panic() -> Option<String> {
    PANIC.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

/// The parameters the page can edit: an array of `{name, unit, min, max, doc, default,
/// range, exponent}` (slider range, default and accepted range at the reference size;
/// `exponent`: the value scales as λ^exponent with the model's size in relative mode).
#[wasm_bindgen]
pub fn parameter_table() -> js_sys::Array {
    FIELDS
        .iter()
        .map(|f| {
            let o = js_sys::Object::new();
            set(&o, "name", &f.name.into());
            set(&o, "unit", &f.unit.symbol().into());
            set(&o, "min", &f.min.into());
            set(&o, "max", &f.max.into());
            set(&o, "doc", &f.doc.trim().into());
            set(&o, "default", &f.default_value().into());
            set(&o, "range", &f.range_text(1.0).into());
            set(&o, "exponent", &f.exponent().into());
            JsValue::from(o)
        })
        .collect()
}

/// The length units a model file may be declared in: `["m", "cm", "mm", "in"]`.
#[wasm_bindgen]
pub fn unit_names() -> Vec<String> {
    Units::ALL.iter().map(|u| u.symbol().to_owned()).collect()
}

fn set(o: &js_sys::Object, key: &str, v: &JsValue) {
    // Setting a property on a fresh plain object cannot fail.
    let _ = js_sys::Reflect::set(o, &key.into(), v);
}

fn err(msg: impl std::fmt::Display) -> JsValue {
    js_sys::Error::new(&msg.to_string()).into()
}

fn now_ms() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or(0.0, |p| p.now())
}

/// Largest glTF file the page accepts (bytes); bigger files are refused before parsing.
pub const MAX_FILE_BYTES: usize = 256 * 1024 * 1024;

struct Gpu {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    device: wgpu::Device,
    renderer: Renderer,
    backend: String,
    adapter: String,
    max_dim: u32,
    lost: Arc<AtomicBool>,
}

/// One blast view on one canvas.
#[wasm_bindgen]
pub struct BlastView {
    gpu: Gpu,
    mesh: Mesh,
    model_name: String,
    texture: Option<model::Texture>,
    textured_material: Option<u32>,
    cut: FractureParams,
    settings: Settings,
    blast: Option<Vec3>,
    scene: Scene,
    view: View,
    detonated: bool,
    paused: bool,
    /// Simulated seconds per real second; `None`: the model's own time scale.
    playback: Option<f32>,
    last_frame: Option<f64>,
    fps: f64,
    frame_ms: f64,
    step_ms: f64,
    cut_ms: f64,
    warnings: Vec<String>,
}

#[wasm_bindgen]
impl BlastView {
    /// Creates a view on `canvas` with the built-in teapot. `backend`: `"auto"` (WebGPU when
    /// the browser has a working adapter, else WebGL2), `"webgpu"` or `"webgl"`.
    ///
    /// The promise rejects with a readable message when no adapter or device can be had.
    pub async fn create(canvas: HtmlCanvasElement, backend: String) -> Result<BlastView, JsValue> {
        let gpu = Gpu::new(canvas, &backend).await?;
        let mesh = model::teapot_default();
        let cut = FractureParams::default();
        let settings = Settings::default();
        let t0 = now_ms();
        let scene = Scene::new(&mesh, &cut, &settings, &[]).map_err(err)?;
        let cut_ms = now_ms() - t0;
        let mut v = BlastView {
            gpu,
            mesh,
            model_name: "Utah teapot (built in)".into(),
            texture: None,
            textured_material: None,
            cut,
            settings,
            blast: None,
            scene,
            view: View::default(),
            detonated: false,
            paused: false,
            playback: None,
            last_frame: None,
            fps: 0.0,
            frame_ms: 0.0,
            step_ms: 0.0,
            cut_ms,
            warnings: Vec::new(),
        };
        v.install_scene(true);
        Ok(v)
    }

    /// `"webgpu"` or `"webgl"`.
    pub fn backend(&self) -> String {
        self.gpu.backend.clone()
    }

    /// The adapter's name and driver, as the browser reports them.
    pub fn adapter(&self) -> String {
        self.gpu.adapter.clone()
    }

    /// Resizes the drawing buffer to `width × height` device pixels, clamped to the device's
    /// largest texture; returns the size used as `[width, height]`.
    pub fn resize(&mut self, width: u32, height: u32) -> Vec<u32> {
        let (w, h) = (
            width.clamp(1, self.gpu.max_dim),
            height.clamp(1, self.gpu.max_dim),
        );
        if (w, h) != (self.gpu.config.width, self.gpu.config.height) {
            self.gpu.config.width = w;
            self.gpu.config.height = h;
            self.gpu
                .surface
                .configure(&self.gpu.device, &self.gpu.config);
        }
        vec![w, h]
    }

    /// Loads the built-in teapot and cuts it with the current fragment settings.
    pub fn load_teapot(&mut self) -> Result<JsValue, JsValue> {
        self.replace_model(
            model::teapot_default(),
            "Utah teapot (built in)".into(),
            None,
            Vec::new(),
        )
    }

    /// Loads a `.glb` or `.gltf` from `bytes`; `names`/`files` are the other dropped files
    /// (`.bin`, images) a `.gltf` may refer to. The current scene keeps running when this
    /// fails. Returns `{name, triangles, fragments, warnings, texture}`; `texture` is true when
    /// the page should decode [`BlastView::texture_bytes`] and hand it to
    /// [`BlastView::set_texture`].
    pub fn load_gltf(
        &mut self,
        name: String,
        bytes: &[u8],
        names: Vec<String>,
        files: js_sys::Array,
    ) -> Result<JsValue, JsValue> {
        if bytes.len() > MAX_FILE_BYTES {
            return Err(err(format!(
                "{name} is {} MB; the page accepts files up to {} MB",
                bytes.len() >> 20,
                MAX_FILE_BYTES >> 20
            )));
        }
        let mut resources: HashMap<String, Vec<u8>> = HashMap::new();
        for (n, f) in names.into_iter().zip(files.iter()) {
            resources.insert(n, js_sys::Uint8Array::new(&f).to_vec());
        }
        let loaded =
            model::load_gltf(bytes, &resources).map_err(|e| err(format!("{name}: {e}")))?;
        let texture = loaded
            .mesh
            .materials
            .iter()
            .find_map(|m| m.base_color_texture)
            .and_then(|i| loaded.mesh.textures.get(i).cloned());
        self.replace_model(loaded.mesh, name, texture, loaded.warnings)
    }

    /// Re-cuts the model into `pieces` fragments with `seed` (or one fragment per part of the
    /// model when `use_parts`). The current scene is kept when it fails.
    pub fn set_pieces(
        &mut self,
        pieces: u32,
        seed: u32,
        use_parts: bool,
    ) -> Result<JsValue, JsValue> {
        let cut = FractureParams {
            pieces,
            seed: u64::from(seed),
            use_parts,
            ..self.cut.clone()
        };
        self.rebuild(cut, self.settings.clone())?;
        Ok(self.model_info())
    }

    /// Sets how the next loaded model is cut (pieces, seed, the model's own parts) without
    /// re-cutting the current one. Rejects a piece count of 0.
    pub fn configure_cut(
        &mut self,
        pieces: u32,
        seed: u32,
        use_parts: bool,
    ) -> Result<(), JsValue> {
        if pieces == 0 {
            return Err(err("the number of fragments must be at least 1"));
        }
        self.cut = FractureParams {
            pieces,
            seed: u64::from(seed),
            use_parts,
            ..self.cut.clone()
        };
        Ok(())
    }

    /// Sets simulation parameter `name` (see `parameter_table()`), in the unit the mode
    /// gives it: for the reference-size model in relative mode, SI for this model in absolute
    /// mode. An invalid value is rejected with the validation message and nothing changes.
    /// Resets the blast; re-cuts when the shell thickness changes.
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<(), JsValue> {
        let mut next = self.settings.clone();
        let at = match next.mode {
            ScaleMode::Relative => 1.0,
            ScaleMode::Absolute => self.scene.scale.ratio(),
        };
        next.params.set_at(name, value as f32, at).map_err(err)?;
        self.apply(next)
    }

    /// The value of parameter `name` as set (see [`BlastView::set_param`]).
    pub fn param(&self, name: &str) -> Option<f64> {
        self.settings.params.get(name).map(f64::from)
    }

    /// The value of parameter `name` the simulation uses for this model (SI; the ground as
    /// world y).
    pub fn effective_param(&self, name: &str) -> Option<f64> {
        self.scene.sim.params().get(name).map(f64::from)
    }

    /// `"relative"` (parameters for the reference-size teapot, scaled to the model) or
    /// `"absolute"` (SI values used as they are). Switching keeps the blast the same: the
    /// values are converted.
    pub fn set_mode(&mut self, mode: &str) -> Result<(), JsValue> {
        let to = ScaleMode::parse(mode)
            .ok_or_else(|| err(format!("mode `{mode}`: use relative or absolute")))?;
        let params = self
            .scene
            .scale
            .convert(&self.settings.params, self.settings.mode, to);
        self.apply(Settings {
            params,
            mode: to,
            ..self.settings.clone()
        })
    }

    /// The current mode, `"relative"` or `"absolute"`.
    pub fn mode(&self) -> String {
        self.settings.mode.name().into()
    }

    /// Declares the unit the model file was authored in (`m`, `cm`, `mm`, `in`) and re-cuts.
    pub fn set_units(&mut self, units: &str) -> Result<(), JsValue> {
        let units = Units::parse(units)
            .ok_or_else(|| err(format!("units `{units}`: use one of m, cm, mm, in")))?;
        let next = Settings {
            units,
            ..self.settings.clone()
        };
        // A model in other units is another size: the default blast point and start view.
        let blast = self.blast.take();
        if let Err(e) = self.rebuild(self.cut.clone(), next) {
            self.blast = blast;
            return Err(e);
        }
        self.install_scene(true);
        Ok(())
    }

    /// The declared unit of the model file.
    pub fn units(&self) -> String {
        self.settings.units.symbol().into()
    }

    /// How much slower than the teapot's this model's blast unfolds (√(L / L_ref)).
    pub fn model_time_scale(&self) -> f32 {
        self.scene.scale.time_scale()
    }

    /// Places the blast at a world point and resets.
    pub fn set_blast(&mut self, x: f32, y: f32, z: f32) -> Result<(), JsValue> {
        let p = Vec3::new(x, y, z);
        if !p.is_finite() {
            return Err(err("the blast point must be three finite numbers"));
        }
        self.scene
            .resimulate(&self.settings, &[BlastSpec::at(p)])
            .map_err(err)?;
        self.blast = Some(p);
        self.after_resimulate();
        Ok(())
    }

    /// The blast point `[x, y, z]`.
    pub fn blast_point(&self) -> Vec<f32> {
        self.scene.sim.blast(0).point.to_array().to_vec()
    }

    /// Casts a ray through the canvas point (`x`, `y` in CSS pixels of a `w × h` canvas);
    /// when it hits the model, places the blast a little inside the surface and returns the
    /// point, else returns `undefined`.
    pub fn pick(&mut self, x: f32, y: f32, w: f32, h: f32) -> Option<Vec<f32>> {
        if !(w > 0.0 && h > 0.0) {
            return None;
        }
        let (ndc_x, ndc_y) = (2.0 * x / w - 1.0, 1.0 - 2.0 * y / h);
        let (o, d) = self.view.camera.ray(ndc_x, ndc_y, w / h);
        let (_, hit, _) = render::pick(&self.scene.fractured, o, d)?;
        // Just behind the surface seen: inside a shell model, near its wall, as in the paper.
        let inside = hit + d * 0.08 * self.scene.bounds.radius();
        self.set_blast(inside.x, inside.y, inside.z).ok()?;
        Some(inside.to_array().to_vec())
    }

    /// Starts the blast (from the beginning if it already ran).
    pub fn detonate(&mut self) {
        if self.detonated {
            self.scene.sim.reset();
        }
        self.detonated = true;
        self.paused = false;
    }

    /// Puts every fragment back and waits for the next detonation.
    pub fn reset(&mut self) {
        self.scene.sim.reset();
        self.detonated = false;
    }

    /// Pauses or resumes the simulation (rendering goes on).
    pub fn set_paused(&mut self, paused: bool) {
        self.paused = paused;
    }

    /// Whether the simulation is paused.
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// Whether the blast has been set off.
    pub fn detonated(&self) -> bool {
        self.detonated
    }

    /// One fixed step (τ), e.g. while paused.
    pub fn step_once(&mut self) {
        self.detonated = true;
        let t0 = now_ms();
        self.scene.sim.step();
        self.step_ms = now_ms() - t0;
    }

    /// Playback rate: simulated seconds per real second, in (0, 10⁴]; 1 is real time.
    /// Until set, the view plays at the model's own time scale, so that any model's blast
    /// unfolds on screen as the teapot's does ([`BlastView::model_time_scale`]).
    pub fn set_time_scale(&mut self, scale: f32) -> Result<(), JsValue> {
        if !(scale > 0.0 && scale <= 1e4) {
            return Err(err(format!("time scale {scale} must be in (0, 10000]")));
        }
        self.playback = Some(scale);
        Ok(())
    }

    /// Plays at the model's own time scale again (the default).
    pub fn follow_model_time(&mut self) {
        self.playback = None;
    }

    /// The playback rate in force (simulated seconds per real second).
    pub fn time_scale(&self) -> f32 {
        self.playback
            .unwrap_or_else(|| self.scene.scale.time_scale())
    }

    /// Rotates the camera by a pointer drag of (`dx`, `dy`) CSS pixels.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.view.camera.orbit(dx, dy, 0.008);
    }

    /// Zooms by `factor` (> 1 moves away).
    pub fn zoom(&mut self, factor: f32) {
        self.view.camera.zoom(factor);
    }

    /// Pans by a fraction of the view height.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        self.view.camera.pan(dx, dy);
    }

    /// Goes back to the start view: the model at about a third of the height, room around it
    /// for the debris.
    pub fn frame_model(&mut self) {
        let aspect = self.gpu.config.width as f32 / self.gpu.config.height.max(1) as f32;
        self.view.camera = self.scene.start_camera().widened_for(aspect);
    }

    /// Switches a display option: `"front"`, `"slice"`, `"arrows"`, `"cracks"` or `"ground"`.
    pub fn set_toggle(&mut self, name: &str, on: bool) -> Result<(), JsValue> {
        match name {
            "front" => self.view.show_front = on,
            "slice" => self.view.show_slice = on,
            "ground" => self.view.show_ground = on,
            "arrows" => self.view.show_arrows = on,
            "cracks" => self.view.crack_width = if on { self.crack_width() } else { 0.0 },
            _ => return Err(err(format!("unknown display option `{name}`"))),
        }
        Ok(())
    }

    /// Advances the simulation by the time since the previous call (`now` in ms, e.g. the
    /// requestAnimationFrame timestamp) and draws a frame.
    ///
    /// # Errors
    /// When the GPU device was lost: the message asks to reload.
    pub fn frame(&mut self, now: f64) -> Result<(), JsValue> {
        if self.gpu.lost.load(Ordering::Relaxed) {
            return Err(err("the GPU device was lost (driver reset or tab in the background too long); reload the page"));
        }
        let t0 = now_ms();
        let dt = self
            .last_frame
            .map_or(0.0, |l| ((now - l) / 1000.0).clamp(0.0, 0.1));
        if let Some(l) = self.last_frame {
            let inst = 1000.0 / (now - l).max(1e-3);
            self.fps = if self.fps == 0.0 {
                inst
            } else {
                0.9 * self.fps + 0.1 * inst
            };
        }
        self.last_frame = Some(now);
        if self.detonated && !self.paused {
            let s0 = now_ms();
            let steps = self.scene.sim.advance(dt as f32 * self.time_scale());
            if steps > 0 {
                let per = (now_ms() - s0) / f64::from(steps);
                self.step_ms = if self.step_ms == 0.0 {
                    per
                } else {
                    0.9 * self.step_ms + 0.1 * per
                };
            }
        }
        self.draw()?;
        let spent = now_ms() - t0;
        self.frame_ms = if self.frame_ms == 0.0 {
            spent
        } else {
            0.9 * self.frame_ms + 0.1 * spent
        };
        Ok(())
    }

    /// Statistics for the page: fps, ms per simulation step, ms per frame (CPU), moving /
    /// resting / total fragments, triangles, grid nodes, backend, adapter, time (s).
    pub fn stats(&self) -> JsValue {
        let f = self.scene.sim.fragments();
        let o = js_sys::Object::new();
        set(&o, "fps", &self.fps.into());
        set(&o, "stepMs", &self.step_ms.into());
        set(&o, "frameMs", &self.frame_ms.into());
        set(&o, "cutMs", &self.cut_ms.into());
        set(
            &o,
            "moving",
            &(f.count(FragmentState::Moving) as u32).into(),
        );
        set(
            &o,
            "resting",
            &(f.count(FragmentState::Resting) as u32).into(),
        );
        set(&o, "fragments", &(f.len() as u32).into());
        set(
            &o,
            "triangles",
            &(self.scene.fractured.render.indices.len() as u32 / 3).into(),
        );
        set(&o, "grid", &self.settings.params.grid_nodes.into());
        set(&o, "timeScale", &self.time_scale().into());
        set(&o, "modelTimeScale", &self.scene.scale.time_scale().into());
        set(&o, "diagonal", &self.scene.scale.diagonal.into());
        set(&o, "mode", &self.settings.mode.name().into());
        set(&o, "units", &self.settings.units.symbol().into());
        set(&o, "backend", &self.gpu.backend.clone().into());
        set(&o, "adapter", &self.gpu.adapter.clone().into());
        set(&o, "time", &self.scene.sim.time().into());
        set(&o, "detonated", &self.detonated.into());
        set(&o, "settled", &self.settled().into());
        o.into()
    }

    /// True once a detonated blast has come to rest: every fragment still or resting, or
    /// fallen 100 model diagonals below the model (out of view). Cheap enough to poll every
    /// frame.
    pub fn settled(&self) -> bool {
        let floor = self.scene.bounds.min.y - 100.0 * self.scene.scale.diagonal;
        self.detonated && self.scene.sim.settled(floor)
    }

    /// The speed v(r) along +x from the blast point to the grid's edge, `samples` values
    /// (m/s), for the page's live plot.
    pub fn speed_profile(&self, samples: u32) -> Vec<f32> {
        let sim = &self.scene.sim;
        let extent = sim.field(0).grid().half_extent();
        let c = sim.blast(0).point;
        let n = samples.clamp(2, 1024);
        (0..n)
            .map(|i| {
                sim.sample(c + Vec3::X * (extent * i as f32 / (n - 1) as f32))
                    .x
            })
            .collect()
    }

    /// Grid half extent (m): the x range of [`BlastView::speed_profile`].
    pub fn grid_extent(&self) -> f32 {
        self.scene.sim.field(0).grid().half_extent()
    }

    /// The encoded base-colour image of the model (PNG/JPEG), if it has one.
    pub fn texture_bytes(&self) -> Option<Vec<u8>> {
        self.texture.as_ref().map(|t| t.bytes.clone())
    }

    /// The MIME type of [`BlastView::texture_bytes`].
    pub fn texture_mime(&self) -> Option<String> {
        self.texture.as_ref().map(|t| t.mime_type.clone())
    }

    /// Hands over the decoded base-colour image (RGBA8, `width × height`). Returns false
    /// when the device cannot hold it.
    pub fn set_texture(&mut self, width: u32, height: u32, rgba: &[u8]) -> bool {
        let ok = self.gpu.renderer.set_base_texture(width, height, rgba);
        if ok {
            self.gpu
                .renderer
                .set_model(&self.scene.fractured, self.textured_material);
        }
        ok
    }

    /// Bakes the current scene into a `.glb` with one node per fragment and one animation
    /// (`seconds` long, `fps` samples per second), running the blast from the start; the view
    /// is reset afterwards.
    pub fn bake_glb(&mut self, seconds: f32, fps: f32) -> Result<Vec<u8>, JsValue> {
        let opts = crate::bake::BakeOptions {
            seconds,
            fps,
            ..Default::default()
        };
        let bytes = crate::bake::bake_glb(&mut self.scene, &opts).map_err(err)?;
        self.scene.sim.reset();
        self.detonated = false;
        Ok(bytes)
    }

    /// `{name, triangles, fragments, requested, islands, warnings, texture}` of the scene.
    pub fn model_info(&self) -> JsValue {
        let r = &self.scene.fractured.report;
        let o = js_sys::Object::new();
        set(&o, "name", &self.model_name.clone().into());
        set(&o, "diagonal", &self.scene.scale.diagonal.into());
        set(&o, "timeScale", &self.scene.scale.time_scale().into());
        set(&o, "triangles", &(self.mesh.triangles.len() as u32).into());
        set(&o, "parts", &self.mesh.part_count.into());
        set(
            &o,
            "fragments",
            &(self.scene.fractured.fragments.len() as u32).into(),
        );
        set(&o, "requested", &r.requested.into());
        set(&o, "islands", &r.islands.into());
        set(&o, "texture", &self.texture.is_some().into());
        let warnings: js_sys::Array = self.warnings.iter().map(|w| JsValue::from_str(w)).collect();
        set(&o, "warnings", &warnings.into());
        o.into()
    }
}

impl BlastView {
    fn blasts(&self) -> Vec<BlastSpec> {
        self.blast.map(BlastSpec::at).into_iter().collect()
    }

    fn replace_model(
        &mut self,
        mesh: Mesh,
        name: String,
        texture: Option<model::Texture>,
        warnings: Vec<String>,
    ) -> Result<JsValue, JsValue> {
        let t0 = now_ms();
        // A new model gets the default blast point for its own bounds.
        let scene = Scene::new(&mesh, &self.cut, &self.settings, &[])
            .map_err(|e| err(format!("{name}: {e}")))?;
        self.cut_ms = now_ms() - t0;
        self.textured_material = mesh
            .materials
            .iter()
            .position(|m| m.base_color_texture.is_some())
            .map(|i| i as u32);
        self.mesh = mesh;
        self.model_name = name;
        self.texture = texture;
        self.warnings = warnings;
        self.blast = None;
        self.scene = scene;
        self.gpu.renderer.clear_base_texture();
        self.install_scene(true);
        Ok(self.model_info())
    }

    fn rebuild(&mut self, cut: FractureParams, settings: Settings) -> Result<(), JsValue> {
        let t0 = now_ms();
        let scene = Scene::new(&self.mesh, &cut, &settings, &self.blasts()).map_err(err)?;
        self.cut_ms = now_ms() - t0;
        self.cut = cut;
        self.settings = settings;
        self.scene = scene;
        self.install_scene(false);
        Ok(())
    }

    /// Rebuilds the simulation for `next` (re-cutting when the units or the thickness
    /// change); nothing changes when it fails.
    fn apply(&mut self, next: Settings) -> Result<(), JsValue> {
        if self.scene.needs_recut(&next) {
            return self.rebuild(self.cut.clone(), next);
        }
        self.scene.resimulate(&next, &self.blasts()).map_err(err)?;
        self.settings = next;
        self.after_resimulate();
        Ok(())
    }

    /// Crack lines about 1.5 mm wide on the teapot, in proportion on any model.
    fn crack_width(&self) -> f32 {
        View::default().crack_width * self.scene.scale.ratio()
    }

    fn after_resimulate(&mut self) {
        self.detonated = false;
    }

    fn install_scene(&mut self, frame: bool) {
        self.gpu
            .renderer
            .set_model(&self.scene.fractured, self.textured_material);
        if frame {
            self.frame_model();
            self.view.crack_width = self.crack_width();
        }
        self.detonated = false;
        if self.blast.is_none() {
            self.blast = Some(default_blast_point(&self.scene.bounds));
        }
    }

    fn draw(&mut self) -> Result<(), JsValue> {
        let frame = match self.gpu.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.gpu
                    .surface
                    .configure(&self.gpu.device, &self.gpu.config);
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(())
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                return Err(err(
                    "the canvas could not provide a frame (GPU validation error)",
                ))
            }
        };
        let target = frame.texture.create_view(&Default::default());
        let (w, h) = (self.gpu.config.width, self.gpu.config.height);
        self.gpu
            .renderer
            .update(&self.scene.sim, self.view.show_slice);
        self.gpu
            .renderer
            .render(&target, w, h, &self.scene.sim, &self.view);
        self.gpu.renderer.queue().present(frame);
        Ok(())
    }
}

impl Gpu {
    async fn new(canvas: HtmlCanvasElement, backend: &str) -> Result<Self, JsValue> {
        let backends = match backend {
            "webgpu" => wgpu::Backends::BROWSER_WEBGPU,
            "webgl" => wgpu::Backends::GL,
            "auto" | "" => wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL,
            other => {
                return Err(err(format!(
                    "unknown backend `{other}`: use auto, webgpu or webgl"
                )))
            }
        };
        let desc = wgpu::InstanceDescriptor {
            backends,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        };
        let instance = wgpu::util::new_instance_with_webgpu_detection(desc).await;
        let (width, height) = (canvas.width().max(1), canvas.height().max(1));
        let surface = instance
            .create_surface(wgpu::SurfaceTarget::Canvas(canvas))
            .map_err(|e| {
                err(format!(
                    "the canvas cannot be drawn into with {backend}: {e}"
                ))
            })?;
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: Some(&surface),
                apply_limit_buckets: false,
            })
            .await
            .map_err(|e| {
                err(format!(
                    "no GPU adapter for {backend} ({e}); this browser may lack WebGPU and WebGL2, or have them disabled"
                ))
            })?;
        let info = adapter.get_info();
        let web_backend = if info.backend == wgpu::Backend::BrowserWebGpu {
            "webgpu"
        } else {
            "webgl"
        };
        let limits = wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits());
        let max_dim = limits.max_texture_dimension_2d;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("blastfield device"),
                required_limits: limits,
                ..Default::default()
            })
            .await
            .map_err(|e| err(format!("the GPU refused a device: {e}")))?;
        let lost = Arc::new(AtomicBool::new(false));
        let flag = lost.clone();
        device.set_device_lost_callback(move |_reason, _msg| flag.store(true, Ordering::Relaxed));
        let caps = surface.get_capabilities(&adapter);
        // A non-sRGB format: the shader encodes gamma itself, the same on both backends.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| err("the canvas offers no colour format"))?;
        let config = wgpu::SurfaceConfiguration {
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
        };
        surface.configure(&device, &config);
        let samples = render::sample_count_for(&adapter, format);
        let renderer = Renderer::new(&device, &queue, format, samples);
        Ok(Self {
            surface,
            config,
            device,
            renderer,
            backend: web_backend.into(),
            adapter: format!("{} {}", info.name, info.driver).trim().to_owned(),
            max_dim,
            lost,
        })
    }
}
