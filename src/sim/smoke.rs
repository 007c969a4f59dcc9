//! Where smoke and dust come from, stepped beside the simulation ([`Smoke::step`] after each
//! [`Simulation::step`]): it watches what the step did and emits
//! - **dust and smoke from the cracks** as each fragment wakes (the front crossing the model's
//!   surface), at the fragment, moving with it;
//! - **smoke from the fireball** as it fades (its heat below [`FADING_HEAT`]), inside it;
//! - **a puff of dust** where a falling fragment strikes the ground.
//!
//! Then every particle moves by the law of [`super::particles`] in the air of
//! [`air_velocity`]. The same steps give the same particles (a seeded generator, advanced
//! only here), natively and in wasm.

use glam::Vec3;

use super::effects::fireball;
use super::particles::{air_velocity, ParticleKind, ParticleLaw, Particles};
use super::{FragmentState, Simulation};

/// The most particles a scene holds by default.
pub const DEFAULT_BUDGET: usize = 6000;

/// Below this heat (v(0, t) / u) the fireball gives off smoke.
pub const FADING_HEAT: f32 = 0.6;

/// Smoke particles a fading fireball gives off per second of the model's time scale.
const FIREBALL_RATE: f32 = 600.0;

/// Particles from each fragment's cracks as it wakes (dust, then smoke).
const CRACK_DUST: u32 = 2;
const CRACK_SMOKE: u32 = 1;

/// Dust particles in the puff of a fragment striking the ground.
const STRIKE_DUST: u32 = 3;

/// A strike raises dust from this downward speed up, in units of √(g L).
const STRIKE_SPEED: f32 = 0.15;

/// Sizes at birth, as fractions of the model's diagonal.
const SMOKE_SIZE: f32 = 0.06;
const DUST_SIZE: f32 = 0.035;

/// The smoke and dust of one simulation.
#[derive(Clone, Debug)]
pub struct Smoke {
    /// The law the particles follow.
    pub law: ParticleLaw,
    /// The particles.
    pub particles: Particles,
    budget: usize,
    /// The simulation's step count this follows.
    steps: u64,
    /// Each fragment's state and whether it touched the ground, after the last step seen.
    states: Vec<FragmentState>,
    grounded: Vec<bool>,
    falling: Vec<f32>,
    /// Fireball smoke owed (a fraction of a particle carried between steps).
    owed: f32,
    rng: u64,
}

impl Smoke {
    /// No particles yet, following `sim` from where it stands, at most `budget` of them.
    pub fn new(sim: &Simulation, budget: usize) -> Self {
        let mut s = Self {
            law: ParticleLaw::for_simulation(sim),
            particles: Particles::new(),
            budget,
            steps: 0,
            states: Vec::new(),
            grounded: Vec::new(),
            falling: Vec::new(),
            owed: 0.0,
            rng: 0,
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
        self.owed = 0.0;
        self.rng = 0x9e37_79b9_7f4a_7c15;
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
        self.emit_from_fragments(sim);
        self.emit_from_fireballs(sim, dt);
        let law = self.law;
        self.particles.step(&law, dt, |p| air_velocity(sim, p));
    }

    fn emit_from_fragments(&mut self, sim: &Simulation) {
        let f = sim.fragments();
        let diagonal = sim.scale().diagonal;
        let strike = STRIKE_SPEED * libm::sqrtf(sim.params().gravity.length() * diagonal);
        for i in 0..f.len() {
            let (p, v) = (f.position[i], f.velocity[i]);
            let reach = libm::sqrtf(f.area[i].max(0.0));
            if self.states[i] == FragmentState::Still && f.state[i] != FragmentState::Still {
                for k in 0..CRACK_DUST + CRACK_SMOKE {
                    let kind = if k < CRACK_DUST {
                        ParticleKind::Dust
                    } else {
                        ParticleKind::Smoke
                    };
                    let at = p + self.unit() * (0.5 * reach);
                    let size = diagonal
                        * if k < CRACK_DUST {
                            DUST_SIZE
                        } else {
                            SMOKE_SIZE
                        };
                    self.emit(kind, at, v * 0.6, size);
                }
            }
            if f.grounded[i] && !self.grounded[i] && self.falling[i] < -strike {
                let speed = -self.falling[i];
                for _ in 0..STRIKE_DUST {
                    let u = self.unit();
                    let out = Vec3::new(u.x, u.y.abs() * 0.5, u.z) * (0.3 * speed);
                    let ground = sim.params().ground_height().unwrap_or(p.y);
                    self.emit(
                        ParticleKind::Dust,
                        Vec3::new(p.x, ground, p.z),
                        out,
                        diagonal * DUST_SIZE,
                    );
                }
            }
            self.states[i] = f.state[i];
            self.grounded[i] = f.grounded[i];
            self.falling[i] = v.y;
        }
    }

    fn emit_from_fireballs(&mut self, sim: &Simulation, dt: f32) {
        let time_scale = self.law.time_unit;
        let size = sim.scale().diagonal * SMOKE_SIZE;
        for i in 0..sim.blast_count() {
            let Some(ball) = fireball(sim, i, sim.time()).filter(|b| b.heat < FADING_HEAT) else {
                continue;
            };
            self.owed += FIREBALL_RATE * dt / time_scale.max(1e-9);
            while self.owed >= 1.0 {
                self.owed -= 1.0;
                let at = ball.centre + self.unit() * (ball.radius * self.next());
                self.emit(ParticleKind::Smoke, at, Vec3::ZERO, size);
            }
        }
    }

    fn emit(&mut self, kind: ParticleKind, p: Vec3, v: Vec3, size: f32) {
        if self.particles.len() < self.budget && p.is_finite() && v.is_finite() {
            self.particles.emit(kind, p, v, size);
        }
    }

    /// A uniform value in [0, 1).
    fn next(&mut self) -> f32 {
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 7;
        self.rng ^= self.rng << 17;
        (self.rng >> 40) as f32 / (1u64 << 24) as f32
    }

    /// A direction, uniform on the sphere.
    fn unit(&mut self) -> Vec3 {
        let z = 2.0 * self.next() - 1.0;
        let a = std::f32::consts::TAU * self.next();
        let r = libm::sqrtf((1.0 - z * z).max(0.0));
        Vec3::new(r * libm::cosf(a), z, r * libm::sinf(a))
    }
}
