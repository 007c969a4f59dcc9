//! The blast as the user drives it: where it goes off, detonating, pausing, stepping,
//! resetting, the playback rate and the frame clock.

use glam::Vec3;

use super::{
    pick, Playback, Session, SessionError, MAX_TIME_SCALE, OUT_OF_VIEW_DIAGONALS, PICK_DEPTH,
};
use crate::sim::BlastSpec;

impl Session {
    /// Places the blast at world point `p` (m) and resets.
    ///
    /// # Errors
    /// A point that is not finite, or one the simulation rejects.
    pub fn set_blast(&mut self, p: Vec3) -> Result<(), SessionError> {
        if !p.is_finite() {
            return Err(SessionError::BlastPoint);
        }
        self.scene
            .resimulate(&self.settings, &[BlastSpec::at(p)])
            .map_err(|e| self.scene_error(e))?;
        self.run.detonated = false;
        Ok(())
    }

    /// The blast point (world, m).
    pub fn blast_point(&self) -> Vec3 {
        self.scene.sim.blast(0).point
    }

    /// Casts a ray through canvas point (`x`, `y`) of a `width × height` canvas; when it hits
    /// the model, places the blast [`PICK_DEPTH`] behind the surface and returns the point.
    pub fn pick(&mut self, x: f32, y: f32, width: f32, height: f32) -> Option<Vec3> {
        if !(width > 0.0 && height > 0.0) {
            return None;
        }
        let (ndc_x, ndc_y) = (2.0 * x / width - 1.0, 1.0 - 2.0 * y / height);
        let (origin, dir) = self.view.camera.ray(ndc_x, ndc_y, width / height);
        let hit = pick(&self.scene.fractured, origin, dir)?;
        let inside = hit.point + dir * PICK_DEPTH * self.scene.bounds.radius();
        self.set_blast(inside).ok()?;
        Some(inside)
    }

    /// Starts the blast (from the beginning if it already ran).
    pub fn detonate(&mut self) {
        if self.run.detonated {
            self.scene.sim.reset();
        }
        self.run.detonated = true;
        self.run.paused = false;
        self.follow_debris();
    }

    /// Puts every fragment back and waits for the next detonation.
    pub fn reset(&mut self) {
        self.scene.sim.reset();
        self.run.detonated = false;
        self.follow_debris();
    }

    /// Pauses or resumes the simulation.
    pub fn set_paused(&mut self, paused: bool) {
        self.run.paused = paused;
    }

    /// One fixed step (τ), e.g. while paused; counts as detonated.
    pub fn step_once(&mut self) {
        self.run.detonated = true;
        if self.lead.solver.is_remote() {
            self.ask_remote(1);
            return;
        }
        let t0 = self.now();
        self.step_here();
        self.timing.step_ms.set(self.now() - t0);
        self.follow_debris();
    }

    /// Plays at `rate` simulated seconds per real second.
    ///
    /// # Errors
    /// A rate outside (0, [`MAX_TIME_SCALE`]].
    pub fn set_time_scale(&mut self, rate: f32) -> Result<(), SessionError> {
        if !(rate > 0.0 && rate <= MAX_TIME_SCALE) {
            return Err(SessionError::TimeScale(rate));
        }
        self.run.playback = Playback::Rate(rate);
        Ok(())
    }

    /// Plays at the model's own time scale again (the default).
    pub fn follow_model_time(&mut self) {
        self.run.playback = Playback::ModelTime;
    }

    /// The playback rate in force (simulated seconds per real second).
    pub fn time_scale(&self) -> f32 {
        match self.run.playback {
            Playback::ModelTime => self.scene.scale.time_scale(),
            Playback::Rate(r) => r,
        }
    }

    /// Advances the simulation by the real time since the previous frame (`now` in ms, e.g.
    /// the `requestAnimationFrame` timestamp) × the playback rate, in fixed steps; returns
    /// the steps taken.
    pub fn tick(&mut self, now: f64) -> u32 {
        let dt = self.timing.frame_at(now);
        if !self.run.detonated || self.run.paused {
            return 0;
        }
        let dt = dt as f32 * self.time_scale();
        if self.lead.solver.is_remote() {
            let steps = self.scene.sim.steps_due(dt);
            self.ask_remote(steps);
            return steps;
        }
        let t0 = self.now();
        let steps = self.scene.sim.steps_due(dt);
        for _ in 0..steps {
            self.step_here();
        }
        let ms = self.now() - t0;
        self.timing.steps_took(steps, ms);
        self.follow_debris();
        steps
    }

    /// One step of the session's own simulation, counted in [`Stats::steps_here`].
    ///
    /// [`Stats::steps_here`]: super::Stats::steps_here
    pub(super) fn step_here(&mut self) {
        self.cloud.step(&mut self.scene.sim, self.view.show_smoke);
        self.steps_here += 1;
    }

    /// Stops the frame clock: the next [`Session::tick`] advances nothing, so a view that
    /// stopped drawing for a while (a lost GPU) resumes where it stood.
    pub fn pause_clock(&mut self) {
        self.timing.forget_last_frame();
    }

    /// Records that a whole frame (simulation and drawing) took `ms`.
    pub fn frame_took(&mut self, ms: f64) {
        self.timing.frame_ms.add(ms);
    }

    /// True once a detonated blast has come to rest: every fragment still or resting, or
    /// fallen [`OUT_OF_VIEW_DIAGONALS`] below the model, and the smoke and dust gone.
    pub fn settled(&self) -> bool {
        let floor = self.scene.bounds.min.y - OUT_OF_VIEW_DIAGONALS * self.scene.scale.diagonal;
        self.run.detonated && self.scene.sim.settled(floor) && self.particle_count() == 0
    }
}
