//! The GPU solver's per-frame driver: a [`GpuSimulation`] copy of a session's simulation,
//! stepped with the frame clock's steps, its transforms for the renderer to copy on the GPU,
//! and its state read back in the background every [`CHECKPOINT_MS`] into the session (for
//! the statistics, `settled`, picking, and resuming on a new device).
//!
//! The background work (the device's verdict on the passes, the read-backs) goes to a
//! [`Spawn`] the caller gives: `wasm_bindgen_futures::spawn_local` in the browser, a queue a
//! test drains natively.

use std::cell::RefCell;
use std::future::Future;
use std::pin::Pin;
use std::rc::Rc;

use super::GpuSimulation;
use crate::session::{Session, Solver};
use crate::sim::Checkpoint;

/// Runs a future in the background, to completion.
pub type Spawn = Rc<dyn Fn(Pin<Box<dyn Future<Output = ()>>>)>;

/// Milliseconds between two read-backs of the GPU's state.
pub const CHECKPOINT_MS: f64 = 150.0;

/// A read-back that came back: the generation of the session's simulation the GPU copy
/// followed when it was asked for, and the state.
type Returned = Rc<RefCell<Option<(u64, Result<Checkpoint, String>)>>>;

/// The GPU copy of a session's simulation.
struct Compute {
    sim: GpuSimulation,
    /// The generation of the session's simulation this copy follows.
    base: u64,
    returned: Returned,
    in_flight: bool,
    last_read: f64,
    /// The device's verdict on the pipelines and buffers made for this copy: `None` until it
    /// comes back, then the validation error if there was one (WebGPU reports them late, as
    /// console warnings, and an invalid pipeline silently does nothing).
    verdict: Rc<RefCell<Option<Result<(), String>>>>,
}

/// What a frame draws from the GPU solver.
pub struct Stepped {
    /// Steps taken in all.
    pub steps: u64,
    /// Whether any were taken this frame.
    pub moved: bool,
}

/// The GPU solver of one view: the copy it steps (none with the CPU solver) and where its
/// background work runs.
pub struct GpuSolver {
    compute: Option<Compute>,
    spawn: Spawn,
}

impl GpuSolver {
    /// A solver with no copy yet, whose background work goes to `spawn`.
    pub fn new(spawn: Spawn) -> Self {
        Self {
            compute: None,
            spawn,
        }
    }

    /// The GPU simulation's transforms and fragment count, for the renderer, when there is a
    /// copy.
    pub fn transforms(&self) -> Option<(&wgpu::Buffer, u32)> {
        let c = self.compute.as_ref()?;
        Some((c.sim.transforms(), c.sim.len() as u32))
    }

    /// The GPU simulation's smoke and dust billboards and their slot count, for the renderer,
    /// when the copy steps them.
    pub fn particles(&self) -> Option<(&wgpu::Buffer, u32)> {
        Some(self.compute.as_ref()?.sim.particles()?.rows())
    }

    /// Drops the copy (a lost device): the next [`GpuSolver::run`] makes it anew.
    pub fn forget(&mut self) {
        self.compute = None;
    }

    /// Runs the GPU solver's part of a frame at `now` (ms): takes a returned checkpoint into
    /// `session`, makes the GPU copy anew when the session's simulation changed (a reset, a
    /// new blast point or settings, a new device: the CPU first replays to the GPU's last
    /// step), runs the steps the clock asked for, and starts a read-back when one is due.
    /// `None` with the CPU solver.
    ///
    /// # Errors
    /// The simulation cannot run on this device (too many blasts, a grid too large): the
    /// caller hands the blast to the CPU.
    pub fn run(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        session: &mut Session,
        now: f64,
    ) -> Result<Option<Stepped>, String> {
        run(&mut self.compute, &self.spawn, device, queue, session, now)
    }
}

fn run(
    compute: &mut Option<Compute>,
    spawn: &Spawn,
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    session: &mut Session,
    now: f64,
) -> Result<Option<Stepped>, String> {
    if session.solver() != Solver::Gpu {
        *compute = None;
        return Ok(None);
    }
    let rejected = compute
        .as_ref()
        .and_then(|c| match c.verdict.borrow().as_ref() {
            Some(Err(e)) => Some(e.clone()),
            _ => None,
        });
    if let Some(e) = rejected {
        *compute = None;
        return Err(e);
    }
    if let Some(c) = compute.as_mut() {
        if let Err(e) = c.take_returned(session) {
            *compute = None;
            return Err(e);
        }
    }
    let generation = session.scene().sim.generation();
    if compute.as_ref().map(|c| c.base) != Some(generation) {
        session.catch_up();
        *compute = Some(Compute::new(device, &session.scene().sim, now, spawn)?);
    }
    let Some(c) = compute.as_mut() else {
        return Ok(None);
    };
    let steps = session.take_remote_steps();
    if steps > 0 {
        if let Some(p) = c.sim.particles_mut() {
            p.emit_births(queue, &session.scene().sim, steps);
        }
        c.sim.step(device, queue, steps);
    }
    session.remote_stepped_to(c.base, c.sim.steps());
    // While stepping, every CHECKPOINT_MS; once the clock stops (paused, or the tab idle), at
    // once, so that what the page reads of a paused blast is the blast shown.
    let behind = session.scene().sim.steps() < c.sim.steps();
    let due = (steps > 0 && now - c.last_read >= CHECKPOINT_MS) || (steps == 0 && behind);
    if due && !c.in_flight && c.is_valid() {
        c.begin_read(device, queue, now, spawn);
    }
    // Once every piece has been reached and has come to rest (as of the last read-back; a
    // resting piece stays at rest), further steps change nothing drawn but the front: the
    // renderer then compares the frame as on the CPU and skips it when it would not change.
    let f = session.scene().sim.fragments();
    let smoke_gone = c
        .sim
        .particles()
        .is_none_or(|p| c.sim.time() >= p.alive_until());
    let at_rest = session.settled() && f.count(crate::sim::FragmentState::Still) == 0 && smoke_gone;
    Ok(Some(Stepped {
        steps: c.sim.steps(),
        moved: steps > 0 && !at_rest,
    }))
}

impl Compute {
    /// A GPU copy of `sim`, the device's verdict on it to come.
    fn new(
        device: &wgpu::Device,
        sim: &crate::sim::Simulation,
        now: f64,
        spawn: &Spawn,
    ) -> Result<Self, String> {
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let gpu = GpuSimulation::new(device, sim).map(|mut gpu| {
            // Without the storage buffers for them, the blast runs without smoke and dust.
            if sim.params().particles > 0 {
                let _ = gpu.attach_particles(device, sim);
            }
            gpu
        });
        let check = scope.pop();
        let gpu = gpu?;
        let verdict: Rc<RefCell<Option<Result<(), String>>>> = Rc::default();
        let slot = Rc::clone(&verdict);
        spawn(Box::pin(async move {
            let result = match check.await {
                Some(e) => Err(format!("the device rejected the compute passes: {e}")),
                None => Ok(()),
            };
            *slot.borrow_mut() = Some(result);
        }));
        Ok(Self {
            sim: gpu,
            base: sim.generation(),
            returned: Rc::default(),
            in_flight: false,
            last_read: now,
            verdict,
        })
    }

    /// Whether the device has accepted the compute passes (no read-back before: it would
    /// hand back a state that never moved).
    fn is_valid(&self) -> bool {
        matches!(*self.verdict.borrow(), Some(Ok(())))
    }

    /// Starts reading the state back; it lands in `returned`.
    fn begin_read(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, now: f64, spawn: &Spawn) {
        self.in_flight = true;
        self.last_read = now;
        let reading = self.sim.begin_checkpoint(device, queue);
        let (slot, base) = (Rc::clone(&self.returned), self.base);
        spawn(Box::pin(async move {
            let result = reading.await;
            *slot.borrow_mut() = Some((base, result));
        }));
    }

    /// Installs a checkpoint that came back, if the session's simulation is still the one it
    /// was read for; the copy then follows the simulation's new generation.
    ///
    /// # Errors
    /// The state read back does not fit (a non-finite position): the blast goes to the CPU,
    /// which replays from the last good checkpoint.
    fn take_returned(&mut self, session: &mut Session) -> Result<(), String> {
        let Some((base, result)) = self.returned.borrow_mut().take() else {
            return Ok(());
        };
        self.in_flight = false;
        let current = session.scene().sim.generation();
        // A failed read-back means the device went away: the view's loss handling takes over.
        if let Ok(checkpoint) = result {
            if base == self.base && base == current {
                session
                    .install_checkpoint(&checkpoint)
                    .map_err(|e| e.to_string())?;
                self.base = session.scene().sim.generation();
            }
        }
        Ok(())
    }
}
