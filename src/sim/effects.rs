//! The blast itself as it is seen: a flash at each detonation and a fireball inside the
//! source, both functions of the simulation's time and of the same parameters as the field,
//! so they follow the scale rule (a model 400 times larger has a fireball 400 times larger
//! that lasts √400 times longer) and look the same whichever solver steps the blast.
//!
//! - The **fireball** fills the blast source (radius R), growing with the front from a third
//!   of R to R as the front travels its first R, and it is as hot as the field at the blast
//!   point: its heat is v(0, t) / u, the speed at the centre of a ball of speed u and radius R
//!   diffusing with diffusivity a, plus the pressure term c·t (eq. 4 with no grid):
//!   `v(0, t) = u·(erf ξ − 2ξ/√π · e^(−ξ²)) + c·t`, `ξ = R / (2√(a·t))`, clamped at 0 as the
//!   field is. It cools from white through orange to a dull red and fades as that heat falls.
//! - The **flash** is a light at the blast point that starts at full strength at the
//!   detonation and decays with the time constant [`FLASH_FRONT_FRACTION`] of the front's
//!   travel from R to 2R (56 ms at the defaults). Charges that go off within `min_gap` of a
//!   flash shown add no flash of their own (at most three a second: WCAG 2.3.1's limit).

use glam::Vec3;

use super::{Front, Simulation};

/// The most fireballs drawn at once (the GPU solver's limit on blasts).
pub const MAX_FIREBALLS: usize = 8;

/// The flash's decay time as a fraction of the time the front takes from R to 2R.
pub const FLASH_FRONT_FRACTION: f32 = 2.0 / 3.0;

/// The fireball's radius when the blast goes off, as a fraction of the source radius R.
pub const FIREBALL_START: f32 = 1.0 / 3.0;

/// Heat (v(0, t) / u) below which the fireball is gone.
pub const FIREBALL_GONE: f32 = 0.08;

/// The fireball's opacity while hot: nearly opaque, so the debris behind it still shows a
/// little.
pub const FIREBALL_OPACITY: f32 = 0.9;

/// The longest a fireball lasts, as the front's travel in source radii (the defaults' cools
/// away by about 6).
pub const FIREBALL_LAST: f32 = 20.0;

/// Flash strength below which there is no flash.
const FLASH_GONE: f32 = 1e-3;

/// One blast's fireball at a moment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fireball {
    /// Its centre, the blast point (m).
    pub centre: Vec3,
    /// Its radius (m), at most the source radius (the drawn ball's lobes reach 1.22 times it).
    pub radius: f32,
    /// v(0, t) / u: 1 white-hot at the detonation, toward 0 as the field at the centre decays.
    pub heat: f32,
    /// How opaque it is, 0 to 1 (it fades as it cools).
    pub opacity: f32,
}

/// The flash at a moment: a point light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flash {
    /// Where the light is (the flashing blasts' points, weighted by strength).
    pub point: Vec3,
    /// Its strength, 1 at a detonation, 0 when there is none.
    pub intensity: f32,
}

/// The speed at the centre of a ball of speed `u` and radius `radius` after `t` seconds of
/// diffusion with diffusivity `a` and the constant term `c` (clamped at 0 when `clamp`).
pub fn centre_speed(u: f32, radius: f32, a: f32, c: f32, clamp: bool, t: f32) -> f32 {
    if t <= 0.0 {
        return u;
    }
    let ball = if a > 0.0 {
        let xi = radius / (2.0 * libm::sqrtf(a * t));
        u * (libm::erff(xi) - 2.0 * xi / libm::sqrtf(std::f32::consts::PI) * libm::expf(-xi * xi))
    } else {
        u
    };
    let v = ball + c * t;
    if clamp {
        v.max(0.0)
    } else {
        v
    }
}

/// Blast `i`'s fireball `time` seconds into the simulation, if it is still there (not before
/// its detonation, nor once its heat fell below [`FIREBALL_GONE`]).
pub fn fireball(sim: &Simulation, i: usize, time: f32) -> Option<Fireball> {
    let p = sim.params();
    let blast = sim.blast(i);
    let t = time - blast.delay;
    if t < 0.0 || p.u <= 0.0 {
        return None;
    }
    let front = sim.front(i);
    // With no diffusion and no pressure term the source never cools: the fireball still goes
    // once the front has travelled FIREBALL_LAST source radii.
    if t > front.time_to_reach((1.0 + FIREBALL_LAST) * p.radius) {
        return None;
    }
    let heat = (centre_speed(p.u, p.radius, p.a, p.c, p.clamp, t) / p.u).clamp(0.0, 1.0);
    if heat < FIREBALL_GONE {
        return None;
    }
    let travelled = ((front.radius(t) - p.radius) / p.radius).clamp(0.0, 1.0);
    let radius = p.radius * (FIREBALL_START + (1.0 - FIREBALL_START) * travelled);
    let opacity = FIREBALL_OPACITY * smoothstep(FIREBALL_GONE, 0.4, heat);
    Some(Fireball {
        centre: blast.point,
        radius,
        heat,
        opacity,
    })
}

/// The flash's decay time (s) for a blast whose front is `front`: [`FLASH_FRONT_FRACTION`] of
/// the time it takes from R to 2R.
pub fn flash_time(front: &Front) -> f32 {
    let reach = front.time_to_reach(2.0 * front.start_radius);
    let reach = if reach.is_finite() && reach > 0.0 {
        reach
    } else {
        front.start_radius / front.speed.max(1e-6)
    };
    (FLASH_FRONT_FRACTION * reach).max(1e-6)
}

/// The flash `time` seconds into the simulation: the sum of the flashes of the blasts gone
/// off, each decaying from 1 with [`flash_time`]; a blast that goes off less than `min_gap`
/// seconds after the last flash shown adds none (`min_gap` is in simulated seconds: the
/// caller scales a wall-clock gap by its playback speed).
pub fn flash(sim: &Simulation, time: f32, min_gap: f32) -> Flash {
    let none = Flash {
        point: Vec3::ZERO,
        intensity: 0.0,
    };
    if sim.blast_count() == 0 {
        return none;
    }
    let decay = flash_time(&sim.front(0));
    // One charge (the page's and the widget's) needs no list; several are taken in the order
    // they go off.
    let one = [(sim.blast(0).delay, sim.blast(0).point)];
    let mut several = Vec::new();
    let delays: &[(f32, Vec3)] = if sim.blast_count() == 1 {
        &one
    } else {
        several.extend((0..sim.blast_count()).map(|i| (sim.blast(i).delay, sim.blast(i).point)));
        several.sort_by(|a, b| a.0.total_cmp(&b.0));
        &several
    };
    let (mut weight, mut point) = (0.0f32, Vec3::ZERO);
    let mut last_shown = f32::NEG_INFINITY;
    for &(delay, at) in delays {
        if delay - last_shown < min_gap {
            continue;
        }
        last_shown = delay;
        let t = time - delay;
        if t < 0.0 {
            continue;
        }
        let w = libm::expf(-t / decay);
        if w > FLASH_GONE {
            weight += w;
            point += at * w;
        }
    }
    if weight <= 0.0 {
        return none;
    }
    Flash {
        point: point / weight,
        intensity: weight.min(1.0),
    }
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}
