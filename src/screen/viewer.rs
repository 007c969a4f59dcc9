//! One view: a session, and the screen it is drawn on while it has one. A view out of sight
//! gives its screen up ([`Viewer::release`]) and takes a new one when it comes back, as it
//! does after a lost device ([`Viewer::restore`]); the session goes on unchanged meanwhile.

use serde::Serialize;

use super::{Screen, ScreenError};
use crate::session::wire::Packed;
use crate::session::{Relay, Session, SessionError, Solver, SolverChoice, Stats};

/// The texture side assumed while a view has no screen (WebGL2 and WebGPU guarantee 2048 and
/// 8192; the layer size is asked again once there is a device).
const MAX_TEXTURE_SIDE: u32 = 2048;

/// A session and, while it has one, its screen.
pub struct Viewer {
    /// `None` while released ([`Viewer::release`]).
    screen: Option<Screen>,
    session: Session,
    /// The last screen's backend and adapter (kept while released).
    backend: String,
    adapter: String,
    /// The solver asked for.
    solver: SolverChoice,
    /// The page's side of the step worker, while the platform has one for this view: the CPU
    /// solver then steps there ([`Viewer::use_worker`]).
    relay: Option<Relay>,
}

/// [`Stats`] with the screen's: its backend, adapter and frames drawn.
#[derive(Serialize)]
pub struct ViewerStats<'a> {
    /// The session's.
    #[serde(flatten)]
    pub stats: Stats,
    /// `"webgpu"` or `"webgl"`.
    pub backend: &'a str,
    /// The adapter's name and driver.
    pub adapter: &'a str,
    /// Frames drawn on this screen (a frame whose picture would not change is not drawn).
    #[serde(rename = "framesDrawn")]
    pub frames_drawn: u64,
}

impl Viewer {
    /// `session` on `screen`, framed for its aspect, with the solver the screen can run.
    pub fn new(screen: Screen, mut session: Session) -> Self {
        session.set_aspect(screen.aspect());
        session.frame_model();
        let mut viewer = Self {
            backend: screen.backend.clone(),
            adapter: screen.adapter.clone(),
            screen: Some(screen),
            session,
            solver: SolverChoice::Auto,
            relay: None,
        };
        viewer.apply_solver();
        viewer
    }

    /// The session.
    pub fn session(&self) -> &Session {
        &self.session
    }

    /// The session, to act on.
    pub fn session_mut(&mut self) -> &mut Session {
        &mut self.session
    }

    /// Where the blast is stepped: `auto` (the default: in compute shaders where the screen
    /// has them, on the CPU otherwise), `gpu` (the same) or `cpu`.
    ///
    /// # Errors
    /// Another name.
    pub fn set_solver(&mut self, name: &str) -> Result<(), SessionError> {
        self.solver = SolverChoice::named(name)?;
        self.apply_solver();
        Ok(())
    }

    /// The solver asked for, on the screen the view has: the CPU solver in the step worker
    /// while there is one.
    fn apply_solver(&mut self) {
        let compute = self.screen.as_ref().is_some_and(Screen::has_compute);
        let solver = if self.solver != SolverChoice::Cpu && compute {
            Solver::Gpu
        } else if self.relay.is_some() {
            Solver::Worker
        } else {
            Solver::Cpu
        };
        if solver != self.session.solver() {
            if let Some(relay) = self.relay.as_mut() {
                relay.hand_back(&mut self.session);
            }
            self.session.set_solver(solver);
        }
    }

    /// Steps the CPU solver in a worker (`on`: the platform started one for this view, whose
    /// messages go through [`Viewer::worker_messages`] and [`Viewer::worker_reply`]) or on
    /// this thread again (the worker failed or is gone: the blast replays here from the
    /// worker's last whole state and goes on as it would have).
    pub fn use_worker(&mut self, on: bool) {
        match (on, self.relay.take()) {
            (true, relay) => self.relay = Some(relay.unwrap_or_default()),
            (false, Some(mut relay)) => relay.hand_back(&mut self.session),
            (false, None) => {}
        }
        self.apply_solver();
    }

    /// Whether the blast would step in a worker if the platform started one: the CPU solver
    /// is in force on this thread and no worker was handed over ([`Viewer::use_worker`]).
    pub fn wants_worker(&self) -> bool {
        self.relay.is_none() && self.session.solver() == Solver::Cpu
    }

    /// The messages for the step worker since the last call.
    pub fn worker_messages(&mut self) -> Vec<Packed> {
        self.relay
            .as_mut()
            .map(Relay::take_outbox)
            .unwrap_or_default()
    }

    /// A reply of the step worker.
    ///
    /// # Errors
    /// A malformed reply or one that does not fit the blast: the caller stops the worker and
    /// calls [`Viewer::use_worker`] with `false`.
    pub fn worker_reply(&mut self, reply: Packed) -> Result<(), SessionError> {
        match self.relay.as_mut() {
            Some(relay) => relay.receive(&mut self.session, reply),
            None => Ok(()),
        }
    }

    /// Whether the device is lost (or the view has no screen): [`Viewer::frame`] draws
    /// nothing and the simulation waits until [`Viewer::restore`].
    pub fn lost(&self) -> bool {
        self.screen.as_ref().is_none_or(Screen::is_lost)
    }

    /// The screen, unless the view has none.
    pub fn screen(&self) -> Option<&Screen> {
        self.screen.as_ref()
    }

    /// The screen, unless the view has none, to change.
    pub fn screen_mut(&mut self) -> Option<&mut Screen> {
        self.screen.as_mut()
    }

    /// Gives the screen up; the session stays, its clock paused.
    pub fn release(&mut self) {
        self.screen = None;
        self.session.pause_clock();
    }

    /// Goes on with the same session on `screen` (the model is uploaded again at the next
    /// frame). Returns whether the model has base-colour images to decode and hand back
    /// ([`Viewer::set_texture`]).
    pub fn restore(&mut self, screen: Screen) -> bool {
        self.session.set_aspect(screen.aspect());
        self.backend.clone_from(&screen.backend);
        self.adapter.clone_from(&screen.adapter);
        self.screen = Some(screen);
        self.apply_solver();
        !self.session.model().textures.is_empty()
    }

    /// Whether the current cut is on the GPU in full (also true while there is no screen).
    pub fn model_ready(&self) -> bool {
        self.screen
            .as_ref()
            .is_none_or(|s| s.is_lost() || s.model_ready(&self.session))
    }

    /// The last screen's backend.
    pub fn backend(&self) -> &str {
        &self.backend
    }

    /// The last screen's adapter.
    pub fn adapter(&self) -> &str {
        &self.adapter
    }

    /// Resizes the drawing buffer (clamped to the device); returns the size used.
    pub fn resize(&mut self, width: u32, height: u32) -> (u32, u32) {
        let Some(screen) = &mut self.screen else {
            return (width.max(1), height.max(1));
        };
        let size = screen.resize(width, height);
        self.session.set_aspect(screen.aspect());
        size
    }

    /// Advances the simulation to `now` (ms) and draws a frame; while the device is lost it
    /// does neither.
    ///
    /// # Errors
    /// The surface could not provide a frame.
    pub fn frame(&mut self, now: f64) -> Result<(), ScreenError> {
        let Some(screen) = self.screen.as_mut().filter(|s| !s.is_lost()) else {
            self.session.pause_clock();
            return Ok(());
        };
        let clock = screen.platform.now;
        let t0 = clock();
        self.session.tick(now);
        if let Some(relay) = self.relay.as_mut() {
            relay.frame(&mut self.session, now);
        }
        screen.draw(&mut self.session)?;
        self.session.frame_took(clock() - t0);
        Ok(())
    }

    /// The session's statistics with the screen's.
    pub fn stats(&self) -> ViewerStats<'_> {
        ViewerStats {
            stats: self.session.stats(),
            backend: &self.backend,
            adapter: &self.adapter,
            frames_drawn: self.screen.as_ref().map_or(0, |s| s.frames_drawn),
        }
    }

    /// The size every decoded image is to be scaled to, given their sizes (see
    /// [`crate::session::texture_layer_size`]), within the device's largest texture.
    pub fn texture_layer_size(&self, sizes: &[(u32, u32)]) -> (u32, u32) {
        let max_side = self
            .screen
            .as_ref()
            .map_or(MAX_TEXTURE_SIDE, Screen::max_texture_side);
        crate::session::texture_layer_size(sizes, max_side)
    }

    /// Hands decoded base-colour image `index` to the screen; false when there is none or
    /// it cannot hold the image.
    pub fn set_texture(&mut self, index: u32, size: (u32, u32), rgba: &[u8]) -> bool {
        self.screen
            .as_mut()
            .is_some_and(|s| s.set_texture(&self.session, index, size, rgba))
    }
}
