//! Where a session's blast is stepped: on the CPU ([`crate::sim::Simulation`], the reference,
//! and the only solver natively unless asked), or on the GPU (a copy of the simulation in
//! compute shaders, `crate::compute::GpuSimulation`, which the view owns).
//!
//! With the GPU solver the session's own simulation is not stepped: the frame clock's steps
//! go to the view ([`Session::take_gpu_steps`]), which runs them on the GPU and reads the
//! state back now and then ([`Session::install_checkpoint`]). Statistics, `settled` and
//! picking read that checkpoint; the time shown is the GPU's. When the device is lost the CPU
//! replays from the last checkpoint to the GPU's step ([`Session::catch_up`]), so the next
//! device resumes the same simulation.

use super::{Session, SessionError};
use crate::sim::Checkpoint;

/// The solver a session steps its blast with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Solver {
    /// The simulation on the CPU.
    #[default]
    Cpu,
    /// The simulation in compute shaders (WebGPU, or Vulkan/Metal/DX12 natively).
    Gpu,
}

impl Solver {
    /// `cpu` or `gpu`.
    pub fn name(self) -> &'static str {
        match self {
            Solver::Cpu => "cpu",
            Solver::Gpu => "gpu",
        }
    }

    /// The solver named `name` (`cpu` or `gpu`).
    ///
    /// # Errors
    /// Any other name.
    pub fn parse(name: &str) -> Result<Self, SessionError> {
        match name {
            "cpu" => Ok(Solver::Cpu),
            "gpu" => Ok(Solver::Gpu),
            other => Err(SessionError::unknown("solver", other, "cpu or gpu")),
        }
    }
}

/// The GPU solver's side of a session.
#[derive(Clone, Debug, Default)]
pub(super) struct Lead {
    pub solver: Solver,
    /// Steps asked for since the view last took them, and the generation of the session's
    /// simulation they were asked at: a reset, a new blast point or settings drop them.
    pub due: (u32, u64),
    /// The GPU simulation as the view last reported it: the generation of the session's
    /// simulation it was made from or last synchronised with, and its step count.
    pub gpu: Option<(u64, u64)>,
}

impl Session {
    /// The solver in force.
    pub fn solver(&self) -> Solver {
        self.lead.solver
    }

    /// Steps the blast with `solver` from the next frame on. Switching to the CPU first
    /// replays on the CPU what the GPU has run since its last checkpoint.
    pub fn set_solver(&mut self, solver: Solver) {
        if solver == Solver::Cpu {
            // What the GPU has run, and what it was asked for and has not run yet.
            let due = self.due_now();
            self.catch_up();
            for _ in 0..due {
                self.scene.sim.step();
            }
            self.lead.gpu = None;
        }
        self.lead.due = (0, 0);
        self.lead.solver = solver;
    }

    /// The steps asked for that still apply to the session's simulation.
    fn due_now(&self) -> u32 {
        let (steps, generation) = self.lead.due;
        if generation == self.scene.sim.generation() {
            steps
        } else {
            0
        }
    }

    /// The steps the GPU solver is to take now (those the frame clock, or
    /// [`Session::step_once`], asked for since the last call).
    pub fn take_gpu_steps(&mut self) -> u32 {
        let due = self.due_now();
        self.lead.due = (0, 0);
        due
    }

    /// Asks the GPU solver for `steps` more (the clock's, or a single step).
    pub(super) fn ask_gpu(&mut self, steps: u32) {
        let generation = self.scene.sim.generation();
        let before = self.due_now();
        self.lead.due = (before.saturating_add(steps), generation);
    }

    /// The steps asked for follow the session's simulation into its new generation (a
    /// checkpoint or a replay moved it on without changing what the blast is).
    fn carry_due(&mut self, before: u64) {
        if self.lead.due.1 == before {
            self.lead.due.1 = self.scene.sim.generation();
        }
    }

    /// The view reports that its GPU simulation, a copy of the session's simulation at
    /// generation `base` ([`crate::sim::Simulation::generation`]), has taken `steps` steps
    /// in all.
    pub fn gpu_stepped_to(&mut self, base: u64, steps: u64) {
        self.lead.gpu = Some((base, steps));
    }

    /// The GPU's step count, while its copy follows the session's simulation (nothing has
    /// changed that since: no reset, new blast point or settings).
    fn gpu_steps(&self) -> Option<u64> {
        let (base, steps) = self.lead.gpu?;
        (self.lead.solver == Solver::Gpu && base == self.scene.sim.generation()).then_some(steps)
    }

    /// The steps the blast shown has taken: the GPU's where it leads.
    pub fn shown_steps(&self) -> u64 {
        let cpu = self.scene.sim.steps();
        self.gpu_steps().map_or(cpu, |gpu| gpu.max(cpu))
    }

    /// Takes the GPU's state, read back at a whole step, into the session's simulation.
    ///
    /// # Errors
    /// A checkpoint of another simulation (the model, the cut or the settings changed while
    /// it was read); nothing changes then.
    pub fn install_checkpoint(&mut self, c: &Checkpoint) -> Result<(), SessionError> {
        let before = self.scene.sim.generation();
        self.scene
            .sim
            .restore(c)
            .map_err(|message| SessionError::Checkpoint { message })?;
        self.carry_due(before);
        self.follow_debris();
        Ok(())
    }

    /// Steps the session's simulation on the CPU up to the GPU's last reported step (after
    /// the device was lost, or before handing the blast to the CPU): the same simulation,
    /// replayed from the last checkpoint.
    pub fn catch_up(&mut self) {
        let before = self.scene.sim.generation();
        if let Some(target) = self.gpu_steps() {
            while self.scene.sim.steps() < target {
                self.scene.sim.step();
            }
        }
        self.carry_due(before);
        self.follow_debris();
    }
}
