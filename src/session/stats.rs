//! What the page shows about a session, as typed records (serialised with camelCase keys for
//! JavaScript).

use serde::Serialize;

/// The running blast, for the page's statistics panel.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Stats {
    /// Frames per second.
    pub fps: f64,
    /// Milliseconds per simulation step.
    pub step_ms: f64,
    /// Milliseconds of CPU per frame.
    pub frame_ms: f64,
    /// Milliseconds the last cut took.
    pub cut_ms: f64,
    /// Fragments in flight.
    pub moving: u32,
    /// Fragments at rest on the ground.
    pub resting: u32,
    /// Fragments in all.
    pub fragments: u32,
    /// Triangles drawn.
    pub triangles: u32,
    /// Grid nodes per axis.
    pub grid: u32,
    /// Simulated seconds per real second in force.
    pub time_scale: f32,
    /// The model's own time scale, √(L / L_ref).
    pub model_time_scale: f32,
    /// The model's bounding-box diagonal (m).
    pub diagonal: f32,
    /// `relative` or `absolute`.
    pub mode: &'static str,
    /// The model file's unit.
    pub units: &'static str,
    /// Simulated time (s).
    pub time: f32,
    /// `cpu` or `gpu`: where the blast is stepped.
    pub solver: &'static str,
    /// `worker` (the CPU solver on a thread of its own) or `page` (the thread that draws:
    /// the CPU solver where no worker can run, and the GPU solver's driver).
    pub solver_thread: &'static str,
    /// Simulation steps this thread has taken since the view was made: none while a worker
    /// steps the blast.
    pub steps_here: u64,
    /// The simulated time (s) that `moving`, `resting` and `settled` describe: `time` on the
    /// CPU; with the GPU solver, that of its last state read back (a few times a second, and
    /// at once when the clock stops), so at most a fraction of a second behind.
    pub state_time: f32,
    /// Whether the blast was set off.
    pub detonated: bool,
    /// Whether a detonated blast has come to rest.
    pub settled: bool,
    /// Share of the fragments in the air (moving, touching nothing, centre more than 0.1 of
    /// the model's diagonal above the ground; `Simulation::look`).
    pub airborne: f32,
    /// Share of the resting fragments in poses that could stand (toppling angle ≥ 10°).
    pub stable: f32,
    /// Whether the view is following the blast now (`follow` on and the camera not moved).
    pub following: bool,
    /// Smoke and dust particles the CPU solver shows (none while `smoke` is hidden; the GPU
    /// solver's are stepped and counted on the GPU only).
    pub particles: u32,
}

/// The loaded model and its cut.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ModelInfo {
    /// The model's name.
    pub name: String,
    /// Bounding-box diagonal (m).
    pub diagonal: f32,
    /// The intact model's bounding box, least corner (m, after the file's unit).
    pub bounds_min: [f32; 3],
    /// Its greatest corner (m).
    pub bounds_max: [f32; 3],
    /// The model's own time scale.
    pub time_scale: f32,
    /// Triangles of the model as loaded.
    pub triangles: u32,
    /// Parts (mesh nodes) of the model.
    pub parts: u32,
    /// Fragments the cut produced.
    pub fragments: u32,
    /// Pieces asked for.
    pub requested: u32,
    /// Extra fragments from cells that fell apart into islands.
    pub islands: u32,
    /// Whether the model has a base-colour image to decode and hand back.
    pub texture: bool,
    /// How many base-colour images its materials are drawn with.
    pub textures: u32,
    /// What the loader ignored or repaired.
    pub warnings: Vec<String>,
}
