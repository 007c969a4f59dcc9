//! A ready-to-run scene: a model, its fragments, and a simulation of them.
//!
//! This is the glue the command-line tool, the browser handle and the tests share: mesh →
//! [`fracture`](crate::fracture::fracture) → [`Simulation`] with the fragments' outer surfaces.

use std::fmt;

use glam::Vec3;

use crate::fracture::{self, FractureError, FractureParams, Fractured};
use crate::model::{Aabb, Mesh};
use crate::sim::{BlastParams, BlastSpec, FragmentShape, SimError, Simulation};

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

/// A fractured model and the simulation of its fragments.
pub struct Scene {
    /// Bounds of the unbroken model.
    pub bounds: Aabb,
    /// The fragments (render mesh + per-fragment shapes).
    pub fractured: Fractured,
    /// The simulation (fragments at rest until stepped).
    pub sim: Simulation,
}

/// The default blast point for a model: inside its bounds, a little below the centre and
/// towards the +Z wall (for the teapot: inside the body, near the wall facing the viewer).
pub fn default_blast_point(bounds: &Aabb) -> Vec3 {
    let c = bounds.center();
    let half = 0.5 * (bounds.max - bounds.min);
    c + Vec3::new(0.0, -0.15 * half.y, 0.45 * half.z)
}

impl Scene {
    /// Cuts `mesh` with `cut` and builds a simulation with `params` and the given blasts
    /// (the default blast point when `blasts` is empty).
    ///
    /// # Errors
    /// An empty mesh, a failed fracture, or parameters the simulation rejects.
    pub fn new(
        mesh: &Mesh,
        cut: &FractureParams,
        params: BlastParams,
        blasts: &[BlastSpec],
    ) -> Result<Self, SceneError> {
        let bounds = mesh
            .bounds()
            .filter(|_| !mesh.triangles.is_empty())
            .ok_or(SceneError::Empty)?;
        let fractured = fracture::fracture(mesh, cut).map_err(SceneError::Fracture)?;
        let sim = simulate(&fractured, params, blasts, &bounds)?;
        Ok(Self {
            bounds,
            fractured,
            sim,
        })
    }

    /// Rebuilds the simulation (new parameters or blast points) on the same fragments.
    ///
    /// # Errors
    /// Parameters or blasts the simulation rejects; the old simulation is kept then.
    pub fn resimulate(
        &mut self,
        params: BlastParams,
        blasts: &[BlastSpec],
    ) -> Result<(), SceneError> {
        self.sim = simulate(&self.fractured, params, blasts, &self.bounds)?;
        Ok(())
    }
}

fn simulate(
    fractured: &Fractured,
    params: BlastParams,
    blasts: &[BlastSpec],
    bounds: &Aabb,
) -> Result<Simulation, SceneError> {
    let shapes: Vec<FragmentShape> = fractured
        .fragments
        .iter()
        .map(|f| f.shape.clone())
        .collect();
    let default = [BlastSpec::at(default_blast_point(bounds))];
    let blasts = if blasts.is_empty() {
        &default[..]
    } else {
        blasts
    };
    Simulation::new(params, &shapes, blasts).map_err(SceneError::Sim)
}
