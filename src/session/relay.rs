//! The blast stepped on another thread: the page's side ([`Relay`]) and the worker's
//! ([`StepServer`]), talking in [`Packed`] messages that the platform carries (the browser
//! posts them between the page and a dedicated worker, arrays transferred; the tests hand
//! them over in place).
//!
//! The worker holds a copy of the session's simulation, made from what the session shows
//! (its fragments' [`Bodies`](crate::sim::Bodies) when the cut changed, its settings and blasts, and its state
//! when it is not at rest) each
//! time the session's simulation changes by a user's action (a reset, a new blast point,
//! settings or cut). Each frame the page sends the steps its clock asked for; the worker
//! takes them and sends back the fragments' motion state, which the session installs: it
//! draws, counts, picks and follows from that, one frame behind at most, and steps nothing
//! itself. Now and then (every [`WHOLE_MS`] and [`WHOLE_FRAMES`] frames; every [`WHOLE_MS`]
//! while the field slice is shown), and once the clock stops, the state comes back whole (the
//! fields too), so the field slice and a replay after a lost worker start from the worker's
//! own state.
//!
//! A reply made for an older copy (the user acted while it was on its way) is dropped by its
//! epoch; at most [`MAX_IN_FLIGHT`] requests are out at once, so a worker slower than the
//! frame rate gets larger batches instead of a growing queue.

use glam::Vec3;

use super::cloud::Cloud;
use super::wire::{self, Packed, Reader, WireError, Writer};
use super::{Session, SessionError, Solver};
use crate::scene::{SceneError, Settings};
use crate::sim::smoke::ParticleRow;
use crate::sim::{BlastSpec, Checkpoint, FragmentState, ModelScale, Simulation};

/// Milliseconds between two whole states (with the fields) while the blast runs.
pub const WHOLE_MS: f64 = 150.0;

/// Frames between two whole states while the blast runs and the field slice is hidden: a
/// whole state carries every blast's field (1.1 MB for a 65³ grid) and installs it on the
/// page, so a browser drawing a frame every 150 ms or slower would pay that every frame. Ten
/// frames bound the steps a replay after a lost worker takes to ten frames' worth.
pub const WHOLE_FRAMES: u32 = 10;

/// Requests the page has out at once, at most.
pub const MAX_IN_FLIGHT: u32 = 2;

/// The most blasts a copy may be asked to hold (the simulation's own limit is lower).
const MAX_BLASTS: usize = 64;

const COPY: u32 = 1;
const STEP: u32 = 2;

/// The page's side: the copy it keeps in the worker, and what is on its way.
#[derive(Debug, Default)]
pub struct Relay {
    /// The current copy's number (0: none yet); replies carry it.
    epoch: u32,
    /// The generation of the session's simulation the copy follows.
    base: u64,
    /// The cut revision whose fragments the worker holds.
    cut: Option<u64>,
    in_flight: u32,
    /// Steps sent to the copy and not answered yet.
    unanswered: u64,
    last_whole: f64,
    /// Frames since the last whole state was asked for.
    frames_since_whole: u32,
    /// The fields of the session's simulation are the worker's (a whole state came last).
    fields_current: bool,
    /// A whole state was asked for and has not come yet.
    whole_asked: bool,
    /// The last whole state installed, or the one the copy was made from (`None`: it was made
    /// at rest), for a replay on this thread.
    whole: Option<Checkpoint>,
    /// Messages for the worker, in order.
    outbox: Vec<Packed>,
}

impl Relay {
    /// A relay with no copy yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The frame's part, after [`Session::tick`]: makes the copy anew when the session's
    /// simulation changed, and asks for the steps the clock asked for (and a whole state when
    /// one is due). Does nothing unless the session steps in a worker.
    pub fn frame(&mut self, session: &mut Session, now: f64) {
        if session.solver() != Solver::Worker {
            return;
        }
        if self.epoch == 0 || session.scene.sim.generation() != self.base {
            self.make_copy(session, now);
        }
        self.frames_since_whole = self.frames_since_whole.saturating_add(1);
        if self.in_flight >= MAX_IN_FLIGHT {
            return; // the steps wait in the session and go with the next request
        }
        let steps = session.take_remote_steps();
        let due = now - self.last_whole >= WHOLE_MS
            && (session.view.show_slice || self.frames_since_whole >= WHOLE_FRAMES);
        let whole =
            !self.whole_asked && ((steps > 0 && due) || (steps == 0 && !self.fields_current));
        if steps == 0 && !whole {
            return;
        }
        if whole {
            self.last_whole = now;
            self.frames_since_whole = 0;
            self.whole_asked = true;
        }
        let mut w = Writer::default();
        w.u32(STEP);
        w.u32(self.epoch);
        w.u32(steps);
        w.bool(whole);
        w.bool(session.view.show_smoke);
        self.outbox.push(w.finish());
        self.in_flight += 1;
        self.unanswered += u64::from(steps);
        self.report(session);
    }

    fn make_copy(&mut self, session: &mut Session, now: f64) {
        self.epoch = self.epoch.wrapping_add(1).max(1);
        self.in_flight = 0;
        self.unanswered = 0;
        self.last_whole = now;
        self.frames_since_whole = 0;
        self.whole_asked = false;
        let sim = &session.scene.sim;
        let at_rest = sim.steps() == 0
            && sim.fragments().count(FragmentState::Still) == sim.fragments().len();
        self.whole = (!at_rest).then(|| sim.checkpoint());
        self.fields_current = true;
        let revision = session.revision().cut;
        // The fragments only when the cut changed: their props and vertices, a few percent of
        // the cut (a million-triangle model's is a few megabytes, packed in milliseconds).
        let bodies = (self.cut != Some(revision)).then(|| sim.bodies());
        self.cut = Some(revision);
        let mut w = Writer::default();
        w.u32(COPY);
        w.u32(self.epoch);
        wire::put_settings(&mut w, &session.settings);
        w.len(sim.blast_count());
        for i in 0..sim.blast_count() {
            let b = sim.blast(i);
            w.floats(&[b.point.x, b.point.y, b.point.z, b.delay]);
        }
        w.bool(self.whole.is_some());
        if let Some(c) = &self.whole {
            wire::put_checkpoint(&mut w, c.clone());
        }
        w.bool(bodies.is_some());
        if let Some(bodies) = bodies {
            let scale = sim.scale();
            w.floats(&[scale.diagonal, scale.floor]);
            wire::put_bodies(&mut w, bodies);
        }
        let packed = w.finish();
        self.base = sim.generation();
        self.outbox.push(packed);
        self.report(session);
    }

    /// Tells the session how far the copy has been asked to go (the time it shows).
    fn report(&self, session: &mut Session) {
        let asked = session.scene.sim.steps() + self.unanswered;
        session.remote_stepped_to(self.base, asked);
    }

    /// The messages for the worker since the last call, in order.
    pub fn take_outbox(&mut self) -> Vec<Packed> {
        std::mem::take(&mut self.outbox)
    }

    /// Installs a reply of the worker into `session`; one made for an older copy, or before
    /// the session's simulation changed, is dropped.
    ///
    /// # Errors
    /// A malformed reply, or a state that does not fit the session's simulation: the worker
    /// cannot be trusted then, and the caller hands the blast back ([`Relay::hand_back`]).
    pub fn receive(&mut self, session: &mut Session, reply: Packed) -> Result<(), SessionError> {
        let mut r = Reader::new(reply);
        let epoch = r.u32("epoch").map_err(wire_error)?;
        if epoch != self.epoch {
            return Ok(());
        }
        self.in_flight = self.in_flight.saturating_sub(1);
        let steps = r.u32("steps").map_err(wire_error)?;
        self.unanswered = self.unanswered.saturating_sub(u64::from(steps));
        let ms = r.f64("time").map_err(wire_error)?;
        let state = wire::get_checkpoint(&mut r).map_err(wire_error)?;
        let rows: Vec<ParticleRow> = r.array("particles").map_err(wire_error)?;
        if !r.is_done() {
            return Err(wire_error(WireError("trailing data")));
        }
        if session.solver() != Solver::Worker || session.scene.sim.generation() != self.base {
            return Ok(());
        }
        let whole = !state.speeds.is_empty();
        session.install_checkpoint(&state)?;
        self.base = session.scene.sim.generation();
        session.cloud.receive(&session.scene.sim, rows);
        self.report(session);
        if steps > 0 {
            session.timing.steps_took(steps, ms.max(0.0));
        }
        if whole {
            self.fields_current = true;
            self.whole_asked = false;
            self.whole = Some(state);
        } else {
            self.fields_current = false;
        }
        Ok(())
    }

    /// Takes the blast back onto this thread (the worker failed, or another solver takes
    /// over), while the worker steps it (else it only forgets the copy): the session's simulation replays from the last whole state to the worker's last
    /// step and on through the steps sent and not answered and those asked for since, so that
    /// it goes on as the worker would have. The next copy starts from scratch.
    pub fn hand_back(&mut self, session: &mut Session) {
        if session.solver() != Solver::Worker {
            // Nothing of the blast is here: the steps asked for are another solver's.
            *self = Self::default();
            return;
        }
        let followed = self.epoch != 0 && session.scene.sim.generation() == self.base;
        if followed {
            let target = session.scene.sim.steps() + self.unanswered;
            if !self.fields_current {
                let restored = self
                    .whole
                    .as_ref()
                    .is_some_and(|c| session.scene.sim.restore(c).is_ok());
                if !restored {
                    session.scene.sim.reset();
                }
            }
            while session.scene.sim.steps() < target {
                session.step_here();
            }
        }
        let due = session.take_remote_steps();
        for _ in 0..due {
            session.step_here();
        }
        *self = Self::default();
        session.lead.remote = None;
        session.follow_debris();
    }
}

fn wire_error(e: WireError) -> SessionError {
    SessionError::Checkpoint {
        message: format!("the step worker's reply is malformed ({})", e.0),
    }
}

/// The worker's side: the copy (a simulation, whose fragments and scale a copy without new
/// fragments starts from again), and the messages it answers.
#[derive(Default)]
pub struct StepServer {
    copy: Option<Simulation>,
    epoch: u32,
    /// The smoke and dust stepped beside the copy.
    cloud: Cloud,
}

impl StepServer {
    /// A server with no copy yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Carries out message `m`; a step request gets a reply for the page
    /// ([`Relay::receive`]). `clock` times the steps.
    ///
    /// # Errors
    /// A malformed message, a scene that cannot be simulated, a state that does not fit it,
    /// or steps asked for before any copy was made.
    pub fn handle(
        &mut self,
        m: Packed,
        clock: super::Clock,
    ) -> Result<Option<Packed>, SessionError> {
        let mut r = Reader::new(m);
        let kind = r.u32("message").map_err(wire_error)?;
        let epoch = r.u32("epoch").map_err(wire_error)?;
        match kind {
            COPY => {
                self.copy(r)?;
                self.epoch = epoch;
                Ok(None)
            }
            STEP if epoch == self.epoch => self.step(r, clock).map(Some),
            STEP => Ok(None), // for a copy since replaced
            _ => Err(wire_error(WireError("message kind"))),
        }
    }

    fn copy(&mut self, mut r: Reader) -> Result<(), SessionError> {
        let settings: Settings = wire::get_settings(&mut r).map_err(wire_error)?;
        let count = r.count("blasts").map_err(wire_error)?;
        if count > MAX_BLASTS {
            return Err(wire_error(WireError("blasts")));
        }
        let mut blasts = Vec::with_capacity(count);
        for _ in 0..count {
            let mut f = || r.f32("blast");
            let (x, y, z, delay) = (f(), f(), f(), f());
            let point = Vec3::new(
                x.map_err(wire_error)?,
                y.map_err(wire_error)?,
                z.map_err(wire_error)?,
            );
            blasts.push(BlastSpec {
                point,
                delay: delay.map_err(wire_error)?,
            });
        }
        let state = if r.bool("state").map_err(wire_error)? {
            Some(wire::get_checkpoint(&mut r).map_err(wire_error)?)
        } else {
            None
        };
        let (bodies, scale) = if r.bool("fragments").map_err(wire_error)? {
            let diagonal = r.f32("scale").map_err(wire_error)?;
            let floor = r.f32("scale").map_err(wire_error)?;
            let bodies = wire::get_bodies(&mut r).map_err(wire_error)?;
            (bodies, ModelScale { diagonal, floor })
        } else {
            let old = self
                .copy
                .take()
                .ok_or_else(|| wire_error(WireError("a copy before any fragments")))?;
            (old.bodies(), old.scale())
        };
        if !r.is_done() {
            return Err(wire_error(WireError("trailing data")));
        }
        let params = scale.effective(&settings.params, settings.mode);
        let mut sim = Simulation::from_bodies(params, bodies, &blasts, scale).map_err(|error| {
            SessionError::Scene {
                name: "the step worker's copy".into(),
                error: SceneError::Sim(error),
            }
        })?;
        if let Some(c) = state {
            sim.restore(&c)
                .map_err(|message| SessionError::Checkpoint { message })?;
        }
        self.copy = Some(sim);
        self.cloud = Cloud::default();
        Ok(())
    }

    fn step(&mut self, mut r: Reader, clock: super::Clock) -> Result<Packed, SessionError> {
        let steps = r.u32("steps").map_err(wire_error)?;
        let whole = r.bool("whole").map_err(wire_error)?;
        let smoke = r.bool("smoke").map_err(wire_error)?;
        let sim = self
            .copy
            .as_mut()
            .ok_or_else(|| wire_error(WireError("steps before any copy")))?;
        let t0 = clock();
        for _ in 0..steps {
            self.cloud.step(sim, smoke);
        }
        if !smoke {
            self.cloud.clear();
        }
        let ms = clock() - t0;
        let mut w = Writer::default();
        w.u32(self.epoch);
        w.u32(steps);
        w.f64(ms);
        let state = if whole {
            sim.checkpoint()
        } else {
            sim.motion_checkpoint()
        };
        wire::put_checkpoint(&mut w, state);
        w.array_ref(self.cloud.rows(sim).0);
        Ok(w.finish())
    }
}
