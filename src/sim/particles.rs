//! Smoke and dust carried by the air behind the front: the law each particle follows, on the
//! CPU (the renderer's billboards and the GPU's twin are built on it).
//!
//! The air moves radially away from each blast point at the field's speed, `v(r) r̂` (the
//! same grid the fragments sample, summed over the blasts gone off); particles are carried at
//! a share of it ([`AIR_SHARE`]). A particle relaxes toward that velocity with its drag time
//! `τ` (exactly, over a step: `w ← a + (w − a)·e^(−dt/τ)`),
//! and besides that, as it would in still air:
//! - **smoke** rises: a buoyancy `b·heat` upward that fades as the smoke cools (its heat decays
//!   with the lifetime), so it rises at `b·heat·τ` in still air;
//! - **dust** settles: gravity against the drag, a terminal speed `|g|·τ` downward; it stops
//!   on the ground.
//!
//! Each particle grows as it spreads (its size ×(1 + growth·age/life)) and fades over its
//! life. All times are the model's (scaled by √(L/g) with everything else), and the law is the
//! same bits natively and in wasm (libm's `expf`).

use glam::Vec3;

use crate::math::Length;

use super::Simulation;

/// What a particle is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum ParticleKind {
    /// Hot smoke from the fireball and the cracks: rises while warm.
    Smoke = 0,
    /// Dust from the ground and the broken surfaces: settles.
    Dust = 1,
}

/// The coefficients of the law, in the model's units (from the blast's scaled parameters).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleLaw {
    /// The model's time unit (s): √(L_ref / 9.81 m/s²) × √λ, 0.2 s for the teapot.
    pub time_unit: f32,
    /// Drag time of smoke (s): how fast it takes up the air's velocity.
    pub smoke_drag_time: f32,
    /// Drag time of dust (s): its settling speed in still air is |g| times this.
    pub dust_drag_time: f32,
    /// Buoyancy of smoke at full heat (m/s²), upward.
    pub buoyancy: f32,
    /// Gravity (m/s²), the simulation's.
    pub gravity: Vec3,
    /// Ground height (world y), if there is a ground.
    pub ground: Option<f32>,
    /// Lifetime (s): the `particle_life` parameter (scaled with the model).
    pub life: f32,
    /// How much a particle has grown at the end of its life (size × (1 + growth)).
    pub growth: f32,
    /// The share of the field's speed the particles are carried at ([`AIR_SHARE`]).
    pub air_share: f32,
}

/// The share of the field's speed smoke and dust are carried at. The field is the blast's
/// wind as the fragments feel it (they weigh grams to kilograms and are pushed through its
/// gradient): tens of metres a second at the teapot's scale for a few tenths of a second.
/// Carried at all of it, a puff leaves a 0.4 m model's view in a tenth of a second; at this
/// share the cloud billows out to about twice the model's size, as the debris does.
pub const AIR_SHARE: f32 = 0.05;

impl ParticleLaw {
    /// The law for `sim`'s blast: times in the model's time unit [`ParticleLaw::time_unit`]
    /// (√(L_ref/9.81 m/s²) × √λ, the scale rule's; not the simulation's own gravity, which
    /// may be 0), lengths from its diagonal.
    pub fn for_simulation(sim: &Simulation) -> Self {
        let p = sim.params();
        let t_s = time_unit(sim);
        Self {
            time_unit: t_s,
            smoke_drag_time: 0.1 * t_s,
            dust_drag_time: 0.05 * t_s,
            // Rises about a diagonal in its lifetime while hot.
            // (an acceleration: the same at every scale)
            buoyancy: 2.5 * 9.81,
            gravity: p.gravity,
            ground: p.ground_height(),
            life: p.particle_life,
            growth: 3.0,
            air_share: AIR_SHARE,
        }
    }
}

/// The model's time unit (s) of `sim`: √(L_ref / 9.81 m/s²) × √λ.
pub fn time_unit(sim: &Simulation) -> f32 {
    libm::sqrtf(super::REFERENCE_SIZE / 9.81) * sim.scale().time_scale()
}

/// The share of its life a particle takes to fade in (60 ms of the teapot's 3 s).
pub const FADE_IN: f32 = 0.02;

/// The particles of one blast scene, in arrays.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles {
    /// Positions (m).
    pub positions: Vec<Vec3>,
    /// Velocities (m/s).
    pub velocities: Vec<Vec3>,
    /// Age (s).
    pub ages: Vec<f32>,
    /// Size at birth (m): a billboard's half width.
    pub sizes: Vec<f32>,
    /// Kind.
    pub kinds: Vec<ParticleKind>,
}

impl Particles {
    /// No particles.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Adds one at `p` moving at `v`, of half width `size`.
    pub fn emit(&mut self, kind: ParticleKind, p: Vec3, v: Vec3, size: f32) {
        self.positions.push(p);
        self.velocities.push(v);
        self.ages.push(0.0);
        self.sizes.push(size);
        self.kinds.push(kind);
    }

    /// Steps every particle by `dt` in the air `air(p)` moves at (m/s), then drops those
    /// older than the law's lifetime (the order of the others kept).
    pub fn step(&mut self, law: &ParticleLaw, dt: f32, air: impl Fn(Vec3) -> Vec3) {
        // The decay over a step of each kind's drag, once (the same bits as per particle).
        let decay = |tau: f32| libm::expf(-dt / tau.max(1e-9));
        let (smoke_keep, dust_keep) = (decay(law.smoke_drag_time), decay(law.dust_drag_time));
        let cooling = -3.0 / law.life.max(1e-6);
        for i in 0..self.len() {
            let (kind, age) = (self.kinds[i], self.ages[i]);
            let (tau, keep, pull) = match kind {
                ParticleKind::Smoke => {
                    let heat = libm::expf(cooling * age);
                    let up = Vec3::Y * (law.buoyancy * heat);
                    (law.smoke_drag_time, smoke_keep, up)
                }
                ParticleKind::Dust => (law.dust_drag_time, dust_keep, law.gravity),
            };
            let (p, v) = (self.positions[i], self.velocities[i]);
            // The velocity the particle tends to: the air's plus what the pull gives against
            // the drag; reached exactly as e^(−dt/τ), the position by the same exponential.
            let target = air(p) * law.air_share + pull * tau;
            let v_new = target + (v - target) * keep;
            let mut p_new = p + target * dt + (v - target) * (tau * (1.0 - keep));
            let mut v_new = v_new;
            if let Some(ground) = law.ground {
                if p_new.y < ground {
                    p_new.y = ground;
                    v_new = Vec3::ZERO;
                }
            }
            self.positions[i] = p_new;
            self.velocities[i] = v_new;
            self.ages[i] = age + dt;
        }
        self.retain(|age| age < law.life);
    }

    fn retain(&mut self, keep: impl Fn(f32) -> bool) {
        let mut w = 0;
        for r in 0..self.len() {
            if keep(self.ages[r]) {
                self.positions[w] = self.positions[r];
                self.velocities[w] = self.velocities[r];
                self.ages[w] = self.ages[r];
                self.sizes[w] = self.sizes[r];
                self.kinds[w] = self.kinds[r];
                w += 1;
            }
        }
        self.positions.truncate(w);
        self.velocities.truncate(w);
        self.ages.truncate(w);
        self.sizes.truncate(w);
        self.kinds.truncate(w);
    }

    /// Particle `i`'s half width now (it grows as it spreads) and opacity (0 to 1: it fades
    /// in over the first [`FADE_IN`] of its life and out over the rest).
    pub fn look(&self, law: &ParticleLaw, i: usize) -> (f32, f32) {
        let x = (self.ages[i] / law.life.max(1e-6)).clamp(0.0, 1.0);
        let size = self.sizes[i] * (1.0 + law.growth * x);
        let fade_in = (x / FADE_IN).min(1.0);
        let fade_out = (1.0 - x) * (1.0 - x);
        (size, fade_in * fade_out)
    }
}

/// The air's velocity at `p` in `sim`: each blast gone off moves it radially away from its
/// point at its field's speed there.
pub fn air_velocity(sim: &Simulation, p: Vec3) -> Vec3 {
    let mut w = Vec3::ZERO;
    for i in 0..sim.blast_count() {
        let b = sim.blast(i);
        if sim.time() < b.delay {
            continue;
        }
        let speed = crate::math::non_negative(sim.field(i).speed_at(p));
        let r = p - b.point;
        let len = r.norm();
        if len > 1e-9 && speed > 0.0 {
            w += r * (speed / len);
        }
    }
    w
}
