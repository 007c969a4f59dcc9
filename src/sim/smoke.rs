//! Where smoke and dust come from, stepped beside the simulation ([`Smoke::step`] after each
//! [`Simulation::step`]): it watches what the step did and emits
//! - **dust and smoke from the cracks** as each fragment wakes (the front crossing the model's
//!   surface), at the fragment, moving with it;
//! - **smoke from the fireball** as it fades (its heat below [`FADING_HEAT`]), inside it;
//! - **a puff of dust** where a falling fragment strikes the ground.
//!
//! Then every particle moves by the law of [`super::particles`] in the air of
//! [`air_velocity`]. How many (`particles`), how long they live (`particle_life`), how much
//! smoke and dust (`smoke_amount`, `dust_amount`) and their colours (`particle_palette`) are
//! parameters of the one table ([`super::BlastParams`]). The same steps give the same
//! particles (a seeded [`Uniform`], advanced only here), natively and in wasm; [`Smoke::rows`]
//! is what a renderer draws, wherever the particles were stepped (a worker sends the rows).

use glam::Vec3;

use super::effects::fireball;
use super::particles::{air_velocity, ParticleKind, ParticleLaw, Particles};
use super::{FragmentState, Simulation};
use crate::math::Uniform;

/// Below this heat (v(0, t) / u) the fireball gives off smoke.
pub const FADING_HEAT: f32 = 0.6;

/// Smoke particles a fading fireball gives off per second of the model's time scale.
const FIREBALL_RATE: f32 = 1000.0;

/// Particles from the cracks of the whole model as its fragments wake (dust, then smoke):
/// each fragment gives its share of the model's area, whatever the number of pieces.
const CRACK_DUST: f32 = 400.0;
const CRACK_SMOKE: f32 = 200.0;

/// Dust particles raised by the whole model striking the ground, each fragment its share of
/// the area.
const STRIKE_DUST: f32 = 300.0;

/// A strike raises dust from this downward speed up, in units of √(g L).
const STRIKE_SPEED: f32 = 0.15;

/// Sizes at birth, as fractions of the model's diagonal.
const SMOKE_SIZE: f32 = 0.06;
const DUST_SIZE: f32 = 0.035;

/// The most a billboard's opacity reaches: dozens overlap before the debris behind is hidden
/// (six at the peak leave a tenth of it, and they thin out as they spread).
pub const MAX_OPACITY: f32 = 0.35;

/// Smoke glows like the fireball for this share of its life, then greys.
pub const EMBER_SHARE: f32 = 0.04;
const EMBER: Vec3 = Vec3::new(1.0, 0.45, 0.12);

/// The colours of palette `n` of `particle_palette` (the last for a larger `n`), as
/// displayed: smoke, dust, and the ember young smoke glows with.
pub fn colours(n: u32) -> [Vec3; 3] {
    let (smoke, dust) = palette(n);
    [smoke, dust, EMBER]
}

fn palette(n: u32) -> (Vec3, Vec3) {
    PALETTES[(n as usize).min(PALETTES.len() - 1)]
}

/// The palettes of `particle_palette`: (smoke, dust), as displayed.
const PALETTES: [(Vec3, Vec3); 3] = [
    (Vec3::new(0.2, 0.19, 0.18), Vec3::new(0.66, 0.58, 0.47)),
    (Vec3::new(0.05, 0.05, 0.05), Vec3::new(0.28, 0.25, 0.22)),
    (Vec3::new(0.86, 0.86, 0.85), Vec3::new(0.86, 0.83, 0.76)),
];

/// One particle as a renderer draws it: `[x, y, z, half width, r, g, b, opacity]` (the
/// centre and half width in metres, the colour as displayed). The renderer's instance layout.
pub type ParticleRow = [f32; 8];

/// A particle to be born: its kind, where, moving how fast, its half width (m).
pub type Birth = (ParticleKind, Vec3, Vec3, f32);

/// How many particles each event gives off and where (a fragment's cracks as it wakes, its
/// strike on the ground, a fading fireball), from a seeded generator: the CPU's [`Smoke`] and
/// the GPU's (`compute::particles`) are born through this.
#[derive(Clone, Debug)]
pub struct Births {
    /// Particles per event, the defaults × `smoke_amount` / `dust_amount`.
    smoke_amount: f32,
    dust_amount: f32,
    /// Each fragment's share of the model's outer area.
    shares: Vec<f32>,
    diagonal: f32,
    time_unit: f32,
    /// Fireball smoke owed (a fraction of a particle carried between steps).
    owed: f32,
    rng: Uniform,
}

impl Births {
    /// The births of `sim`'s fragments and blasts, by its parameters, the generator at its seed.
    pub fn new(sim: &Simulation) -> Self {
        let p = sim.params();
        let area = &sim.fragments().area;
        let total: f32 = area.iter().map(|a| a.max(0.0)).sum();
        Self {
            smoke_amount: p.smoke_amount,
            dust_amount: p.dust_amount,
            shares: area.iter().map(|a| a.max(0.0) / total.max(1e-30)).collect(),
            diagonal: sim.scale().diagonal,
            time_unit: super::particles::time_unit(sim),
            owed: 0.0,
            rng: Uniform::new(0),
        }
    }

    /// Fragment `i` woke (the front crossed it) at `p`, moving at `v`, `reach` across: dust
    /// and smoke from its cracks, its share of the model's.
    pub fn crack(&mut self, i: usize, p: Vec3, v: Vec3, reach: f32, out: &mut Vec<Birth>) {
        let share = self.shares.get(i).copied().unwrap_or(0.0);
        let dust = self.rng.round(CRACK_DUST * share * self.dust_amount);
        let smoke = self.rng.round(CRACK_SMOKE * share * self.smoke_amount);
        for k in 0..dust + smoke {
            let (kind, size) = if k < dust {
                (ParticleKind::Dust, DUST_SIZE)
            } else {
                (ParticleKind::Smoke, SMOKE_SIZE)
            };
            let at = p + self.rng.direction() * (0.5 * reach);
            out.push((kind, at, v * 0.6, self.diagonal * size));
        }
    }

    /// Fragment `i` struck the ground at `at` falling at `speed` (m/s): a puff of dust.
    pub fn strike(&mut self, i: usize, at: Vec3, speed: f32, out: &mut Vec<Birth>) {
        let share = self.shares.get(i).copied().unwrap_or(0.0);
        for _ in 0..self.rng.round(STRIKE_DUST * share * self.dust_amount) {
            let u = self.rng.direction();
            let v = Vec3::new(u.x, u.y.abs() * 0.5, u.z) * (0.3 * speed);
            out.push((ParticleKind::Dust, at, v, self.diagonal * DUST_SIZE));
        }
    }

    /// The step of `dt` ending at `time`: smoke from each of `sim`'s fireballs that fades.
    pub fn fireballs(&mut self, sim: &Simulation, time: f32, dt: f32, out: &mut Vec<Birth>) {
        let size = self.diagonal * SMOKE_SIZE;
        for i in 0..sim.blast_count() {
            let Some(ball) = fireball(sim, i, time).filter(|b| b.heat < FADING_HEAT) else {
                continue;
            };
            self.owed += self.smoke_amount * FIREBALL_RATE * dt / self.time_unit.max(1e-9);
            while self.owed >= 1.0 {
                self.owed -= 1.0;
                let at = ball.centre + self.rng.direction() * (ball.radius * self.rng.next_f32());
                out.push((ParticleKind::Smoke, at, Vec3::ZERO, size));
            }
        }
    }
}

/// The smoke and dust of one simulation.
#[derive(Clone, Debug)]
pub struct Smoke {
    /// The law the particles follow.
    pub law: ParticleLaw,
    /// The particles.
    pub particles: Particles,
    budget: usize,
    palette: (Vec3, Vec3),
    /// The simulation's step count this follows.
    steps: u64,
    /// Each fragment's state and whether it touched the ground, after the last step seen.
    states: Vec<FragmentState>,
    grounded: Vec<bool>,
    falling: Vec<f32>,
    births: Births,
    born: Vec<Birth>,
}

impl Smoke {
    /// No particles yet, following `sim` from where it stands, with its parameters.
    pub fn new(sim: &Simulation) -> Self {
        let p = sim.params();
        let mut s = Self {
            law: ParticleLaw::for_simulation(sim),
            particles: Particles::new(),
            budget: p.particles as usize,
            palette: palette(p.particle_palette),
            steps: 0,
            states: Vec::new(),
            grounded: Vec::new(),
            falling: Vec::new(),
            births: Births::new(sim),
            born: Vec::new(),
        };
        s.restart(sim);
        s
    }

    fn restart(&mut self, sim: &Simulation) {
        let f = sim.fragments();
        self.law = ParticleLaw::for_simulation(sim);
        self.particles = Particles::new();
        self.steps = sim.steps();
        self.states.clone_from(&f.state);
        self.grounded.clone_from(&f.grounded);
        self.falling = f.velocity.iter().map(|v| v.y).collect();
        self.births = Births::new(sim);
    }

    /// Whether this follows `sim` as it stands: its next [`Smoke::step`] goes on from the
    /// last one rather than starting afresh.
    pub fn follows(&self, sim: &Simulation) -> bool {
        sim.steps() == self.steps && sim.fragments().len() == self.states.len()
    }

    /// Takes in the step `sim` has just taken: emits and moves the particles. A simulation
    /// that is not one step on from the last one seen (reset, or stepped without this) starts
    /// the smoke afresh from where it stands.
    pub fn step(&mut self, sim: &Simulation) {
        if sim.steps() != self.steps + 1 || sim.fragments().len() != self.states.len() {
            self.restart(sim);
            return;
        }
        self.steps = sim.steps();
        let dt = sim.params().tau;
        let mut born = std::mem::take(&mut self.born);
        self.watch_fragments(sim, &mut born);
        self.births.fireballs(sim, sim.time(), dt, &mut born);
        for &(kind, p, v, size) in &born {
            if self.particles.len() < self.budget && p.is_finite() && v.is_finite() {
                self.particles.emit(kind, p, v, size);
            }
        }
        born.clear();
        self.born = born;
        let law = self.law;
        self.particles.step(&law, dt, |p| air_velocity(sim, p));
    }

    /// The fragments that woke or struck the ground in the last step.
    fn watch_fragments(&mut self, sim: &Simulation, born: &mut Vec<Birth>) {
        let f = sim.fragments();
        let strike =
            STRIKE_SPEED * libm::sqrtf(sim.params().gravity.length() * sim.scale().diagonal);
        for i in 0..f.len() {
            let (p, v) = (f.position[i], f.velocity[i]);
            if self.states[i] == FragmentState::Still && f.state[i] != FragmentState::Still {
                self.births
                    .crack(i, p, v, libm::sqrtf(f.area[i].max(0.0)), born);
            }
            if f.grounded[i] && !self.grounded[i] && self.falling[i] < -strike {
                let ground = sim.params().ground_height().unwrap_or(p.y);
                let at = Vec3::new(p.x, ground, p.z);
                self.births.strike(i, at, -self.falling[i], born);
            }
            self.states[i] = f.state[i];
            self.grounded[i] = f.grounded[i];
            self.falling[i] = v.y;
        }
    }

    /// The particles as a renderer draws them, into `out` (cleared first): smoke glowing like
    /// the fireball when young and greying as it cools, dust the palette's earth colour.
    pub fn rows(&self, out: &mut Vec<ParticleRow>) {
        let p = &self.particles;
        let law = &self.law;
        let (smoke, dust) = self.palette;
        out.clear();
        out.extend((0..p.len()).map(|i| {
            let (size, opacity) = p.look(law, i);
            let young = (1.0 - p.ages[i] / (EMBER_SHARE * law.life.max(1e-6))).clamp(0.0, 1.0);
            let rgb = match p.kinds[i] {
                ParticleKind::Smoke => smoke.lerp(EMBER, young),
                ParticleKind::Dust => dust,
            };
            let c = p.positions[i];
            [
                c.x,
                c.y,
                c.z,
                size,
                rgb.x,
                rgb.y,
                rgb.z,
                opacity * MAX_OPACITY,
            ]
        }));
    }
}
