//! How a session's scene is made and put in place: a cut timed, a scene rebuilt for new
//! settings, installed with or without reframing the camera.

use super::{Clock, Model, Session, SessionError};
use crate::fracture::FractureParams;
use crate::scene::{CutModel, Scene, SceneError, Settings};
use crate::sim::BlastSpec;
use crate::view::{Toggle, View};

impl Session {
    pub(super) fn blasts(&self) -> Vec<BlastSpec> {
        vec![BlastSpec::at(self.blast_point())]
    }

    pub(super) fn scene_error(&self, error: SceneError) -> SessionError {
        SessionError::Scene {
            name: self.model.name.clone(),
            error,
        }
    }

    /// Re-cuts with `cut` and `settings`, keeping the view.
    pub(super) fn rebuild(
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
    pub(super) fn apply(&mut self, next: Settings) -> Result<(), SessionError> {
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
    pub(super) fn build_as_now(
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
    pub(super) fn install_as_now(&mut self, scene: Scene, reframe: bool) {
        let whole = self.whole;
        self.install(scene, reframe);
        self.whole = whole;
    }

    /// Makes `scene` current; `reframe`: back to the start view, cracks sized to the model.
    pub(super) fn install(&mut self, scene: Scene, reframe: bool) {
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

/// [`build`] with `model` whole ([`CutModel::whole`]): no cells, no shell.
pub(super) fn build_whole(
    model: &Model,
    settings: &Settings,
    blasts: &[BlastSpec],
    clock: Clock,
) -> Result<(Scene, f64), SessionError> {
    timed(model, clock, || {
        CutModel::whole(&model.mesh, settings)
            .and_then(|whole| Scene::from_cut_model(whole, settings, blasts))
    })
}

/// `make()`'s scene of `model` and the milliseconds it took by `clock`.
pub(super) fn timed(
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
pub(super) fn build(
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
