//! What a viewer sees of a blast, as numbers: how far the pieces have gone (in model
//! diagonals), how much they have turned, how many are still in the start view, how many
//! have come to rest. The same figures drive the tests of the look (the paper's Fig. 3 at
//! t = 0.14, 0.28, 0.45 s), `blastfield simulate --report` and the figure strip.
//!
//! ```text
//!   disp      = median over fragments of |x(t) − x_rest| / L        (L: model diagonal)
//!   disp_p90  = 90th percentile of the same
//!   rot       = median rotation angle since rest, 2·acos|q.w| (degrees)
//!   in_view   = share of fragment centres inside the frustum at 16:9 of the camera the
//!               page shows: the start view backed off as the debris spreads
//!               (`OrbitCamera::following`)
//!   resting   = share of fragments at rest on the ground
//!   max_speed = largest fragment speed (m/s)
//!   airborne, rise, top, radial, turned, stable: the simulation's own `Look`
//!             (src/sim/look.rs): in the air, risen, how high, how radial the launches,
//!             how much turned in flight, how many resting pieces could stand
//! ```

use serde::Serialize;

use crate::camera::OrbitCamera;
use crate::scene::Scene;
use crate::sim::look::quantile;
use crate::sim::{FragmentState, Simulation};

/// The aspect ratio `in_view` is measured at.
pub const VIEW_ASPECT: f32 = 16.0 / 9.0;

/// The figures at one moment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Moment {
    /// Simulated time actually reached (s).
    pub t: f32,
    /// Median displacement in model diagonals.
    pub disp: f32,
    /// 90th-percentile displacement in model diagonals.
    pub disp_p90: f32,
    /// Median rotation since rest (degrees).
    pub rot: f32,
    /// Share of fragment centres in the start view.
    pub in_view: f32,
    /// Share of fragments at rest on the ground.
    pub resting: f32,
    /// Largest fragment speed (m/s).
    pub max_speed: f32,
    /// Share of fragments in the air: moving, touching nothing, centre > 0.1 L up.
    pub airborne: f32,
    /// Share of fragments whose centre has been ≥ 0.25 L above its start.
    pub rise: f32,
    /// 90th percentile of the highest centres so far, over the intact model's height.
    pub top: f32,
    /// Median cosine between the launch velocity and the blast's radial direction.
    pub radial: f32,
    /// Median rotation accumulated since waking (degrees).
    pub turned: f32,
    /// Share of resting fragments in poses that could stand (toppling angle ≥ 10°).
    pub stable: f32,
}

/// A report over several moments of one blast.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// The model's name.
    pub model: String,
    /// The model's bounding-box diagonal (m).
    pub diagonal: f32,
    /// The similarity rule's time scale for the model (√(L / L_ref)).
    pub time_scale: f32,
    /// One entry per requested time, in order.
    pub times: Vec<Moment>,
}

/// The figures of `sim` now, for a model of diagonal `diagonal` whose start view is `camera`
/// (`in_view` is taken with it following the debris, as the page shows it).
pub fn moment(sim: &Simulation, diagonal: f32, camera: &OrbitCamera) -> Moment {
    let f = sim.fragments();
    let n = f.len();
    let look = sim.look();
    if n == 0 {
        return Moment {
            t: sim.time(),
            disp: 0.0,
            disp_p90: 0.0,
            rot: 0.0,
            in_view: 1.0,
            resting: 0.0,
            max_speed: 0.0,
            airborne: 0.0,
            rise: 0.0,
            top: look.top,
            radial: 0.0,
            turned: 0.0,
            stable: look.stable,
        };
    }
    let mut disp: Vec<f32> = (0..n)
        .map(|i| (f.position[i] - f.rest_centre[i]).length() / diagonal)
        .collect();
    let mut rot: Vec<f32> = f
        .rotation
        .iter()
        .map(|q| 2.0 * q.w.abs().min(1.0).acos().to_degrees())
        .collect();
    let vp = camera.following(sim.spread()).view_proj(VIEW_ASPECT);
    let seen = f
        .position
        .iter()
        .filter(|p| {
            let c = vp * p.extend(1.0);
            c.w > 0.0 && c.x.abs() <= c.w && c.y.abs() <= c.w && c.z >= 0.0 && c.z <= c.w
        })
        .count();
    let max_speed = f.velocity.iter().map(|v| v.length()).fold(0.0, f32::max);
    Moment {
        t: sim.time(),
        disp: quantile(&mut disp, 0.5),
        disp_p90: quantile(&mut disp, 0.9),
        rot: quantile(&mut rot, 0.5),
        in_view: seen as f32 / n as f32,
        resting: f.count(FragmentState::Resting) as f32 / n as f32,
        max_speed,
        airborne: look.airborne,
        rise: look.rise,
        top: look.top,
        radial: look.radial,
        turned: look.turned,
        stable: look.stable,
    }
}

/// Runs `scene`'s blast from the start and reports it at each of `times` (s, simulated; each
/// taken at the first step not before it). The simulation is left at the last time.
pub fn run(scene: &mut Scene, model: &str, times: &[f32]) -> Report {
    let camera = scene.start_camera();
    let diagonal = scene.scale.diagonal;
    scene.sim.reset();
    let mut sorted: Vec<(usize, f32)> = times.iter().copied().enumerate().collect();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut out = vec![None; times.len()];
    for (i, t) in sorted {
        scene.sim.run_to(t);
        out[i] = Some(moment(&scene.sim, diagonal, &camera));
    }
    Report {
        model: model.to_owned(),
        diagonal,
        time_scale: scene.scale.time_scale(),
        times: out.into_iter().flatten().collect(),
    }
}
