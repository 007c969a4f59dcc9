//! Where a session's blast is stepped: on the CPU ([`crate::sim::Simulation`], the reference,
//! and the only solver natively unless asked), on the GPU (a copy of the simulation in
//! compute shaders, `crate::compute::GpuSimulation`, which the view owns), or on the CPU of
//! another thread (a copy in a worker, driven through [`super::Relay`]).
//!
//! With the GPU and worker solvers the session's own simulation is not stepped: the frame
//! clock's steps go to the view ([`Session::take_remote_steps`]), which runs them elsewhere
//! and hands the state back ([`Session::install_checkpoint`]: the GPU now and then, the
//! worker every frame). Statistics, `settled` and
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
    /// The simulation on the CPU of another thread (the browser's step worker): the same
    /// numbers as [`Solver::Cpu`], off the thread that draws.
    Worker,
}

impl Solver {
    /// `cpu` or `gpu` (the worker's is the CPU solver: [`Solver::thread`] tells them apart).
    pub fn name(self) -> &'static str {
        match self {
            Solver::Cpu | Solver::Worker => "cpu",
            Solver::Gpu => "gpu",
        }
    }

    /// Where the steps run as seen from the thread that draws: `worker` or `page`.
    pub fn thread(self) -> &'static str {
        match self {
            Solver::Worker => "worker",
            Solver::Cpu | Solver::Gpu => "page",
        }
    }

    /// Whether the steps are taken elsewhere (the GPU, a worker) and the session's own
    /// simulation only receives their state.
    pub fn is_remote(self) -> bool {
        self != Solver::Cpu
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

/// The remote solvers' side of a session (the GPU's, the worker's).
#[derive(Clone, Debug, Default)]
pub(super) struct Lead {
    pub solver: Solver,
    /// Steps asked for since the view last took them, and the generation of the session's
    /// simulation they were asked at: a reset, a new blast point or settings drop them.
    pub due: (u32, u64),
    /// The remote copy as the view last reported it: the generation of the session's
    /// simulation it was made from or last synchronised with, and its step count.
    pub remote: Option<(u64, u64)>,
}

impl Session {
    /// The solver in force.
    pub fn solver(&self) -> Solver {
        self.lead.solver
    }

    /// Steps the blast with `solver` from the next frame on. Switching to the CPU first
    /// replays on the CPU what the remote solver has run since its last checkpoint; switching
    /// between remote solvers lets the next one start from the session's state.
    pub fn set_solver(&mut self, solver: Solver) {
        if solver == Solver::Cpu {
            // What the remote copy has run, and what it was asked for and has not run yet.
            let due = self.due_now();
            self.catch_up();
            for _ in 0..due {
                self.step_here();
            }
            self.lead.remote = None;
        } else if solver != self.lead.solver {
            self.catch_up();
            self.lead.remote = None;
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

    /// The steps the remote solver is to take now (those the frame clock, or
    /// [`Session::step_once`], asked for since the last call).
    pub fn take_remote_steps(&mut self) -> u32 {
        let due = self.due_now();
        self.lead.due = (0, 0);
        due
    }

    /// Asks the remote solver for `steps` more (the clock's, or a single step).
    pub(super) fn ask_remote(&mut self, steps: u32) {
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

    /// The view reports that its remote copy of the session's simulation at generation
    /// `base` ([`crate::sim::Simulation::generation`]) has taken `steps` steps in all.
    pub fn remote_stepped_to(&mut self, base: u64, steps: u64) {
        self.lead.remote = Some((base, steps));
    }

    /// The remote copy's step count, while it follows the session's simulation (nothing has
    /// changed that since: no reset, new blast point or settings).
    fn remote_steps(&self) -> Option<u64> {
        let (base, steps) = self.lead.remote?;
        (self.lead.solver.is_remote() && base == self.scene.sim.generation()).then_some(steps)
    }

    /// The steps the blast shown has taken: with a remote solver, those it has been asked
    /// for (its copy's, and those the clock or [`Session::step_once`] asked for since), so
    /// that the time shown moves at once; the state shown follows within a frame or so.
    pub fn shown_steps(&self) -> u64 {
        let cpu = self.scene.sim.steps();
        let remote = self.remote_steps().map_or(cpu, |remote| remote.max(cpu));
        remote + u64::from(self.due_now())
    }

    /// Takes the remote solver's state, at a whole step, into the session's simulation.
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

    /// Steps the session's simulation on the CPU up to the remote copy's last reported step
    /// (after the device was lost, or before handing the blast to the CPU): the same
    /// simulation, replayed from the last checkpoint. For the GPU solver only, whose
    /// checkpoints are whole: the worker's motion-only states lag in their fields, and its
    /// replay starts from its last whole state ([`super::Relay::hand_back`]).
    pub fn catch_up(&mut self) {
        let before = self.scene.sim.generation();
        let gpu = (self.lead.solver == Solver::Gpu)
            .then(|| self.remote_steps())
            .flatten();
        if let Some(target) = gpu {
            while self.scene.sim.steps() < target {
                self.step_here();
            }
        }
        self.carry_due(before);
        self.follow_debris();
    }
}
