//! The session's camera: orbit, zoom, pan, the start view, following the blast, and the
//! display options.

use super::Session;
use crate::view::{Toggle, View};

impl Session {
    /// Tells the session the drawing's width / height (for framing and picking).
    pub fn set_aspect(&mut self, aspect: f32) {
        if aspect.is_finite() && aspect > 0.0 {
            self.aspect = aspect;
        }
    }

    /// Rotates the camera by a pointer drag of (`dx`, `dy`) CSS pixels (and stops following
    /// the blast until the view is framed again).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.follow.from = None;
        self.view.camera.orbit(dx, dy, 0.008);
    }

    /// Zooms by `factor` (> 1 moves away); stops following the blast.
    pub fn zoom(&mut self, factor: f32) {
        self.follow.from = None;
        self.view.camera.zoom(factor);
    }

    /// Pans by a fraction of the view height; stops following the blast.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        self.follow.from = None;
        self.view.camera.pan(dx, dy);
    }

    /// Back to the start view: the model at about a third of the height, room for the debris;
    /// the view follows the blast from there again (when that is on).
    pub fn frame_model(&mut self) {
        let start = self.scene.start_camera().widened_for(self.aspect);
        self.follow.from = Some(start);
        self.view.camera = start;
        self.follow_debris();
    }

    /// "Follow the blast" on or off: on, the view backs off smoothly as the debris spreads
    /// (never closer, at most twice the start distance; [`crate::camera::OrbitCamera::following`]) until the
    /// user moves the camera; off, it stays where it is.
    pub fn set_follow(&mut self, on: bool) {
        self.follow.on = on;
        if on && self.follow.from.is_none() {
            self.frame_model();
        }
    }

    /// Whether "follow the blast" is on, and whether the view is following now (the user has
    /// not moved the camera since it was framed).
    pub fn follow(&self) -> (bool, bool) {
        (self.follow.on, self.follow.on && self.follow.from.is_some())
    }

    /// Puts the camera where following the debris puts it now.
    pub(super) fn follow_debris(&mut self) {
        if let (true, Some(from)) = (self.follow.on, self.follow.from) {
            self.view.camera = from.following(self.scene.sim.spread());
        }
    }

    /// Switches a display option.
    pub fn set_toggle(&mut self, toggle: Toggle, on: bool) {
        self.view.set(toggle, on, &self.scene);
    }

    /// The camera and display options.
    pub fn view(&self) -> &View {
        &self.view
    }
}
