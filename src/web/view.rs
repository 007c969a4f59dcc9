//! The browser handle: one `#[wasm_bindgen]` type, [`BlastView`], that holds a [`Viewer`] (a
//! session and the canvas's screen) and only translates between JavaScript and it. Each
//! method's behaviour is documented on the `Session` or `Viewer` method it calls.

use glam::Vec3;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

use super::{err, now_ms, packed_from_js, packed_to_js, to_js, PackedParts};
use crate::screen::{Screen, Viewer};
use crate::session::{self, CutRequest, Session};
use crate::sim::Units;

/// The parameters the page can edit: an array of `{name, unit, min, max, doc, default,
/// range, exponent}` (slider range, default and accepted range at the reference size;
/// `exponent`: the value scales as λ^exponent with the model's size in relative mode).
#[wasm_bindgen]
pub fn parameter_table() -> JsValue {
    to_js(&session::param_rows())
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
    screen: Screen,
}

#[wasm_bindgen]
impl GpuContext {
    /// Opens `canvas` with `backend` (`"auto"`, `"webgpu"` or `"webgl"`). The WebGL2 build
    /// (`www/pkg`, the npm package's main module) draws with WebGL2 only: there `"auto"` is
    /// WebGL2 and `"webgpu"` is refused; the WebGPU build (`www/pkg-webgpu`, the package's
    /// `webgpu/blastfield.js`) has the same API. Rejects with a readable message when no
    /// adapter or device can be had.
    pub async fn create(canvas: HtmlCanvasElement, backend: String) -> Result<GpuContext, JsValue> {
        let screen = super::gpu::open(canvas, &backend).await?;
        Ok(GpuContext { screen })
    }
}

/// A cut from the loading worker, copied in by the page a slice at a time (a million-triangle
/// cut is about 200 MB): made with the `meta` bytes, then per section [`CutStage::section`]
/// and [`CutStage::append`] (yielding between slices), [`CutStage::check`] in tasks of its
/// own, and handed to [`BlastView::build_cut`] and [`BlastView::install_cut`].
#[wasm_bindgen]
pub struct CutStage(session::CutStage);

#[wasm_bindgen]
impl CutStage {
    /// A stage holding `meta` and no section yet.
    #[wasm_bindgen(constructor)]
    pub fn new(meta: &[u8]) -> CutStage {
        CutStage(session::CutStage::new(meta))
    }

    /// Starts the next section, of `len` words.
    pub fn section(&mut self, len: u32) {
        self.0.section(len);
    }

    /// Appends `words` to the section last started.
    pub fn append(&mut self, words: &[u32]) {
        self.0.append(words);
    }

    /// Reads and checks the next part of the cut; returns whether it is all read.
    ///
    /// # Errors
    /// A malformed cut.
    pub fn check(&mut self) -> Result<bool, JsValue> {
        self.0.check().map_err(err)
    }
}

/// One blast view on one canvas.
#[wasm_bindgen]
pub struct BlastView(Viewer);

#[wasm_bindgen]
impl BlastView {
    /// A view on `canvas` with the built-in teapot; `backend` as for [`GpuContext::create`].
    pub async fn create(canvas: HtmlCanvasElement, backend: String) -> Result<BlastView, JsValue> {
        Self::with_gpu(GpuContext::create(canvas, backend).await?)
    }

    /// A view with the built-in teapot on a context made by [`GpuContext::create`].
    ///
    /// # Errors
    /// Not expected (the teapot and the defaults are valid).
    pub fn with_gpu(context: GpuContext) -> Result<BlastView, JsValue> {
        let session = Session::new(now_ms).map_err(err)?;
        Ok(BlastView(Viewer::new(context.screen, session)))
    }

    /// A view with the built-in teapot shown whole, not cut yet: it draws at once, and a cut
    /// put in later ([`BlastView::cut_request`] with `"load"`) breaks it.
    ///
    /// # Errors
    /// Not expected (the teapot and the defaults are valid).
    pub fn with_gpu_whole(context: GpuContext) -> Result<BlastView, JsValue> {
        let session = Session::new_whole(now_ms).map_err(err)?;
        Ok(BlastView(Viewer::new(context.screen, session)))
    }

    /// Whether the model is shown whole, not cut yet ([`BlastView::with_gpu_whole`]).
    pub fn is_whole(&self) -> bool {
        self.0.session().is_whole()
    }

    /// Where the blast is stepped: `"auto"` (the default: in compute shaders on WebGPU, on
    /// the CPU on WebGL2), `"gpu"` (the same: WebGL2 has no compute) or `"cpu"`.
    ///
    /// # Errors
    /// Another name.
    pub fn set_solver(&mut self, name: &str) -> Result<(), JsValue> {
        self.0.set_solver(name).map_err(err)
    }

    /// The solver stepping the blast now: `"gpu"` or `"cpu"`.
    pub fn solver(&self) -> String {
        self.0.session().solver().name().into()
    }

    /// Steps the CPU solver in the step worker the page started for this view (`true`), or on
    /// the page's thread again (`false`: the worker failed or could not start; the blast
    /// replays here from its last whole state and goes on). The requests go out through
    /// [`BlastView::worker_messages`], the replies come in through [`BlastView::worker_reply`].
    pub fn use_worker(&mut self, on: bool) {
        self.0.use_worker(on);
    }

    /// Whether the CPU solver steps the blast on the page's thread with no step worker yet
    /// (cheap enough to ask every frame: the widget then starts one).
    pub fn wants_worker(&self) -> bool {
        self.0.wants_worker()
    }

    /// The requests for the step worker since the last call (after [`BlastView::frame`]): an
    /// array of packed messages, each an array of typed arrays to post with their buffers
    /// transferred.
    pub fn worker_messages(&mut self) -> js_sys::Array {
        self.0
            .worker_messages()
            .into_iter()
            .map(|m| JsValue::from(packed_to_js(m)))
            .collect()
    }

    /// A reply of the step worker (`StepWorker::handle`'s).
    ///
    /// # Errors
    /// A malformed reply, or one that does not fit the blast: stop the worker and call
    /// [`BlastView::use_worker`] with `false`.
    pub fn worker_reply(&mut self, reply: &js_sys::Array) -> Result<(), JsValue> {
        let packed = packed_from_js(&[reply])?;
        self.0.worker_reply(packed).map_err(err)
    }

    /// Whether the GPU device or WebGL context is lost: [`BlastView::frame`] draws nothing
    /// and the simulation waits until [`BlastView::restore_gpu`].
    pub fn gpu_lost(&self) -> bool {
        self.0.lost()
    }

    /// Tells the view its WebGL context was lost (the canvas's `webglcontextlost` event).
    pub fn mark_gpu_lost(&self) {
        if let Some(s) = self.0.screen() {
            s.mark_lost();
        }
    }

    /// Destroys the GPU device as a driver reset would, to test the recovery.
    pub fn lose_gpu_for_test(&self) {
        if let Some(s) = self.0.screen() {
            s.destroy_device();
        }
    }

    /// Gives the GPU side up (a view out of sight frees its context for others); the session
    /// stays, and [`BlastView::restore_gpu`] draws it again.
    pub fn release_gpu(&mut self) {
        self.0.release();
    }

    /// Goes on with the same simulation, camera and parameters on `context`. Returns whether
    /// the model has base-colour images to decode and hand back ([`BlastView::set_texture`]).
    pub fn restore_gpu(&mut self, context: GpuContext) -> bool {
        self.0.restore(context.screen)
    }

    /// Whether the current cut is on the GPU in full, so the next frame drawn shows it (a large
    /// one is uploaded over several frames); also true while the view has no GPU side.
    pub fn model_ready(&self) -> bool {
        self.0.model_ready()
    }

    /// `"webgpu"` or `"webgl"`.
    pub fn backend(&self) -> String {
        self.0.backend().into()
    }

    /// The adapter's name and driver, as the browser reports them.
    pub fn adapter(&self) -> String {
        self.0.adapter().into()
    }

    /// Resizes the drawing buffer to `width × height` device pixels, clamped to the device's
    /// largest texture; returns the size used as `[width, height]`.
    pub fn resize(&mut self, width: u32, height: u32) -> Vec<u32> {
        let (w, h) = self.0.resize(width, height);
        vec![w, h]
    }

    /// Loads the built-in teapot and cuts it with the current fragment settings.
    pub fn load_teapot(&mut self) -> Result<JsValue, JsValue> {
        let info = self.0.session_mut().load_teapot().map_err(err)?;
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
        let s = self.0.session_mut();
        s.set_cut(pieces, seed, use_parts, true).map_err(err)?;
        Ok(to_js(&s.model_info()))
    }

    /// The request for a cut made in the loading worker (`worker_cut`), packed for
    /// `postMessage`: `action` `"load"`, `"cut"` (into `pieces` with `seed`, or the model's
    /// parts) or `"units"`. [`BlastView::install_cut`] puts the result in place.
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
        let cut = (pieces, seed, use_parts);
        let request = self.0.session().request_named(action, cut, units);
        Ok(packed_to_js(request.map_err(err)?.pack()))
    }

    /// The packed request for setting parameter `name` to `value` when that re-cuts (the
    /// shell thickness); `null` when it does not (call [`BlastView::set_param`]).
    ///
    /// # Errors
    /// An unknown name or a value out of range.
    pub fn param_request(&self, name: &str, value: f64) -> Result<Option<js_sys::Array>, JsValue> {
        let request = self.0.session().request_param(name, value as f32);
        Ok(request.map_err(err)?.map(|r| packed_to_js(r.pack())))
    }

    /// The view's model, packed for a loading worker that holds none (after it was restarted).
    pub fn packed_model(&self) -> js_sys::Array {
        packed_to_js(session::pack_model(self.0.session().model()))
    }

    /// Simulates the checked cut in `stage` for `request`, changing nothing yet (a task of its
    /// own before [`BlastView::install_cut`]).
    ///
    /// # Errors
    /// A malformed request or cut, or one that does not fit the request's settings.
    pub fn build_cut(&self, request: &js_sys::Array, stage: &mut CutStage) -> Result<(), JsValue> {
        let request = unpack_request(request)?;
        self.0
            .session()
            .build_staged(&request, &mut stage.0)
            .map_err(err)
    }

    /// Puts a cut made in the loading worker for `request` in place, as the action done here
    /// would have; returns the model info. The scene is unchanged when it fails.
    ///
    /// # Errors
    /// A malformed request or cut, or one that does not fit the request's settings.
    pub fn install_cut(
        &mut self,
        request: &js_sys::Array,
        stage: CutStage,
    ) -> Result<JsValue, JsValue> {
        let request = unpack_request(request)?;
        let info = self.0.session_mut().install_staged(&request, stage.0);
        Ok(to_js(&info.map_err(err)?))
    }

    /// Whether the model is already cut into `pieces` with `seed` (or into its parts).
    pub fn is_cut_as(&self, pieces: u32, seed: u32, use_parts: bool) -> bool {
        self.0.session().is_cut_as(pieces, seed, use_parts)
    }

    /// Sets how the next loaded model is cut without re-cutting the current one.
    pub fn configure_cut(
        &mut self,
        pieces: u32,
        seed: u32,
        use_parts: bool,
    ) -> Result<(), JsValue> {
        let s = self.0.session_mut();
        s.set_cut(pieces, seed, use_parts, false).map_err(err)
    }

    /// Sets simulation parameter `name` (see `parameter_table()`) in the mode's unit;
    /// an invalid value is rejected with the validation message and nothing changes.
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<(), JsValue> {
        self.0
            .session_mut()
            .set_param(name, value as f32)
            .map_err(err)
    }

    /// The value of parameter `name` as set.
    pub fn param(&self, name: &str) -> Option<f64> {
        self.0.session().param(name).map(f64::from)
    }

    /// The value of parameter `name` the simulation uses for this model (SI).
    pub fn effective_param(&self, name: &str) -> Option<f64> {
        self.0.session().effective_param(name).map(f64::from)
    }

    /// `"relative"` or `"absolute"`; switching keeps the blast the same.
    pub fn set_mode(&mut self, mode: &str) -> Result<(), JsValue> {
        let mode = session::mode_named(mode).map_err(err)?;
        self.0.session_mut().set_mode(mode).map_err(err)
    }

    /// The current mode.
    pub fn mode(&self) -> String {
        self.0.session().settings().mode.name().into()
    }

    /// Declares the unit the model file was authored in (`m`, `cm`, `mm`, `in`) and re-cuts.
    pub fn set_units(&mut self, units: &str) -> Result<(), JsValue> {
        let units = session::units_named(units).map_err(err)?;
        self.0.session_mut().set_units(units).map_err(err)
    }

    /// The declared unit of the model file.
    pub fn units(&self) -> String {
        self.0.session().settings().units.symbol().into()
    }

    /// How much slower than the teapot's this model's blast unfolds (√(L / L_ref)).
    pub fn model_time_scale(&self) -> f32 {
        self.0.session().scene().scale.time_scale()
    }

    /// Places the blast at a world point and resets.
    pub fn set_blast(&mut self, x: f32, y: f32, z: f32) -> Result<(), JsValue> {
        self.0
            .session_mut()
            .set_blast(Vec3::new(x, y, z))
            .map_err(err)
    }

    /// The blast point `[x, y, z]`.
    pub fn blast_point(&self) -> Vec<f32> {
        self.0.session().blast_point().to_array().to_vec()
    }

    /// Places the blast where a ray through canvas point (`x`, `y` CSS pixels of `w × h`)
    /// hits the model, a little inside; returns the point, or `undefined` on a miss.
    pub fn pick(&mut self, x: f32, y: f32, w: f32, h: f32) -> Option<Vec<f32>> {
        let p = self.0.session_mut().pick(x, y, w, h)?;
        Some(p.to_array().to_vec())
    }

    /// Starts the blast (from the beginning if it already ran).
    pub fn detonate(&mut self) {
        self.0.session_mut().detonate();
    }

    /// Puts every fragment back and waits for the next detonation.
    pub fn reset(&mut self) {
        self.0.session_mut().reset();
    }

    /// Pauses or resumes the simulation (rendering goes on).
    pub fn set_paused(&mut self, paused: bool) {
        self.0.session_mut().set_paused(paused);
    }

    /// Whether the simulation is paused.
    pub fn paused(&self) -> bool {
        self.0.session().run().paused
    }

    /// Whether the blast has been set off.
    pub fn detonated(&self) -> bool {
        self.0.session().run().detonated
    }

    /// One fixed step (τ), e.g. while paused.
    pub fn step_once(&mut self) {
        self.0.session_mut().step_once();
    }

    /// Playback rate: simulated seconds per real second, in (0, 10⁴]; until set, the model's
    /// own time scale ([`BlastView::model_time_scale`]).
    pub fn set_time_scale(&mut self, scale: f32) -> Result<(), JsValue> {
        self.0.session_mut().set_time_scale(scale).map_err(err)
    }

    /// Plays at the model's own time scale again (the default).
    pub fn follow_model_time(&mut self) {
        self.0.session_mut().follow_model_time();
    }

    /// The playback rate in force.
    pub fn time_scale(&self) -> f32 {
        self.0.session().time_scale()
    }

    /// Rotates the camera by a pointer drag of (`dx`, `dy`) CSS pixels.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.0.session_mut().orbit(dx, dy);
    }

    /// Zooms by `factor` (> 1 moves away).
    pub fn zoom(&mut self, factor: f32) {
        self.0.session_mut().zoom(factor);
    }

    /// Pans by a fraction of the view height.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        self.0.session_mut().pan(dx, dy);
    }

    /// Goes back to the start view (and follows the blast from there, when that is on).
    pub fn frame_model(&mut self) {
        self.0.session_mut().frame_model();
    }

    /// "Follow the blast" on or off: the view backs off as the debris spreads until the user
    /// moves the camera.
    pub fn set_follow(&mut self, on: bool) {
        self.0.session_mut().set_follow(on);
    }

    /// Whether the view is following the blast now.
    pub fn following(&self) -> bool {
        self.0.session().follow().1
    }

    /// The camera now: `{ target: [x, y, z], yaw, pitch, distance, fovY }` (m, rad).
    pub fn camera(&self) -> JsValue {
        to_js(&self.0.session().camera_info())
    }

    /// For tests: `false` draws every frame as a build that never records the effects (the
    /// flash, fireballs, smoke and dust) would, whatever `show` lists; the end-to-end tests
    /// check that a view with `flash` and `smoke` hidden draws exactly that.
    pub fn record_effects(&mut self, on: bool) {
        if let Some(s) = self.0.screen_mut() {
            s.record_effects = on;
            s.renderer.forget_drawn();
        }
    }

    /// Switches a display option: `"front"`, `"slice"`, `"arrows"`, `"cracks"`, `"ground"`,
    /// `"flash"` or `"smoke"`.
    pub fn set_toggle(&mut self, name: &str, on: bool) -> Result<(), JsValue> {
        self.0.session_mut().set_toggle_named(name, on).map_err(err)
    }

    /// Advances the simulation by the time since the previous call (`now` in ms, e.g. the
    /// requestAnimationFrame timestamp) and draws a frame; while the GPU is lost it does
    /// neither.
    ///
    /// # Errors
    /// The canvas could not provide a frame.
    pub fn frame(&mut self, now: f64) -> Result<(), JsValue> {
        self.0.frame(now).map_err(err)
    }

    /// Statistics for the page: fps, ms per simulation step, ms per frame (CPU), moving /
    /// resting / total fragments, triangles, grid nodes, backend, adapter, frames drawn on
    /// this GPU context (a frame whose picture would not change is not drawn), time (s).
    pub fn stats(&self) -> JsValue {
        to_js(&self.0.stats())
    }

    /// True once a detonated blast has come to rest (cheap enough to poll every frame).
    pub fn settled(&self) -> bool {
        self.0.session().settled()
    }

    /// The speed v(r) along +x from the blast point to the grid's edge, `samples` values (m/s).
    pub fn speed_profile(&self, samples: u32) -> Vec<f32> {
        self.0.session().speed_profile(samples)
    }

    /// Grid half extent (m): the x range of [`BlastView::speed_profile`].
    pub fn grid_extent(&self) -> f32 {
        self.0.session().grid_extent()
    }

    /// How many base-colour images the model's materials are drawn with; the page decodes
    /// each and hands it back with [`BlastView::set_texture`].
    pub fn texture_count(&self) -> u32 {
        self.0.session().model().textures.images.len() as u32
    }

    /// Base-colour image `index` of the model, encoded (PNG/JPEG) as the file stores it.
    pub fn texture_bytes(&self, index: u32) -> Option<Vec<u8>> {
        self.image(index).map(|t| t.bytes.clone())
    }

    /// The MIME type of [`BlastView::texture_bytes`] `index`.
    pub fn texture_mime(&self, index: u32) -> Option<String> {
        self.image(index).map(|t| t.mime_type.clone())
    }

    /// The size, `[width, height]`, every decoded image is to be scaled to, given the decoded
    /// sizes as `[w0, h0, w1, h1, …]`: the largest of each side within the device's limit,
    /// halved until all images together fit 64 MiB.
    pub fn texture_layer_size(&self, sizes: Vec<u32>) -> Vec<u32> {
        let sizes: Vec<(u32, u32)> = sizes.chunks_exact(2).map(|s| (s[0], s[1])).collect();
        let (w, h) = self.0.texture_layer_size(&sizes);
        vec![w, h]
    }

    /// Hands over decoded base-colour image `index` (RGBA8, `width × height`, the size
    /// [`BlastView::texture_layer_size`] gave); false when the device cannot hold it or the
    /// arguments do not fit the model's images.
    pub fn set_texture(&mut self, index: u32, width: u32, height: u32, rgba: &[u8]) -> bool {
        self.0.set_texture(index, (width, height), rgba)
    }

    /// The scene as it is now, packed for the loading worker's [`crate::web::worker_bake`]
    /// (the view's own build holds no baker, and the view keeps running meanwhile).
    pub fn bake_request(&self) -> js_sys::Array {
        packed_to_js(self.0.session().pack_bake())
    }

    /// [`BlastView::bake_request`] a part at a time: the scene is packed now (one copy of the
    /// cut), and each [`PackedParts::next`] copies one part into JavaScript, so the page can
    /// yield between them.
    pub fn bake_parts(&self) -> PackedParts {
        PackedParts::new(self.0.session().pack_bake())
    }

    /// `{name, diagonal, timeScale, triangles, parts, fragments, requested, islands,
    /// warnings, texture}` of the scene.
    pub fn model_info(&self) -> JsValue {
        to_js(&self.0.session().model_info())
    }
}

impl BlastView {
    /// The model's base-colour image `index`, as the file stores it.
    fn image(&self, index: u32) -> Option<&crate::model::Texture> {
        self.0.session().model().textures.images.get(index as usize)
    }
}

fn unpack_request(request: &js_sys::Array) -> Result<CutRequest, JsValue> {
    let (request, _) = CutRequest::unpack(packed_from_js(&[request])?).map_err(err)?;
    Ok(request)
}
