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
mod install;
use install::{build, build_whole};
mod camera;
mod cloud;
mod cutter;
mod error;
mod model;
mod names;
mod offload;
mod pick;
mod playback;
mod relay;
mod solver;
mod stage;
mod stats;
mod timing;
pub mod wire;

use glam::Vec3;

pub use cutter::{CutError, Cutter, Job};
pub use error::SessionError;
pub use model::{
    texture_layer_size, BaseTextures, Model, MAX_FILE_BYTES, MAX_TEXTURES, TEXTURE_BUDGET_BYTES,
};
pub use names::{mode_named, param_rows, units_named, CameraInfo, ParamRow, SolverChoice};
pub use offload::{
    pack_model, run_bake, run_cut, BakeRequest, BuiltCut, CutReading, CutRequest, CutResult, Source,
};
pub use pick::{pick, Hit};
pub use relay::{Relay, StepServer, MAX_IN_FLIGHT, WHOLE_FRAMES, WHOLE_MS};
pub use solver::Solver;
pub use stage::CutStage;
pub use stats::{ModelInfo, Stats};
pub use timing::{Smoothed, Timing, MAX_FRAME_SECONDS};

use crate::bake::{self, BakeOptions, BakeStats};
use crate::camera::OrbitCamera;
use crate::fracture::{FractureError, FractureParams, Fractured, MAX_PIECES};
use crate::model::Resources;
use crate::scene::{Scene, Settings};
use crate::sim::{FragmentState, ScaleMode, Units};
use crate::view::View;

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
    /// The solver, and what a remote solver has been asked for.
    lead: solver::Lead,
    /// Steps the session's own simulation has taken (with a remote solver: only those of a
    /// replay, after the remote copy was lost).
    steps_here: u64,
    /// "Follow the blast": the view the camera backs off from as the debris spreads
    /// ([`OrbitCamera::following`]), while the setting is on and the user has not moved the
    /// camera since the view was framed.
    follow: Follow,
    /// The smoke and dust shown.
    cloud: cloud::Cloud,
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

    /// A session on `model` shown whole, not cut yet ([`CutModel::whole`]: a fraction of a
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
            steps_here: 0,
            cloud: cloud::Cloud::default(),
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
            solver_thread: self.lead.solver.thread(),
            steps_here: self.steps_here,
            state_time: sim.time(),
            detonated: self.run.detonated,
            settled: self.settled(),
            airborne: look.airborne,
            stable: look.stable,
            following: self.follow().1,
            particles: self.particle_count() as u32,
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
}
