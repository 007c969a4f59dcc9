//! The browser handle: one `#[wasm_bindgen]` type, [`BlastView`], that holds a
//! [`Session`] (everything the user does) and a [`Gpu`] (the canvas's surface and renderer),
//! and only translates between JavaScript and them.

use glam::Vec3;
use serde::Serialize;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

use super::gpu::Gpu;
use super::{err, now_ms, packed_from_js, packed_to_js, to_js};

use crate::session::wire::Packed;
use crate::session::{BuiltCut, CutReading, CutRequest, CutResult, Session, SessionError, Solver};
use crate::sim::{ScaleMode, Units, FIELDS};
use crate::view::Toggle;

/// The texture side assumed while a view has no GPU (WebGL2 and WebGPU guarantee 2048 and
/// 8192; the layer size is asked again once there is a device).
const MAX_TEXTURE_SIDE: u32 = 2048;

/// One row of [`parameter_table`].
#[derive(Serialize)]
struct ParamRow {
    name: &'static str,
    unit: &'static str,
    min: f32,
    max: f32,
    doc: &'static str,
    default: f32,
    range: String,
    exponent: f32,
}

/// The parameters the page can edit: an array of `{name, unit, min, max, doc, default,
/// range, exponent}` (slider range, default and accepted range at the reference size;
/// `exponent`: the value scales as λ^exponent with the model's size in relative mode).
#[wasm_bindgen]
pub fn parameter_table() -> JsValue {
    let rows: Vec<ParamRow> = FIELDS
        .iter()
        .map(|f| ParamRow {
            name: f.name,
            unit: f.unit.symbol(),
            min: f.min,
            max: f.max,
            doc: f.doc.trim(),
            default: f.default_value(),
            range: f.range_text(1.0),
            exponent: f.exponent(),
        })
        .collect();
    to_js(&rows)
}

/// The length units a model file may be declared in: `["m", "cm", "mm", "in"]`.
#[wasm_bindgen]
pub fn unit_names() -> Vec<String> {
    Units::ALL.iter().map(|u| u.symbol().to_owned()).collect()
}

/// A canvas's GPU side, made ready apart from any view: after a lost device or WebGL context
/// the page makes a new one and hands it to [`BlastView::restore_gpu`], which keeps the
/// simulation as it was.
#[wasm_bindgen]
pub struct GpuContext {
    gpu: Gpu,
}

#[wasm_bindgen]
impl GpuContext {
    /// Opens `canvas` with `backend` (`"auto"`, `"webgpu"` or `"webgl"`). The WebGL2 build
    /// (`www/pkg`, the npm package's main module) draws with WebGL2 only: there `"auto"` is
    /// WebGL2 and `"webgpu"` is refused; the WebGPU build (`www/pkg-webgpu`, the package's
    /// `webgpu/blastfield.js`) has the same API.
    ///
    /// The promise rejects with a readable message when no adapter or device can be had.
    pub async fn create(canvas: HtmlCanvasElement, backend: String) -> Result<GpuContext, JsValue> {
        Ok(GpuContext {
            gpu: Gpu::new(canvas, &backend).await?,
        })
    }
}

/// A packed cut from the loading worker, copied into this instance a slice at a time: a
/// million-triangle cut is about 200 MB, and copied in one go it held the page's thread for
/// a quarter of a second. The page makes one with the `meta` bytes, then for each section
/// calls [`CutStage::section`] and [`CutStage::append`] (yielding between slices), and hands
/// it to [`BlastView::install_cut`], which checks it all.
#[wasm_bindgen]
pub struct CutStage {
    packed: Packed,
    /// The cut being read from `packed`, then read in full ([`CutStage::check`]).
    reading: Option<CutReading>,
    checked: Option<CutResult>,
    /// The cut simulated ([`BlastView::build_cut`]).
    built: Option<BuiltCut>,
}

#[wasm_bindgen]
impl CutStage {
    /// A stage holding `meta` and no section yet.
    #[wasm_bindgen(constructor)]
    pub fn new(meta: &[u8]) -> CutStage {
        CutStage {
            packed: Packed {
                meta: meta.to_vec(),
                sections: Vec::new(),
            },
            reading: None,
            checked: None,
            built: None,
        }
    }

    /// Starts the next section, of `len` words (reserved; a wrong length is found when the
    /// stage is installed).
    pub fn section(&mut self, len: u32) {
        self.packed
            .sections
            .push(Vec::with_capacity((len as usize).min(1 << 28)));
    }

    /// Appends `words` to the section last started.
    pub fn append(&mut self, words: &[u32]) {
        if let Some(s) = self.packed.sections.last_mut() {
            s.extend_from_slice(words);
        }
    }

    /// Reads and checks the next part of the cut (the arrays, the fragments, the model);
    /// returns whether it is all read. The page calls it in tasks of their own before
    /// [`BlastView::build_cut`] and [`BlastView::install_cut`], which otherwise do it.
    ///
    /// # Errors
    /// A malformed cut.
    pub fn check(&mut self) -> Result<bool, JsValue> {
        if self.checked.is_some() {
            return Ok(true);
        }
        if let Some(mut reading) = self.reading.take() {
            if reading.read_next().map_err(err)? {
                self.checked = Some(reading.finish().map_err(err)?);
                return Ok(true);
            }
            self.reading = Some(reading);
            return Ok(false);
        }
        let packed = std::mem::take(&mut self.packed);
        self.reading = Some(CutResult::unpack_first(packed).map_err(err)?);
        Ok(false)
    }
}

/// One blast view on one canvas.
#[wasm_bindgen]
pub struct BlastView {
    /// `None` while released ([`BlastView::release_gpu`]).
    gpu: Option<Gpu>,
    session: Session,
    /// The last GPU's backend and adapter (kept while released).
    backend: String,
    adapter: String,
    /// The solver asked for: `auto` (the GPU on WebGPU, the CPU on WebGL2), `cpu` or `gpu`.
    solver: String,
}

#[wasm_bindgen]
impl BlastView {
    /// Creates a view on `canvas` with the built-in teapot. `backend`: `"auto"` (WebGPU when
    /// the browser has a working adapter, else WebGL2), `"webgpu"` or `"webgl"`; in the
    /// WebGL2 build (`www/pkg`, the npm package's main module) `"auto"` is WebGL2 and
    /// `"webgpu"` is refused, as in [`GpuContext::create`].
    ///
    /// The promise rejects with a readable message when no adapter or device can be had.
    pub async fn create(canvas: HtmlCanvasElement, backend: String) -> Result<BlastView, JsValue> {
        let gpu = Gpu::new(canvas, &backend).await?;
        Self::with_gpu(GpuContext { gpu })
    }

    /// A view with the built-in teapot on a context made by [`GpuContext::create`].
    ///
    /// # Errors
    /// Not expected (the teapot and the defaults are valid).
    pub fn with_gpu(context: GpuContext) -> Result<BlastView, JsValue> {
        Self::on_gpu(context, Session::new(now_ms).map_err(err)?)
    }

    /// A view with the built-in teapot shown whole, not cut yet, on a context made by
    /// [`GpuContext::create`]: it draws at once, and a cut put in later (in a worker:
    /// [`BlastView::cut_request`] with `"load"`) breaks it. [`BlastView::is_cut_as`] is false
    /// until then.
    ///
    /// # Errors
    /// Not expected (the teapot and the defaults are valid).
    pub fn with_gpu_whole(context: GpuContext) -> Result<BlastView, JsValue> {
        Self::on_gpu(context, Session::new_whole(now_ms).map_err(err)?)
    }

    /// Whether the model is shown whole, not cut yet ([`BlastView::with_gpu_whole`]).
    pub fn is_whole(&self) -> bool {
        self.session.is_whole()
    }

    fn on_gpu(context: GpuContext, mut session: Session) -> Result<BlastView, JsValue> {
        let gpu = context.gpu;
        session.set_aspect(gpu.aspect());
        session.frame_model();
        let mut view = BlastView {
            backend: gpu.backend.clone(),
            adapter: gpu.adapter.clone(),
            gpu: Some(gpu),
            session,
            solver: "auto".into(),
        };
        view.apply_solver();
        Ok(view)
    }

    /// Where the blast is stepped: `"auto"` (the default: in compute shaders on WebGPU, on
    /// the CPU on WebGL2), `"gpu"` (the same: WebGL2 has no compute) or `"cpu"`.
    ///
    /// # Errors
    /// Another name.
    pub fn set_solver(&mut self, name: &str) -> Result<(), JsValue> {
        if !["auto", "cpu", "gpu"].contains(&name) {
            return Err(err(format!("solver `{name}`: use auto, cpu or gpu")));
        }
        name.clone_into(&mut self.solver);
        self.apply_solver();
        Ok(())
    }

    /// The solver stepping the blast now: `"gpu"` or `"cpu"`.
    pub fn solver(&self) -> String {
        self.session.solver().name().into()
    }

    /// The solver asked for, on the GPU side the view has.
    fn apply_solver(&mut self) {
        let compute = self.gpu.as_ref().is_some_and(Gpu::has_compute);
        let solver = if self.solver != "cpu" && compute {
            Solver::Gpu
        } else {
            Solver::Cpu
        };
        if solver != self.session.solver() {
            self.session.set_solver(solver);
        }
    }

    /// Whether the GPU device or WebGL context is lost; [`BlastView::frame`] draws nothing and
    /// the simulation waits until [`BlastView::restore_gpu`].
    pub fn gpu_lost(&self) -> bool {
        self.gpu.as_ref().is_none_or(Gpu::is_lost)
    }

    /// Tells the view its WebGL context was lost (the canvas's `webglcontextlost` event).
    pub fn mark_gpu_lost(&self) {
        if let Some(gpu) = &self.gpu {
            gpu.mark_lost();
        }
    }

    /// Destroys the GPU device as a driver reset would, to test the recovery.
    pub fn lose_gpu_for_test(&self) {
        if let Some(gpu) = &self.gpu {
            gpu.destroy_device();
        }
    }

    /// Gives the GPU side up (a view out of sight frees its context for others); the session
    /// stays, and [`BlastView::restore_gpu`] draws it again.
    pub fn release_gpu(&mut self) {
        self.gpu = None;
        self.session.pause_clock();
    }

    /// Replaces the lost GPU side by `context` and goes on with the same simulation, camera
    /// and parameters; the model is uploaded again at the next frame. Returns whether the
    /// model has base-colour images to decode and hand back ([`BlastView::set_texture`]).
    pub fn restore_gpu(&mut self, context: GpuContext) -> bool {
        let gpu = context.gpu;
        self.session.set_aspect(gpu.aspect());
        self.backend.clone_from(&gpu.backend);
        self.adapter.clone_from(&gpu.adapter);
        self.gpu = Some(gpu);
        self.apply_solver();
        !self.session.model().textures.is_empty()
    }

    /// Whether the current cut is on the GPU in full, so the next frame drawn shows it (a large
    /// one is uploaded over several frames); also true while the view has no GPU side.
    pub fn model_ready(&self) -> bool {
        self.gpu
            .as_ref()
            .is_none_or(|g| g.is_lost() || g.model_ready(&self.session))
    }

    /// `"webgpu"` or `"webgl"`.
    pub fn backend(&self) -> String {
        self.backend.clone()
    }

    /// The adapter's name and driver, as the browser reports them.
    pub fn adapter(&self) -> String {
        self.adapter.clone()
    }

    /// Resizes the drawing buffer to `width × height` device pixels, clamped to the device's
    /// largest texture; returns the size used as `[width, height]`.
    pub fn resize(&mut self, width: u32, height: u32) -> Vec<u32> {
        let Some(gpu) = &mut self.gpu else {
            return vec![width.max(1), height.max(1)];
        };
        let (w, h) = gpu.resize(width, height);
        self.session.set_aspect(gpu.aspect());
        vec![w, h]
    }

    /// Loads the built-in teapot and cuts it with the current fragment settings.
    pub fn load_teapot(&mut self) -> Result<JsValue, JsValue> {
        let info = self.session.load_teapot().map_err(err)?;
        Ok(to_js(&info))
    }

    /// Re-cuts the model into `pieces` fragments with `seed` (or one fragment per part of the
    /// model when `use_parts`). The current scene is kept when it fails.
    pub fn set_pieces(
        &mut self,
        pieces: u32,
        seed: u32,
        use_parts: bool,
    ) -> Result<JsValue, JsValue> {
        self.session
            .set_cut(pieces, seed, use_parts, true)
            .map_err(err)?;
        Ok(self.model_info())
    }

    /// The request for a cut made in the loading worker, packed for `postMessage` (see
    /// `worker_cut`): `action` `"load"` (a new model with the cut and settings in force),
    /// `"cut"` (a re-cut into `pieces` with `seed`, or the model's parts) or `"units"` (the
    /// model declared in `units`). The view is not changed; [`BlastView::install_cut`] puts
    /// the result in place.
    ///
    /// # Errors
    /// An unknown action or unit, or a piece count out of range.
    pub fn cut_request(
        &self,
        action: &str,
        pieces: u32,
        seed: u32,
        use_parts: bool,
        units: &str,
    ) -> Result<js_sys::Array, JsValue> {
        let request = match action {
            "load" => self.session.request_load(),
            "cut" => self
                .session
                .request_cut(pieces, seed, use_parts)
                .map_err(err)?,
            "units" => self.session.request_units(parse_units(units)?),
            other => return Err(err(format!("unknown cut action \"{other}\""))),
        };
        Ok(packed_to_js(request.pack()))
    }

    /// The packed request for setting parameter `name` to `value` when that re-cuts (the
    /// shell thickness), for [`BlastView::install_cut`] with a cut from the loading worker;
    /// `null` when it does not (call [`BlastView::set_param`]).
    ///
    /// # Errors
    /// An unknown name or a value out of range.
    pub fn param_request(&self, name: &str, value: f64) -> Result<Option<js_sys::Array>, JsValue> {
        let request = self
            .session
            .request_param(name, value as f32)
            .map_err(err)?;
        Ok(request.map(|r| packed_to_js(r.pack())))
    }

    /// The view's model, packed for a loading worker that holds none (after it was restarted).
    pub fn packed_model(&self) -> js_sys::Array {
        packed_to_js(crate::session::pack_model(self.session.model()))
    }

    /// Simulates the checked cut in `stage` for `request` ([`BlastView::cut_request`]),
    /// changing nothing yet: the page does it as a task of its own before
    /// [`BlastView::install_cut`], so that neither holds its thread for long.
    ///
    /// # Errors
    /// A malformed request or cut, or one that does not fit the request's settings.
    pub fn build_cut(&self, request: &js_sys::Array, stage: &mut CutStage) -> Result<(), JsValue> {
        if stage.built.is_some() {
            return Ok(());
        }
        let request = unpack_request(request)?;
        while !stage.check()? {}
        let result = stage
            .checked
            .take()
            .ok_or_else(|| err("the cut was not checked"))?;
        stage.built = Some(self.session.build_cut(&request, result).map_err(err)?);
        Ok(())
    }

    /// Puts a cut made in the loading worker for `request` ([`BlastView::cut_request`]) in
    /// place, as the action done here would have; `stage` holds what the worker sent,
    /// copied in by the page ([`CutStage`]). Returns the model info as
    /// [`BlastView::load_gltf`] does.
    ///
    /// # Errors
    /// A malformed request or cut, or one that does not fit the request's settings; the
    /// scene is unchanged then.
    pub fn install_cut(
        &mut self,
        request: &js_sys::Array,
        mut stage: CutStage,
    ) -> Result<JsValue, JsValue> {
        self.build_cut(request, &mut stage)?;
        let built = stage.built.ok_or_else(|| err("the cut was not built"))?;
        let info = self.session.install_built(&unpack_request(request)?, built);
        Ok(to_js(&info))
    }

    /// Whether the model is already cut into `pieces` with `seed` (or into the model's parts
    /// when `use_parts`), so a re-cut with them would change nothing.
    pub fn is_cut_as(&self, pieces: u32, seed: u32, use_parts: bool) -> bool {
        self.session.is_cut_as(pieces, seed, use_parts)
    }

    /// Sets how the next loaded model is cut (pieces, seed, the model's own parts) without
    /// re-cutting the current one. Rejects a piece count of 0.
    pub fn configure_cut(
        &mut self,
        pieces: u32,
        seed: u32,
        use_parts: bool,
    ) -> Result<(), JsValue> {
        self.session
            .set_cut(pieces, seed, use_parts, false)
            .map_err(err)
    }

    /// Sets simulation parameter `name` (see `parameter_table()`), in the unit the mode
    /// gives it: for the reference-size model in relative mode, SI for this model in absolute
    /// mode. An invalid value is rejected with the validation message and nothing changes.
    /// Resets the blast; re-cuts when the shell thickness changes.
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<(), JsValue> {
        self.session.set_param(name, value as f32).map_err(err)
    }

    /// The value of parameter `name` as set (see [`BlastView::set_param`]).
    pub fn param(&self, name: &str) -> Option<f64> {
        self.session.param(name).map(f64::from)
    }

    /// The value of parameter `name` the simulation uses for this model (SI; the ground as
    /// world y).
    pub fn effective_param(&self, name: &str) -> Option<f64> {
        self.session.effective_param(name).map(f64::from)
    }

    /// `"relative"` (parameters for the reference-size teapot, scaled to the model) or
    /// `"absolute"` (SI values used as they are). Switching keeps the blast the same: the
    /// values are converted.
    pub fn set_mode(&mut self, mode: &str) -> Result<(), JsValue> {
        let mode = ScaleMode::parse(mode)
            .ok_or_else(|| err(SessionError::unknown("mode", mode, "relative or absolute")))?;
        self.session.set_mode(mode).map_err(err)
    }

    /// The current mode, `"relative"` or `"absolute"`.
    pub fn mode(&self) -> String {
        self.session.settings().mode.name().into()
    }

    /// Declares the unit the model file was authored in (`m`, `cm`, `mm`, `in`) and re-cuts.
    pub fn set_units(&mut self, units: &str) -> Result<(), JsValue> {
        self.session.set_units(parse_units(units)?).map_err(err)
    }

    /// The declared unit of the model file.
    pub fn units(&self) -> String {
        self.session.settings().units.symbol().into()
    }

    /// How much slower than the teapot's this model's blast unfolds (√(L / L_ref)).
    pub fn model_time_scale(&self) -> f32 {
        self.session.scene().scale.time_scale()
    }

    /// Places the blast at a world point and resets.
    pub fn set_blast(&mut self, x: f32, y: f32, z: f32) -> Result<(), JsValue> {
        self.session.set_blast(Vec3::new(x, y, z)).map_err(err)
    }

    /// The blast point `[x, y, z]`.
    pub fn blast_point(&self) -> Vec<f32> {
        self.session.blast_point().to_array().to_vec()
    }

    /// Casts a ray through the canvas point (`x`, `y` in CSS pixels of a `w × h` canvas);
    /// when it hits the model, places the blast a little inside the surface and returns the
    /// point, else returns `undefined`.
    pub fn pick(&mut self, x: f32, y: f32, w: f32, h: f32) -> Option<Vec<f32>> {
        let p = self.session.pick(x, y, w, h)?;
        Some(p.to_array().to_vec())
    }

    /// Starts the blast (from the beginning if it already ran).
    pub fn detonate(&mut self) {
        self.session.detonate();
    }

    /// Puts every fragment back and waits for the next detonation.
    pub fn reset(&mut self) {
        self.session.reset();
    }

    /// Pauses or resumes the simulation (rendering goes on).
    pub fn set_paused(&mut self, paused: bool) {
        self.session.set_paused(paused);
    }

    /// Whether the simulation is paused.
    pub fn paused(&self) -> bool {
        self.session.run().paused
    }

    /// Whether the blast has been set off.
    pub fn detonated(&self) -> bool {
        self.session.run().detonated
    }

    /// One fixed step (τ), e.g. while paused.
    pub fn step_once(&mut self) {
        self.session.step_once();
    }

    /// Playback rate: simulated seconds per real second, in (0, 10⁴]; 1 is real time.
    /// Until set, the view plays at the model's own time scale, so that any model's blast
    /// unfolds on screen as the teapot's does ([`BlastView::model_time_scale`]).
    pub fn set_time_scale(&mut self, scale: f32) -> Result<(), JsValue> {
        self.session.set_time_scale(scale).map_err(err)
    }

    /// Plays at the model's own time scale again (the default).
    pub fn follow_model_time(&mut self) {
        self.session.follow_model_time();
    }

    /// The playback rate in force (simulated seconds per real second).
    pub fn time_scale(&self) -> f32 {
        self.session.time_scale()
    }

    /// Rotates the camera by a pointer drag of (`dx`, `dy`) CSS pixels.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.session.orbit(dx, dy);
    }

    /// Zooms by `factor` (> 1 moves away).
    pub fn zoom(&mut self, factor: f32) {
        self.session.zoom(factor);
    }

    /// Pans by a fraction of the view height.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        self.session.pan(dx, dy);
    }

    /// Goes back to the start view: the model at about a third of the height, room around it
    /// for the debris (and follows the blast from there, when that is on).
    pub fn frame_model(&mut self) {
        self.session.frame_model();
    }

    /// "Follow the blast" on or off: the view backs off smoothly as the debris spreads (never
    /// closer, at most twice the start distance) until the user moves the camera.
    pub fn set_follow(&mut self, on: bool) {
        self.session.set_follow(on);
    }

    /// Whether the view is following the blast now.
    pub fn following(&self) -> bool {
        self.session.follow().1
    }

    /// The camera now: `{ target: [x, y, z], yaw, pitch, distance, fovY }` (m, rad).
    pub fn camera(&self) -> JsValue {
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct Camera {
            target: [f32; 3],
            yaw: f32,
            pitch: f32,
            distance: f32,
            fov_y: f32,
        }
        let c = self.session.view().camera;
        to_js(&Camera {
            target: c.target.to_array(),
            yaw: c.yaw,
            pitch: c.pitch,
            distance: c.distance,
            fov_y: c.fov_y,
        })
    }

    /// Switches a display option: `"front"`, `"slice"`, `"arrows"`, `"cracks"` or `"ground"`.
    pub fn set_toggle(&mut self, name: &str, on: bool) -> Result<(), JsValue> {
        let toggle = Toggle::parse(name).ok_or_else(|| {
            err(SessionError::unknown(
                "display option",
                name,
                "front, slice, arrows, cracks or ground",
            ))
        })?;
        self.session.set_toggle(toggle, on);
        Ok(())
    }

    /// Advances the simulation by the time since the previous call (`now` in ms, e.g. the
    /// requestAnimationFrame timestamp) and draws a frame. While the GPU is lost
    /// ([`BlastView::gpu_lost`]) it does neither: the blast waits for the new context.
    ///
    /// # Errors
    /// The canvas could not provide a frame.
    pub fn frame(&mut self, now: f64) -> Result<(), JsValue> {
        let Some(gpu) = self.gpu.as_mut().filter(|g| !g.is_lost()) else {
            self.session.pause_clock();
            return Ok(());
        };
        let t0 = now_ms();
        self.session.tick(now);
        gpu.draw(&mut self.session)?;
        self.session.frame_took(now_ms() - t0);
        Ok(())
    }

    /// Statistics for the page: fps, ms per simulation step, ms per frame (CPU), moving /
    /// resting / total fragments, triangles, grid nodes, backend, adapter, frames drawn on
    /// this GPU context (a frame whose picture would not change is not drawn), time (s).
    pub fn stats(&self) -> JsValue {
        #[derive(Serialize)]
        struct WithGpu<'a> {
            #[serde(flatten)]
            stats: crate::session::Stats,
            backend: &'a str,
            adapter: &'a str,
            #[serde(rename = "framesDrawn")]
            frames_drawn: u64,
        }
        to_js(&WithGpu {
            stats: self.session.stats(),
            backend: &self.backend,
            adapter: &self.adapter,
            frames_drawn: self.gpu.as_ref().map_or(0, |g| g.frames_drawn),
        })
    }

    /// True once a detonated blast has come to rest: every fragment still or resting, or
    /// fallen 100 model diagonals below the model (out of view). Cheap enough to poll every
    /// frame.
    pub fn settled(&self) -> bool {
        self.session.settled()
    }

    /// The speed v(r) along +x from the blast point to the grid's edge, `samples` values
    /// (m/s), for the page's live plot.
    pub fn speed_profile(&self, samples: u32) -> Vec<f32> {
        self.session.speed_profile(samples)
    }

    /// Grid half extent (m): the x range of [`BlastView::speed_profile`].
    pub fn grid_extent(&self) -> f32 {
        self.session.grid_extent()
    }

    /// How many base-colour images the model's materials are drawn with (0 when none has
    /// one); the page decodes each and hands it back with [`BlastView::set_texture`].
    pub fn texture_count(&self) -> u32 {
        self.session.model().textures.images.len() as u32
    }

    /// Base-colour image `index` of the model, encoded (PNG/JPEG) as the file stores it.
    pub fn texture_bytes(&self, index: u32) -> Option<Vec<u8>> {
        let t = self.session.model().textures.images.get(index as usize)?;
        Some(t.bytes.clone())
    }

    /// The MIME type of [`BlastView::texture_bytes`] `index`.
    pub fn texture_mime(&self, index: u32) -> Option<String> {
        let t = self.session.model().textures.images.get(index as usize)?;
        Some(t.mime_type.clone())
    }

    /// The size, `[width, height]`, every decoded image is to be scaled to before
    /// [`BlastView::set_texture`], given the decoded sizes as `[w0, h0, w1, h1, …]`: the
    /// largest of each side within the device's limit, halved until all images together fit
    /// 64 MiB.
    pub fn texture_layer_size(&self, sizes: Vec<u32>) -> Vec<u32> {
        let max_side = self
            .gpu
            .as_ref()
            .map_or(MAX_TEXTURE_SIDE, Gpu::max_texture_side);
        let sizes: Vec<(u32, u32)> = sizes.chunks_exact(2).map(|s| (s[0], s[1])).collect();
        let (w, h) = crate::session::texture_layer_size(&sizes, max_side);
        vec![w, h]
    }

    /// Hands over decoded base-colour image `index` (RGBA8, `width × height`, the size
    /// [`BlastView::texture_layer_size`] gave). Returns false when the device cannot hold it
    /// or the arguments do not fit the model's images.
    pub fn set_texture(&mut self, index: u32, width: u32, height: u32, rgba: &[u8]) -> bool {
        self.gpu
            .as_mut()
            .is_some_and(|gpu| gpu.set_texture(&self.session, index, (width, height), rgba))
    }

    /// The scene as it is now (its fragments, settings and blast point), packed for the
    /// loading worker's [`crate::web::worker_bake`], which bakes it as an animated `.glb`: the
    /// view's own build holds no baker, and the view keeps running meanwhile.
    pub fn bake_request(&self) -> js_sys::Array {
        packed_to_js(self.session.request_bake().pack())
    }

    /// `{name, diagonal, timeScale, triangles, parts, fragments, requested, islands,
    /// warnings, texture}` of the scene.
    pub fn model_info(&self) -> JsValue {
        to_js(&self.session.model_info())
    }
}

fn unpack_request(request: &js_sys::Array) -> Result<CutRequest, JsValue> {
    let (request, _) = CutRequest::unpack(packed_from_js(&[request])?).map_err(err)?;
    Ok(request)
}

fn parse_units(units: &str) -> Result<Units, JsValue> {
    Units::parse(units).ok_or_else(|| {
        err(SessionError::unknown(
            "units",
            units,
            "one of m, cm, mm, in",
        ))
    })
}
