//! The smoke and dust a session shows ([`crate::sim::smoke`]): stepped here beside the
//! session's own simulation (the CPU solver on this thread), or received from the step worker,
//! which steps them beside its copy and sends their rows with each reply. Only while the view
//! shows them (`show_smoke`): hidden, none are stepped, and shown again they start from where
//! the blast stands.

use super::Session;
use crate::sim::smoke::{ParticleRow, Smoke};
use crate::sim::Simulation;

/// The particles shown, and where they come from.
#[derive(Clone, Debug, Default)]
pub(super) struct Cloud {
    /// The particles stepped on this thread (none while a worker steps them).
    smoke: Option<Smoke>,
    /// What a renderer draws, current unless `stale`.
    rows: Vec<ParticleRow>,
    stale: bool,
    /// Counts every change of `rows`, for a renderer's upload.
    revision: u64,
    /// The simulation step the rows belong to.
    steps: u64,
}

impl Cloud {
    /// Takes one step of `sim`, and of its particles when `shown` (they start with the step
    /// after the blast started again, or after they were shown again).
    pub fn step(&mut self, sim: &mut Simulation, shown: bool) {
        if !shown || sim.params().particles == 0 {
            self.clear();
            sim.step();
            return;
        }
        if !self.smoke.as_ref().is_some_and(|s| s.follows(sim)) {
            self.smoke = Some(Smoke::new(sim));
        }
        sim.step();
        if let Some(smoke) = &mut self.smoke {
            smoke.step(sim);
        }
        self.steps = sim.steps();
        self.stale = true;
        self.revision += 1;
    }

    /// Installs the rows the step worker sent with `sim`'s current state.
    pub fn receive(&mut self, sim: &Simulation, rows: Vec<ParticleRow>) {
        self.smoke = None;
        if rows.is_empty() && self.rows.is_empty() {
            return;
        }
        self.rows = rows;
        self.stale = false;
        self.steps = sim.steps();
        self.revision += 1;
    }

    /// Drops every particle (hidden, or the blast started again).
    pub fn clear(&mut self) {
        self.smoke = None;
        if !self.rows.is_empty() || self.stale {
            self.rows.clear();
            self.stale = false;
            self.revision += 1;
        }
    }

    /// The rows to draw for `sim` and their revision; none for another step of it (reset,
    /// new settings or cut since they were made).
    pub fn rows(&mut self, sim: &Simulation) -> (&[ParticleRow], u64) {
        if self.steps != sim.steps() {
            self.clear();
            self.steps = sim.steps();
        }
        if self.stale {
            if let Some(smoke) = &self.smoke {
                smoke.rows(&mut self.rows);
            }
            self.stale = false;
        }
        (&self.rows, self.revision)
    }

    /// How many particles there are now.
    pub fn len(&self) -> usize {
        match (&self.smoke, self.stale) {
            (Some(s), true) => s.particles.len(),
            _ => self.rows.len(),
        }
    }
}

impl Session {
    /// The smoke and dust to draw ([`ParticleRow`]s) and a revision that changes whenever
    /// they do: a renderer uploads them when it has not seen that revision. Empty unless the
    /// view shows smoke (`show_smoke`) and the CPU solver steps the blast (here or in the
    /// step worker): the GPU solver's stay on the GPU (`compute::particles`).
    pub fn particles(&mut self) -> (&[ParticleRow], u64) {
        if !self.view.show_smoke {
            self.cloud.clear();
        }
        self.cloud.rows(&self.scene.sim)
    }

    /// Smoke and dust particles shown now.
    pub fn particle_count(&self) -> usize {
        if self.cloud.steps == self.scene.sim.steps() {
            self.cloud.len()
        } else {
            0
        }
    }
}
