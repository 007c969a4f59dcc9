//! One blast view's state and every action a user takes on it, with no GPU and no browser:
//! the model, its cut, the parameters, the blast point, the run (detonated, paused, playback
//! rate, the fixed-step clock), the camera and display options, timing, picking and baking.
//!
//! The browser handle (`web::BlastView`) owns a `Session` and a renderer and only translates
//! between JavaScript and them; the command-line tool builds its scenes and bakes through a
//! `Session` too; `tests/session.rs` drives one through what the page does.
//!
//! Every action that fails leaves the session as it was: a new model, cut or parameter set is
//! built completely before it replaces the old one.
//!
//! ```
//! use blastfield::{session::{monotonic_ms, Session}, view::Toggle};
//!
//! let mut s = Session::new(monotonic_ms)?; // the teapot, 86 pieces, default parameters
//! s.set_param("u", 150.0)?;                // rejected with a message when out of range
//! assert!(s.set_param("u", -1.0).is_err());
//! s.set_toggle(Toggle::Front, true);
//! s.detonate();
//! for frame in 0..60 {
//!     s.tick(frame as f64 * 1000.0 / 60.0); // real ms → fixed steps at the model's time scale
//! }
//! assert!(s.stats().moving > 0);
//! let (glb, _) = s.bake(&Default::default())?; // 3 s at 30 fps, animated glTF
//! assert_eq!(&glb[..4], b"glTF");
//! # Ok::<(), blastfield::session::SessionError>(())
//! ```

pub mod actions;
mod model;
mod offload;
mod pick;
mod solver;
mod stats;
mod timing;
pub mod wire;

use std::fmt;

use glam::Vec3;

pub use model::{
    texture_layer_size, BaseTextures, Model, MAX_FILE_BYTES, MAX_TEXTURES, TEXTURE_BUDGET_BYTES,
};
pub use offload::{
    pack_model, run_bake, run_cut, BakeRequest, BuiltCut, CutError, CutReading, CutRequest,
    CutResult, Cutter, Job, Source,
};
pub use pick::{pick, Hit};
pub use solver::Solver;
pub use stats::{ModelInfo, Stats};
pub use timing::{Smoothed, Timing, MAX_FRAME_SECONDS};

use crate::bake::{self, BakeError, BakeOptions, BakeStats};
use crate::camera::OrbitCamera;
use crate::fracture::{FractureError, FractureParams, Fractured, MAX_PIECES};
use crate::model::{LoadError, Resources};
use crate::scene::{Broken, Scene, SceneError, Settings};
use crate::sim::{BlastSpec, FragmentState, ParamError, ScaleMode, Units};
use crate::view::{Toggle, View};

/// Milliseconds on a monotonic clock; the session times its cuts, steps and frames with it
/// (`performance.now()` in the browser, [`monotonic_ms`] natively).
pub type Clock = fn() -> f64;

/// Milliseconds since the first call, from [`std::time::Instant`]: the clock for native
/// sessions. Not for the browser, where `Instant` panics: give the session
/// `performance.now()` there (the web handle does).
pub fn monotonic_ms() -> f64 {
    use std::sync::OnceLock;
    use std::time::Instant;
    static START: OnceLock<Instant> = OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64() * 1e3
}

/// A detonated blast counts as settled once every fragment is at rest or has fallen this many
/// model diagonals below the model (out of any view).
pub const OUT_OF_VIEW_DIAGONALS: f32 = 100.0;

/// The largest playback rate (simulated seconds per real second).
pub const MAX_TIME_SCALE: f32 = 1e4;

/// How far behind the surface a picked blast point sits, as a fraction of the model's
/// bounding radius: inside a shell model, near its wall, as in the paper.
pub const PICK_DEPTH: f32 = 0.08;

/// Why an action was refused. `Display` gives a message for the user.
#[derive(Clone, Debug, PartialEq)]
pub enum SessionError {
    /// A file above [`MAX_FILE_BYTES`].
    FileTooLarge {
        /// The file's name.
        name: String,
        /// Its size.
        bytes: usize,
    },
    /// The loader rejected a file.
    Load {
        /// The file's name.
        name: String,
        /// Why.
        error: LoadError,
    },
    /// The model could not be cut or simulated.
    Scene {
        /// The model's name.
        name: String,
        /// Why.
        error: SceneError,
    },
    /// The cut settings are out of range.
    Cut(FractureError),
    /// A parameter value out of range, or an unknown parameter.
    Param(ParamError),
    /// The blast point is not three finite numbers.
    BlastPoint,
    /// A playback rate outside (0, [`MAX_TIME_SCALE`]].
    TimeScale(f32),
    /// The bake options are out of range.
    Bake(BakeError),
    /// A cut made elsewhere came back damaged.
    Malformed(wire::WireError),
    /// A state read back from the GPU that does not fit the session's simulation.
    Checkpoint {
        /// Why.
        message: String,
    },
    /// A name that is not one of the choices (a mode, a unit, a display option).
    Unknown {
        /// What was named.
        what: &'static str,
        /// The name given.
        given: String,
        /// The choices, in words.
        choices: &'static str,
    },
}

impl fmt::Display for SessionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::FileTooLarge { name, bytes } => write!(
                f,
                "{name} is {} MB; the page accepts files up to {} MB",
                bytes >> 20,
                MAX_FILE_BYTES >> 20
            ),
            Self::Load { name, error } => write!(f, "{name}: {error}"),
            Self::Scene { name, error } => write!(f, "{name}: {error}"),
            Self::Cut(e) => e.fmt(f),
            Self::Param(e) => e.fmt(f),
            Self::BlastPoint => f.write_str("the blast point must be three finite numbers"),
            Self::TimeScale(s) => write!(f, "time scale {s} must be in (0, {MAX_TIME_SCALE}]"),
            Self::Bake(e) => e.fmt(f),
            Self::Malformed(e) => e.fmt(f),
            Self::Checkpoint { message } => write!(f, "the GPU's state: {message}"),
            Self::Unknown {
                what,
                given,
                choices,
            } => write!(f, "{what} `{given}`: use {choices}"),
        }
    }
}

impl std::error::Error for SessionError {}

impl SessionError {
    /// `given` is not one of the `choices` for `what`.
    pub fn unknown(what: &'static str, given: &str, choices: &'static str) -> Self {
        Self::Unknown {
            what,
            given: given.to_owned(),
            choices,
        }
    }
}

/// How fast the simulation plays.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Playback {
    /// At the model's own time scale ([`crate::sim::ModelScale::time_scale`]), so that any
    /// model's blast unfolds on screen at the teapot's pace.
    #[default]
    ModelTime,
    /// At this many simulated seconds per real second (1: real time).
    Rate(f32),
}

/// Where the blast stands.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Run {
    /// Set off, and not reset since.
    pub detonated: bool,
    /// The simulation waits (drawing goes on).
    pub paused: bool,
    /// The playback rate.
    pub playback: Playback,
}

/// Counters that change when the model or the cut does: a renderer re-uploads its mesh when
/// `cut` changes and drops its base texture when `model` does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Revision {
    /// A new model was loaded.
    pub model: u64,
    /// A new cut (new model, pieces, seed, units or shell thickness).
    pub cut: u64,
}

/// One blast view's state (see the module docs).
#[derive(Clone)]
pub struct Session {
    model: Model,
    cut: FractureParams,
    settings: Settings,
    scene: Scene,
    view: View,
    aspect: f32,
    run: Run,
    timing: Timing,
    clock: Clock,
    revision: Revision,
    /// The model is shown whole ([`Session::open_whole`]) and not cut yet.
    whole: bool,
    /// The solver, and what the GPU solver has been asked for.
    lead: solver::Lead,
    /// "Follow the blast": the view the camera backs off from as the debris spreads
    /// ([`OrbitCamera::following`]), while the setting is on and the user has not moved the
    /// camera since the view was framed.
    follow: Follow,
}

/// The follow-the-blast setting and the view it backs off from.
#[derive(Clone, Copy, Debug)]
struct Follow {
    /// The setting (on by default).
    on: bool,
    /// The framed view it follows from; `None` once the user moved the camera.
    from: Option<OrbitCamera>,
}

impl Session {
    /// A session on the built-in teapot with the default cut and settings.
    ///
    /// # Errors
    /// None in practice (the teapot and the defaults are valid); typed for the general case.
    pub fn new(clock: Clock) -> Result<Self, SessionError> {
        Self::open(
            Model::teapot(),
            FractureParams::default(),
            Settings::default(),
            clock,
        )
    }

    /// [`Session::new`]'s teapot shown whole, not cut yet ([`Session::open_whole`]).
    ///
    /// # Errors
    /// As [`Session::new`].
    pub fn new_whole(clock: Clock) -> Result<Self, SessionError> {
        Self::open_whole(
            Model::teapot(),
            FractureParams::default(),
            Settings::default(),
            clock,
        )
    }

    /// A session on `model`, cut with `cut` (its thickness is the parameters'), simulated with
    /// `settings`, the blast at the default point.
    ///
    /// # Errors
    /// The model cannot be cut or the settings are rejected.
    pub fn open(
        model: Model,
        cut: FractureParams,
        settings: Settings,
        clock: Clock,
    ) -> Result<Self, SessionError> {
        let (scene, cut_ms) = build(&model, &cut, &settings, &[], clock)?;
        Ok(Self::with_scene(model, cut, settings, scene, cut_ms, clock))
    }

    /// A session on `model` shown whole, not cut yet ([`Broken::whole`]: a fraction of a
    /// cut's time), so that a view can draw it at once and have it cut elsewhere; `cut` and
    /// `settings` are what it is to be cut and simulated with. It simulates like any scene,
    /// but [`Session::is_cut_as`] is false until a cut is put in ([`Session::install_cut`],
    /// [`Session::set_cut`] with `recut`, a load). A new unit or shell thickness meanwhile
    /// rebuilds it whole, as the cut to come takes them from the settings.
    ///
    /// # Errors
    /// As [`Session::open`].
    pub fn open_whole(
        model: Model,
        cut: FractureParams,
        settings: Settings,
        clock: Clock,
    ) -> Result<Self, SessionError> {
        let (scene, ms) = build_whole(&model, &settings, &[], clock)?;
        let mut session = Self::with_scene(model, cut, settings, scene, ms, clock);
        session.whole = true;
        Ok(session)
    }

    /// Whether the model is shown whole, not cut yet ([`Session::open_whole`]).
    pub fn is_whole(&self) -> bool {
        self.whole
    }

    fn with_scene(
        model: Model,
        cut: FractureParams,
        settings: Settings,
        scene: Scene,
        cut_ms: f64,
        clock: Clock,
    ) -> Self {
        let mut timing = Timing::default();
        timing.cut_ms = cut_ms;
        let aspect = 16.0 / 9.0;
        let scene_start = scene.start_camera().widened_for(aspect);
        Self {
            view: View::start(&scene, aspect),
            model,
            cut,
            settings,
            scene,
            aspect,
            run: Run::default(),
            timing,
            clock,
            revision: Revision::default(),
            whole: false,
            lead: solver::Lead::default(),
            follow: Follow {
                on: true,
                from: Some(scene_start),
            },
        }
    }

    // ---- model and cut ------------------------------------------------------------------

    /// Replaces the model (default blast point, start view); the old one stays when `model`
    /// cannot be cut.
    ///
    /// # Errors
    /// As [`Session::open`].
    pub fn load(&mut self, model: Model) -> Result<ModelInfo, SessionError> {
        let (scene, ms) = build(&model, &self.cut, &self.settings, &[], self.clock)?;
        self.timing.cut_ms = ms;
        self.model = model;
        self.revision.model += 1;
        self.install(scene, true);
        Ok(self.model_info())
    }

    /// Loads the built-in teapot.
    ///
    /// # Errors
    /// As [`Session::load`].
    pub fn load_teapot(&mut self) -> Result<ModelInfo, SessionError> {
        self.load(Model::teapot())
    }

    /// Loads a `.glb`/`.gltf` called `name` from `bytes` (external files from `resources`).
    ///
    /// # Errors
    /// As [`Model::from_gltf`] and [`Session::load`].
    pub fn load_gltf(
        &mut self,
        name: &str,
        bytes: &[u8],
        resources: &dyn Resources,
    ) -> Result<ModelInfo, SessionError> {
        self.load(Model::from_gltf(name, bytes, resources)?)
    }

    /// Whether the model is cut as [`Session::set_cut`] with these values would cut it.
    pub fn is_cut_as(&self, pieces: u32, seed: u32, use_parts: bool) -> bool {
        let c = &self.cut;
        !self.whole
            && c.use_parts == use_parts
            && (use_parts || (c.pieces == pieces && c.seed == u64::from(seed)))
    }

    /// Sets the cut: `pieces` cells from `seed`, or one fragment per part of the model when
    /// `use_parts`. Re-cuts the model now when `recut`, else keeps it for the next model.
    ///
    /// # Errors
    /// A piece count outside 1..=[`MAX_PIECES`] (or above this model's limit when re-cutting);
    /// nothing changes then.
    pub fn set_cut(
        &mut self,
        pieces: u32,
        seed: u32,
        use_parts: bool,
        recut: bool,
    ) -> Result<(), SessionError> {
        if !use_parts && !(1..=MAX_PIECES).contains(&pieces) {
            return Err(SessionError::Cut(FractureError::Pieces {
                requested: pieces,
                max: MAX_PIECES,
            }));
        }
        let cut = FractureParams {
            pieces,
            seed: u64::from(seed),
            use_parts,
            ..self.cut.clone()
        };
        if recut {
            self.rebuild(cut, self.settings.clone(), &self.blasts())
        } else {
            self.cut = cut;
            Ok(())
        }
    }

    /// Declares the unit the model file was authored in and re-cuts (a model in other units
    /// is another size: default blast point and start view).
    ///
    /// # Errors
    /// The model cannot be cut at that size; nothing changes then.
    pub fn set_units(&mut self, units: Units) -> Result<(), SessionError> {
        let next = Settings {
            units,
            ..self.settings.clone()
        };
        let (scene, ms) = self.build_as_now(&self.cut, &next, &[])?;
        self.timing.cut_ms = ms;
        self.settings = next;
        self.install_as_now(scene, true);
        Ok(())
    }

    // ---- parameters ---------------------------------------------------------------------

    /// Sets parameter `name` in the unit the mode gives it (the reference model's in relative
    /// mode, SI for this model in absolute mode). Resets the blast; re-cuts when the shell
    /// thickness changes.
    ///
    /// # Errors
    /// An unknown name or a value out of range; nothing changes then.
    pub fn set_param(&mut self, name: &str, value: f32) -> Result<(), SessionError> {
        let mut next = self.settings.clone();
        next.set(name, value, &self.scene.scale)
            .map_err(SessionError::Param)?;
        self.apply(next)
    }

    /// Parameter `name` as set.
    pub fn param(&self, name: &str) -> Option<f32> {
        self.settings.params.get(name)
    }

    /// Parameter `name` as the simulation uses it for this model (SI; the ground as world y).
    pub fn effective_param(&self, name: &str) -> Option<f32> {
        self.scene.sim.params().get(name)
    }

    /// Switches between relative and absolute values; the values are converted, so the blast
    /// stays the same.
    ///
    /// # Errors
    /// The converted values are rejected (not expected: they describe the same blast).
    pub fn set_mode(&mut self, mode: ScaleMode) -> Result<(), SessionError> {
        let params = self
            .scene
            .scale
            .convert(&self.settings.params, self.settings.mode, mode);
        self.apply(Settings {
            params,
            mode,
            ..self.settings.clone()
        })
    }

    // ---- the blast ----------------------------------------------------------------------

    /// Places the blast at world point `p` (m) and resets.
    ///
    /// # Errors
    /// A point that is not finite, or one the simulation rejects.
    pub fn set_blast(&mut self, p: Vec3) -> Result<(), SessionError> {
        if !p.is_finite() {
            return Err(SessionError::BlastPoint);
        }
        self.scene
            .resimulate(&self.settings, &[BlastSpec::at(p)])
            .map_err(|e| self.scene_error(e))?;
        self.run.detonated = false;
        Ok(())
    }

    /// The blast point (world, m).
    pub fn blast_point(&self) -> Vec3 {
        self.scene.sim.blast(0).point
    }

    /// Casts a ray through canvas point (`x`, `y`) of a `width × height` canvas; when it hits
    /// the model, places the blast [`PICK_DEPTH`] behind the surface and returns the point.
    pub fn pick(&mut self, x: f32, y: f32, width: f32, height: f32) -> Option<Vec3> {
        if !(width > 0.0 && height > 0.0) {
            return None;
        }
        let (ndc_x, ndc_y) = (2.0 * x / width - 1.0, 1.0 - 2.0 * y / height);
        let (origin, dir) = self.view.camera.ray(ndc_x, ndc_y, width / height);
        let hit = pick(&self.scene.fractured, origin, dir)?;
        let inside = hit.point + dir * PICK_DEPTH * self.scene.bounds.radius();
        self.set_blast(inside).ok()?;
        Some(inside)
    }

    /// Starts the blast (from the beginning if it already ran).
    pub fn detonate(&mut self) {
        if self.run.detonated {
            self.scene.sim.reset();
        }
        self.run.detonated = true;
        self.run.paused = false;
        self.follow_debris();
    }

    /// Puts every fragment back and waits for the next detonation.
    pub fn reset(&mut self) {
        self.scene.sim.reset();
        self.run.detonated = false;
        self.follow_debris();
    }

    /// Pauses or resumes the simulation.
    pub fn set_paused(&mut self, paused: bool) {
        self.run.paused = paused;
    }

    /// One fixed step (τ), e.g. while paused; counts as detonated.
    pub fn step_once(&mut self) {
        self.run.detonated = true;
        if self.lead.solver == Solver::Gpu {
            self.ask_gpu(1);
            return;
        }
        let t0 = self.now();
        self.scene.sim.step();
        self.timing.step_ms.set(self.now() - t0);
        self.follow_debris();
    }

    /// Plays at `rate` simulated seconds per real second.
    ///
    /// # Errors
    /// A rate outside (0, [`MAX_TIME_SCALE`]].
    pub fn set_time_scale(&mut self, rate: f32) -> Result<(), SessionError> {
        if !(rate > 0.0 && rate <= MAX_TIME_SCALE) {
            return Err(SessionError::TimeScale(rate));
        }
        self.run.playback = Playback::Rate(rate);
        Ok(())
    }

    /// Plays at the model's own time scale again (the default).
    pub fn follow_model_time(&mut self) {
        self.run.playback = Playback::ModelTime;
    }

    /// The playback rate in force (simulated seconds per real second).
    pub fn time_scale(&self) -> f32 {
        match self.run.playback {
            Playback::ModelTime => self.scene.scale.time_scale(),
            Playback::Rate(r) => r,
        }
    }

    /// Advances the simulation by the real time since the previous frame (`now` in ms, e.g.
    /// the `requestAnimationFrame` timestamp) × the playback rate, in fixed steps; returns
    /// the steps taken.
    pub fn tick(&mut self, now: f64) -> u32 {
        let dt = self.timing.frame_at(now);
        if !self.run.detonated || self.run.paused {
            return 0;
        }
        let dt = dt as f32 * self.time_scale();
        if self.lead.solver == Solver::Gpu {
            let steps = self.scene.sim.steps_due(dt);
            self.ask_gpu(steps);
            return steps;
        }
        let t0 = self.now();
        let steps = self.scene.sim.advance(dt);
        let ms = self.now() - t0;
        self.timing.steps_took(steps, ms);
        self.follow_debris();
        steps
    }

    /// Stops the frame clock: the next [`Session::tick`] advances nothing, so a view that
    /// stopped drawing for a while (a lost GPU) resumes where it stood.
    pub fn pause_clock(&mut self) {
        self.timing.forget_last_frame();
    }

    /// Records that a whole frame (simulation and drawing) took `ms`.
    pub fn frame_took(&mut self, ms: f64) {
        self.timing.frame_ms.add(ms);
    }

    /// True once a detonated blast has come to rest: every fragment still or resting, or
    /// fallen [`OUT_OF_VIEW_DIAGONALS`] below the model.
    pub fn settled(&self) -> bool {
        let floor = self.scene.bounds.min.y - OUT_OF_VIEW_DIAGONALS * self.scene.scale.diagonal;
        self.run.detonated && self.scene.sim.settled(floor)
    }

    // ---- the view -----------------------------------------------------------------------

    /// Tells the session the drawing's width / height (for framing and picking).
    pub fn set_aspect(&mut self, aspect: f32) {
        if aspect.is_finite() && aspect > 0.0 {
            self.aspect = aspect;
        }
    }

    /// Rotates the camera by a pointer drag of (`dx`, `dy`) CSS pixels (and stops following
    /// the blast until the view is framed again).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.follow.from = None;
        self.view.camera.orbit(dx, dy, 0.008);
    }

    /// Zooms by `factor` (> 1 moves away); stops following the blast.
    pub fn zoom(&mut self, factor: f32) {
        self.follow.from = None;
        self.view.camera.zoom(factor);
    }

    /// Pans by a fraction of the view height; stops following the blast.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        self.follow.from = None;
        self.view.camera.pan(dx, dy);
    }

    /// Back to the start view: the model at about a third of the height, room for the debris;
    /// the view follows the blast from there again (when that is on).
    pub fn frame_model(&mut self) {
        let start = self.scene.start_camera().widened_for(self.aspect);
        self.follow.from = Some(start);
        self.view.camera = start;
        self.follow_debris();
    }

    /// "Follow the blast" on or off: on, the view backs off smoothly as the debris spreads
    /// (never closer, at most twice the start distance; [`OrbitCamera::following`]) until the
    /// user moves the camera; off, it stays where it is.
    pub fn set_follow(&mut self, on: bool) {
        self.follow.on = on;
        if on && self.follow.from.is_none() {
            self.frame_model();
        }
    }

    /// Whether "follow the blast" is on, and whether the view is following now (the user has
    /// not moved the camera since it was framed).
    pub fn follow(&self) -> (bool, bool) {
        (self.follow.on, self.follow.on && self.follow.from.is_some())
    }

    /// Puts the camera where following the debris puts it now.
    fn follow_debris(&mut self) {
        if let (true, Some(from)) = (self.follow.on, self.follow.from) {
            self.view.camera = from.following(self.scene.sim.spread());
        }
    }

    /// Switches a display option.
    pub fn set_toggle(&mut self, toggle: Toggle, on: bool) {
        self.view.set(toggle, on, &self.scene);
    }

    /// The camera and display options.
    pub fn view(&self) -> &View {
        &self.view
    }

    // ---- reading ------------------------------------------------------------------------

    /// The scene: bounds, scale, fragments and simulation.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The scene, to step or inspect it directly (the command line does).
    pub fn scene_mut(&mut self) -> &mut Scene {
        &mut self.scene
    }

    /// The fragments as cut.
    pub fn fractured(&self) -> &Fractured {
        &self.scene.fractured
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The settings as set.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The run state.
    pub fn run(&self) -> Run {
        self.run
    }

    /// The timing figures.
    pub fn timing(&self) -> &Timing {
        &self.timing
    }

    /// The model and cut counters (see [`Revision`]).
    pub fn revision(&self) -> Revision {
        self.revision
    }

    /// Per material: its base-colour layer (an index into the model's
    /// [`BaseTextures::images`]), if it has one.
    pub fn material_layers(&self) -> &[Option<u32>] {
        &self.model.textures.material_layers
    }

    /// The clock's time (ms).
    pub fn now(&self) -> f64 {
        (self.clock)()
    }

    /// The statistics panel's figures.
    pub fn stats(&self) -> Stats {
        let sim = &self.scene.sim;
        let f = sim.fragments();
        let look = sim.look();
        Stats {
            fps: self.timing.fps.get(),
            step_ms: self.timing.step_ms.get(),
            frame_ms: self.timing.frame_ms.get(),
            cut_ms: self.timing.cut_ms,
            moving: f.count(FragmentState::Moving) as u32,
            resting: f.count(FragmentState::Resting) as u32,
            fragments: f.len() as u32,
            triangles: self.scene.fractured.render.triangle_count() as u32,
            grid: self.settings.params.grid_nodes,
            time_scale: self.time_scale(),
            model_time_scale: self.scene.scale.time_scale(),
            diagonal: self.scene.scale.diagonal,
            mode: self.settings.mode.name(),
            units: self.settings.units.symbol(),
            time: crate::sim::step_time(self.shown_steps(), sim.params().tau),
            solver: self.lead.solver.name(),
            state_time: sim.time(),
            detonated: self.run.detonated,
            settled: self.settled(),
            airborne: look.airborne,
            stable: look.stable,
            following: self.follow().1,
        }
    }

    /// The model and its cut.
    pub fn model_info(&self) -> ModelInfo {
        let r = &self.scene.fractured.report;
        ModelInfo {
            name: self.model.name.clone(),
            diagonal: self.scene.scale.diagonal,
            bounds_min: self.scene.bounds.min.to_array(),
            bounds_max: self.scene.bounds.max.to_array(),
            time_scale: self.scene.scale.time_scale(),
            triangles: self.model.mesh.triangles.len() as u32,
            parts: self.model.mesh.part_count,
            fragments: self.scene.fractured.fragments.len() as u32,
            requested: r.requested,
            islands: r.islands,
            texture: !self.model.textures.is_empty(),
            textures: self.model.textures.images.len() as u32,
            warnings: self.model.warnings.clone(),
        }
    }

    /// The speed v(r) (m/s) along +x from the blast point to the grid's edge, `samples`
    /// values (2 to 1024), for the page's live plot.
    pub fn speed_profile(&self, samples: u32) -> Vec<f32> {
        let sim = &self.scene.sim;
        let extent = self.grid_extent();
        let c = sim.blast(0).point;
        let n = samples.clamp(2, 1024);
        (0..n)
            .map(|i| {
                sim.sample(c + Vec3::X * (extent * i as f32 / (n - 1) as f32))
                    .x
            })
            .collect()
    }

    /// Grid half extent (m): the x range of [`Session::speed_profile`].
    pub fn grid_extent(&self) -> f32 {
        self.scene.sim.field(0).grid().half_extent()
    }

    // ---- baking -------------------------------------------------------------------------

    /// Bakes the blast from the start into an animated `.glb`; the blast is reset afterwards.
    ///
    /// # Errors
    /// Options out of range.
    pub fn bake(&mut self, opts: &BakeOptions) -> Result<(Vec<u8>, BakeStats), SessionError> {
        let baked = bake::bake_glb_with_stats(&mut self.scene, opts).map_err(SessionError::Bake);
        self.reset();
        baked
    }

    // ---- internals ----------------------------------------------------------------------

    fn blasts(&self) -> Vec<BlastSpec> {
        vec![BlastSpec::at(self.blast_point())]
    }

    fn scene_error(&self, error: SceneError) -> SessionError {
        SessionError::Scene {
            name: self.model.name.clone(),
            error,
        }
    }

    /// Re-cuts with `cut` and `settings`, keeping the view.
    fn rebuild(
        &mut self,
        cut: FractureParams,
        settings: Settings,
        blasts: &[BlastSpec],
    ) -> Result<(), SessionError> {
        let (scene, ms) = build(&self.model, &cut, &settings, blasts, self.clock)?;
        self.timing.cut_ms = ms;
        self.cut = cut;
        self.settings = settings;
        self.install(scene, false);
        Ok(())
    }

    /// Rebuilds the simulation for `next` (re-cutting when the units or the thickness
    /// change); nothing changes when it fails.
    fn apply(&mut self, next: Settings) -> Result<(), SessionError> {
        if self.scene.needs_recut(&next) {
            let (scene, ms) = self.build_as_now(&self.cut, &next, &self.blasts())?;
            self.timing.cut_ms = ms;
            self.settings = next;
            self.install_as_now(scene, false);
            return Ok(());
        }
        self.scene
            .resimulate(&next, &self.blasts())
            .map_err(|e| self.scene_error(e))?;
        self.settings = next;
        self.run.detonated = false;
        Ok(())
    }

    /// The scene of the model with `settings`: cut with `cut`, or whole again while the
    /// session shows it whole (a new unit or thickness need no cut before the first one).
    fn build_as_now(
        &self,
        cut: &FractureParams,
        settings: &Settings,
        blasts: &[BlastSpec],
    ) -> Result<(Scene, f64), SessionError> {
        if self.whole {
            build_whole(&self.model, settings, blasts, self.clock)
        } else {
            build(&self.model, cut, settings, blasts, self.clock)
        }
    }

    /// [`Session::install`] of a scene [`Session::build_as_now`] made: whole stays whole.
    fn install_as_now(&mut self, scene: Scene, reframe: bool) {
        let whole = self.whole;
        self.install(scene, reframe);
        self.whole = whole;
    }

    /// Makes `scene` current; `reframe`: back to the start view, cracks sized to the model.
    fn install(&mut self, scene: Scene, reframe: bool) {
        self.scene = scene;
        self.whole = false;
        self.revision.cut += 1;
        self.run.detonated = false;
        if reframe {
            self.frame_model();
            if self.view.is_on(Toggle::Cracks) {
                self.view.crack_width = View::crack_width_for(&self.scene);
            }
        }
    }
}

/// [`build`] with `model` whole ([`Broken::whole`]): no cells, no shell.
fn build_whole(
    model: &Model,
    settings: &Settings,
    blasts: &[BlastSpec],
    clock: Clock,
) -> Result<(Scene, f64), SessionError> {
    timed(model, clock, || {
        Broken::whole(&model.mesh, settings)
            .and_then(|whole| Scene::from_broken(whole, settings, blasts))
    })
}

/// `make()`'s scene of `model` and the milliseconds it took by `clock`.
fn timed(
    model: &Model,
    clock: Clock,
    make: impl FnOnce() -> Result<Scene, SceneError>,
) -> Result<(Scene, f64), SessionError> {
    let t0 = clock();
    let scene = make().map_err(|error| SessionError::Scene {
        name: model.name.clone(),
        error,
    })?;
    Ok((scene, clock() - t0))
}

/// The scene of `model` cut with `cut` and simulated with `settings`, and the milliseconds
/// that took by `clock`.
fn build(
    model: &Model,
    cut: &FractureParams,
    settings: &Settings,
    blasts: &[BlastSpec],
    clock: Clock,
) -> Result<(Scene, f64), SessionError> {
    timed(model, clock, || {
        Scene::new(&model.mesh, cut, settings, blasts)
    })
}
