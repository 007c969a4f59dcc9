//! A ready-to-run scene: a model, its fragments, and a simulation of them.
//!
//! This is the glue the command-line tool, the browser handle and the tests share: mesh (in
//! the file's [`Units`], made metres) → [`fracture`](crate::fracture::fracture) with the
//! effective shell thickness → [`Simulation`] with the fragments' outer surfaces and the
//! parameters made effective for the model's size ([`ModelScale::effective`]).

use std::borrow::Cow;
use std::fmt;

use glam::Vec3;

use crate::camera::OrbitCamera;
use crate::fracture::{self, FractureError, FractureParams, Fractured};
use crate::model::{Aabb, Mesh};
use crate::sim::{
    BlastParams, BlastSpec, FragmentShape, ModelScale, ParamError, ScaleMode, SimError, Simulation,
    Units,
};

/// Why a scene could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneError {
    /// The mesh could not be cut.
    Fracture(FractureError),
    /// The simulation rejected its input.
    Sim(SimError),
    /// The mesh has no triangles.
    Empty,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SceneError::Fracture(e) => write!(f, "fracture failed: {e}"),
            SceneError::Sim(e) => e.fmt(f),
            SceneError::Empty => write!(f, "the model has no triangles to break"),
        }
    }
}

impl std::error::Error for SceneError {}

/// What a user sets: the parameters, how they relate to the model's size, and the length
/// unit the model file was authored in.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Settings {
    /// The parameters as set: reference values in relative mode, SI in absolute mode.
    pub params: BlastParams,
    /// Relative (default: scaled to the model by Froude similarity) or absolute.
    pub mode: ScaleMode,
    /// The model file's length unit (default metres).
    pub units: Units,
}

impl Settings {
    /// Sets parameter `name` to `value` as the mode reads it: the reference model's value in
    /// relative mode (checked against the reference range), SI for a model of `scale` in
    /// absolute mode (checked against the range scaled to it).
    ///
    /// # Errors
    /// An unknown name or a value out of range; nothing changes then.
    pub fn set(&mut self, name: &str, value: f32, scale: &ModelScale) -> Result<(), ParamError> {
        let at = match self.mode {
            ScaleMode::Relative => 1.0,
            ScaleMode::Absolute => scale.ratio(),
        };
        self.params.set_at(name, value, at)
    }

    /// Default parameters in `mode`.
    pub fn with_mode(mode: ScaleMode) -> Self {
        Self {
            mode,
            ..Self::default()
        }
    }
}

/// A fractured model and the simulation of its fragments.
#[derive(Clone)]
pub struct Scene {
    /// Bounds of the unbroken model (m, after units).
    pub bounds: Aabb,
    /// The model's size as the similarity rule sees it.
    pub scale: ModelScale,
    /// What the scene was built with.
    pub settings: Settings,
    /// The fragments (render mesh + per-fragment shapes), in metres.
    pub fractured: Fractured,
    /// The simulation (fragments at rest until stepped), with the effective parameters.
    pub sim: Simulation,
    /// The camera a view of this scene starts with (see [`Scene::start_camera`]).
    pub start_view: OrbitCamera,
}

/// Share of the model's outer surface below the default blast point.
pub const BLAST_SURFACE_BELOW: f32 = 0.35;

/// The default blast point for a model with bounds `bounds` and outer surface `shapes`:
/// centred across, towards the +Z wall (for the teapot: inside the body, near the wall
/// facing the viewer), at the height with [`BLAST_SURFACE_BELOW`] of the surface area below
/// it, so that most of the model is above the blast and is thrown up and out whatever its
/// shape (a quarter of a sphere's height; lower in a box, whose floor holds much of its
/// area). Without area, a quarter of the height.
pub fn default_blast_point(bounds: &Aabb, shapes: &[&FragmentShape]) -> Vec3 {
    let c = bounds.center();
    let half = 0.5 * (bounds.max - bounds.min);
    let mut by_height: Vec<(f32, f32)> = shapes
        .iter()
        .flat_map(|s| {
            s.triangles.iter().map(|t| {
                let [a, b, d] = t.map(|i| s.vertices[i as usize]);
                ((a.y + b.y + d.y) / 3.0, 0.5 * (b - a).cross(d - a).length())
            })
        })
        .filter(|(y, area)| y.is_finite() && area.is_finite())
        .collect();
    by_height.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f32 = by_height.iter().map(|p| p.1).sum();
    let mut y = bounds.min.y + 0.5 * half.y;
    if total > 0.0 {
        let mut below = 0.0;
        for (h, area) in by_height {
            below += area;
            if below >= BLAST_SURFACE_BELOW * total {
                y = h.clamp(bounds.min.y, bounds.max.y);
                break;
            }
        }
    }
    Vec3::new(c.x, y, c.z + 0.45 * half.z)
}

/// `mesh` in metres: scaled by the unit's size when it is not metres.
pub fn in_metres(mesh: &Mesh, units: Units) -> Cow<'_, Mesh> {
    let k = units.metres();
    if k == 1.0 {
        return Cow::Borrowed(mesh);
    }
    let mut m = mesh.clone();
    m.positions.iter_mut().for_each(|p| *p *= k);
    Cow::Owned(m)
}

/// A model cut into fragments, before its simulation: what a loading worker hands back to
/// the page ([`Scene::from_broken`] adds the simulation).
#[derive(Clone, Debug, PartialEq)]
pub struct Broken {
    /// Bounds of the unbroken model (m, after units).
    pub bounds: Aabb,
    /// The fragments (render mesh + per-fragment shapes), in metres.
    pub fractured: Fractured,
    /// The camera a view of it starts with ([`OrbitCamera::start_view`] of its vertices).
    pub start_view: OrbitCamera,
}

impl Broken {
    /// Cuts `mesh` (in `settings.units`) with `cut`, the shell thickness being the parameter
    /// `thickness` made effective; `progress` hears the fraction done (0 to 1) now and then.
    ///
    /// # Errors
    /// An empty mesh, a failed fracture, or parameters the simulation would reject (checked
    /// before the costly cut).
    pub fn new(
        mesh: &Mesh,
        cut: &FractureParams,
        settings: &Settings,
        progress: &mut dyn FnMut(f32),
    ) -> Result<Self, SceneError> {
        let mesh = in_metres(mesh, settings.units);
        let bounds = mesh
            .bounds()
            .filter(|_| !mesh.triangles.is_empty())
            .ok_or(SceneError::Empty)?;
        let scale = ModelScale::of_box(bounds.min, bounds.max);
        let params = scale.effective(&settings.params, settings.mode);
        params
            .validate_at(scale.ratio())
            .map_err(|e| SceneError::Sim(SimError::Param(e)))?;
        let cut = FractureParams {
            thickness: params.thickness,
            ..cut.clone()
        };
        let fractured = fracture::fracture_with_progress(&mesh, &cut, progress)
            .map_err(SceneError::Fracture)?;
        let start_view = OrbitCamera::start_view(&fractured.render.positions);
        Ok(Self {
            bounds,
            fractured,
            start_view,
        })
    }

    /// `mesh` (in `settings.units`) as it stands, one fragment with no inner shell
    /// ([`fracture::whole`]): what a view draws at once while the real cut is made. It looks
    /// the same from outside and costs a copy of the mesh.
    ///
    /// # Errors
    /// An empty mesh or a position that is not finite.
    pub fn whole(mesh: &Mesh, settings: &Settings) -> Result<Self, SceneError> {
        let mesh = in_metres(mesh, settings.units);
        let bounds = mesh
            .bounds()
            .filter(|_| !mesh.triangles.is_empty())
            .ok_or(SceneError::Empty)?;
        let fractured = fracture::whole(&mesh).map_err(SceneError::Fracture)?;
        let start_view = OrbitCamera::start_view(&fractured.render.positions);
        Ok(Self {
            bounds,
            fractured,
            start_view,
        })
    }
}

impl Scene {
    /// Cuts `mesh` (in `settings.units`) with `cut` and builds a simulation with the
    /// effective parameters and the given blasts (world points in metres; the default blast
    /// point when `blasts` is empty). The shell thickness is the parameter `thickness` (made
    /// effective), whatever `cut.thickness` says.
    ///
    /// # Errors
    /// An empty mesh, a failed fracture, or parameters the simulation rejects.
    pub fn new(
        mesh: &Mesh,
        cut: &FractureParams,
        settings: &Settings,
        blasts: &[BlastSpec],
    ) -> Result<Self, SceneError> {
        let broken = Broken::new(mesh, cut, settings, &mut |_| {})?;
        Self::from_broken(broken, settings, blasts)
    }

    /// The simulation of a cut model with `settings` and `blasts` (as in [`Scene::new`]).
    ///
    /// # Errors
    /// Parameters or blasts the simulation rejects.
    pub fn from_broken(
        broken: Broken,
        settings: &Settings,
        blasts: &[BlastSpec],
    ) -> Result<Self, SceneError> {
        let Broken {
            bounds,
            fractured,
            start_view,
        } = broken;
        if !(bounds.min.is_finite() && bounds.max.is_finite()) || fractured.fragments.is_empty() {
            return Err(SceneError::Empty);
        }
        let scale = ModelScale::of_box(bounds.min, bounds.max);
        let params = scale.effective(&settings.params, settings.mode);
        let sim = simulate(&fractured, params, blasts, &bounds, scale)?;
        Ok(Self {
            bounds,
            scale,
            settings: settings.clone(),
            fractured,
            sim,
            start_view,
        })
    }

    /// A scene of `mesh` with default settings and cut, blast at the default point.
    ///
    /// # Errors
    /// As [`Scene::new`].
    pub fn with_defaults(mesh: &Mesh) -> Result<Self, SceneError> {
        Self::new(mesh, &FractureParams::default(), &Settings::default(), &[])
    }

    /// Rebuilds the simulation (new settings or blast points) on the same fragments; the
    /// units and the thickness are the cut's and stay as they were.
    ///
    /// # Errors
    /// Parameters or blasts the simulation rejects; the old simulation is kept then.
    pub fn resimulate(
        &mut self,
        settings: &Settings,
        blasts: &[BlastSpec],
    ) -> Result<(), SceneError> {
        let params = self.scale.effective(&settings.params, settings.mode);
        self.sim = simulate(&self.fractured, params, blasts, &self.bounds, self.scale)?;
        self.settings = Settings {
            units: self.settings.units,
            ..settings.clone()
        };
        Ok(())
    }

    /// The camera a view of this scene starts with ([`OrbitCamera::start_view`] of the
    /// model's vertices).
    pub fn start_camera(&self) -> OrbitCamera {
        self.start_view
    }

    /// Whether changing to `settings` needs a new cut (units or shell thickness differ).
    pub fn needs_recut(&self, settings: &Settings) -> bool {
        let now = self.sim.params().thickness;
        let then = self
            .scale
            .effective(&settings.params, settings.mode)
            .thickness;
        settings.units != self.settings.units || now != then
    }
}

fn simulate(
    fractured: &Fractured,
    params: BlastParams,
    blasts: &[BlastSpec],
    bounds: &Aabb,
    scale: ModelScale,
) -> Result<Simulation, SceneError> {
    let shapes: Vec<&FragmentShape> = fractured.fragments.iter().map(|f| &f.shape).collect();
    let default = [BlastSpec::at(default_blast_point(bounds, &shapes))];
    let blasts = if blasts.is_empty() {
        &default[..]
    } else {
        blasts
    };
    Simulation::with_scale(params, &shapes, blasts, scale).map_err(SceneError::Sim)
}
