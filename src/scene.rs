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
    /// The blast point when none is given ([`CutModel::blast_point`]).
    pub default_blast: Vec3,
}

/// Share of the model's outer surface below the default blast point.
pub const BLAST_SURFACE_BELOW: f32 = 0.35;

/// The default blast point for a model with bounds `bounds` and outer surface `shapes`:
/// centred across, towards the +Z wall (for the teapot: inside the body, near the wall
/// facing the viewer), at the height with [`BLAST_SURFACE_BELOW`] of the surface area below
/// it, so that most of the model is above the blast and is thrown up and out whatever its
/// shape (a quarter of a sphere's height; lower in a box, whose floor holds much of its
/// area). Without area, a quarter of the height.
///
/// Linear in the triangles (a weighted selection, not a sort: a million-triangle model
/// takes a few milliseconds); computed with the cut ([`CutModel::blast_point`]), in the
/// loading worker where there is one.
pub fn default_blast_point(bounds: &Aabb, shapes: &[&FragmentShape]) -> Vec3 {
    let c = bounds.center();
    let half = 0.5 * (bounds.max - bounds.min);
    let count = shapes.iter().map(|s| s.triangles.len()).sum();
    let mut by_height = Vec::with_capacity(count);
    for s in shapes {
        for t in &s.triangles {
            let [a, b, d] = t.map(|i| s.vertices[i as usize]);
            let (y, area) = ((a.y + b.y + d.y) / 3.0, 0.5 * (b - a).cross(d - a).length());
            if y.is_finite() && area.is_finite() {
                by_height.push((y, area));
            }
        }
    }
    let total: f32 = by_height.iter().map(|p| p.1).sum();
    let y = if total > 0.0 {
        crate::math::weighted_quantile(&mut by_height, BLAST_SURFACE_BELOW * total)
            .clamp(bounds.min.y, bounds.max.y)
    } else {
        bounds.min.y + 0.5 * half.y
    };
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
/// the page ([`Scene::from_cut_model`] adds the simulation).
#[derive(Clone, Debug, PartialEq)]
pub struct CutModel {
    /// Bounds of the unbroken model (m, after units).
    pub bounds: Aabb,
    /// The fragments (render mesh + per-fragment shapes), in metres.
    pub fractured: Fractured,
    /// The camera a view of it starts with ([`OrbitCamera::start_view`] of its vertices).
    pub start_view: OrbitCamera,
    /// The default blast point ([`default_blast_point`] of its fragments' shapes, m).
    pub blast_point: Vec3,
}

impl CutModel {
    /// `fractured` (of a model with bounds `bounds`) with the camera and the blast point
    /// derived from it.
    pub fn of(bounds: Aabb, fractured: Fractured) -> Self {
        let start_view = OrbitCamera::start_view(&fractured.render.positions);
        let shapes: Vec<&FragmentShape> = fractured.fragments.iter().map(|f| &f.shape).collect();
        let blast_point = default_blast_point(&bounds, &shapes);
        Self {
            bounds,
            fractured,
            start_view,
            blast_point,
        }
    }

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
        Ok(Self::of(bounds, fractured))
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
        Ok(Self::of(bounds, fractured))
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
        let cut_model = CutModel::new(mesh, cut, settings, &mut |_| {})?;
        Self::from_cut_model(cut_model, settings, blasts)
    }

    /// The simulation of a cut model with `settings` and `blasts` (as in [`Scene::new`]).
    ///
    /// # Errors
    /// Parameters or blasts the simulation rejects.
    pub fn from_cut_model(
        cut_model: CutModel,
        settings: &Settings,
        blasts: &[BlastSpec],
    ) -> Result<Self, SceneError> {
        let CutModel {
            bounds,
            fractured,
            start_view,
            blast_point,
        } = cut_model;
        if !(bounds.min.is_finite() && bounds.max.is_finite()) || fractured.fragments.is_empty() {
            return Err(SceneError::Empty);
        }
        let scale = ModelScale::of_box(bounds.min, bounds.max);
        let params = scale.effective(&settings.params, settings.mode);
        let sim = simulate(&fractured, params, blasts, blast_point, scale)?;
        Ok(Self {
            bounds,
            scale,
            settings: settings.clone(),
            fractured,
            sim,
            start_view,
            default_blast: blast_point,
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
        self.sim = simulate(
            &self.fractured,
            params,
            blasts,
            self.default_blast,
            self.scale,
        )?;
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
    default_blast: Vec3,
    scale: ModelScale,
) -> Result<Simulation, SceneError> {
    let shapes: Vec<&FragmentShape> = fractured.fragments.iter().map(|f| &f.shape).collect();
    let default = [BlastSpec::at(default_blast)];
    let blasts = if blasts.is_empty() {
        &default[..]
    } else {
        blasts
    };
    Simulation::with_scale(params, &shapes, blasts, scale).map_err(SceneError::Sim)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_point_has_the_share_of_the_surface_below_it() {
        // A unit cube's surface: the floor is 1/6 of it, the walls 4/6 spread over the
        // height; 35 % below is the floor and (0.35 − 1/6) / (4/6) of the walls' height.
        let corner = |i: u32| Vec3::new((i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2 & 1) as f32);
        let quads = [
            [0, 1, 5, 4],
            [2, 3, 7, 6],
            [0, 2, 6, 4],
            [1, 3, 7, 5],
            [0, 1, 3, 2],
            [4, 5, 7, 6],
        ];
        let shape = FragmentShape {
            vertices: (0..8).map(corner).collect(),
            triangles: quads
                .iter()
                .flat_map(|[a, b, c, d]| [[*a, *b, *c], [*a, *c, *d]])
                .collect(),
        };
        let bounds = Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        };
        let p = default_blast_point(&bounds, &[&shape]);
        assert_eq!((p.x, p.z), (0.5, 0.5 + 0.45 * 0.5));
        // Two triangles a wall, centroids at 1/3 and 2/3 of the height: the share lands on
        // the walls' lower centroids.
        assert!((p.y - 1.0 / 3.0).abs() < 1e-6, "{p}");
        // No area (every triangle degenerate): a quarter of the height.
        let flat = FragmentShape {
            vertices: vec![Vec3::ZERO; 3],
            triangles: vec![[0, 1, 2]],
        };
        let p = default_blast_point(&bounds, &[&flat]);
        assert_eq!(p.y, 0.25);
    }
}
