//! What a viewer sees besides the fragments: the camera and the display options. Plain data,
//! no GPU: the renderer draws a [`View`], the session edits it from user actions.

use std::fmt;

use glam::Vec3;

use crate::camera::OrbitCamera;
use crate::scene::Scene;

/// Crack lines on the reference-size model (m): about 1.5 mm on the 0.41 m teapot, in
/// proportion on any other model ([`View::crack_width_for`]).
pub const REFERENCE_CRACK_WIDTH: f32 = 0.0015;

/// What to draw besides the fragments, and how.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The camera.
    pub camera: OrbitCamera,
    /// Clear colour, as displayed (0–1 per channel).
    pub background: Vec3,
    /// Width of crack lines (m); 0 hides them.
    pub crack_width: f32,
    /// Draw the wave front as a translucent shell.
    pub show_front: bool,
    /// Draw the speed field on the horizontal plane through the blast point.
    pub show_slice: bool,
    /// Draw the ground plane (when the simulation has one).
    pub show_ground: bool,
    /// Draw each moving fragment's velocity as a line (0.04 s of flight long).
    pub show_arrows: bool,
    /// Draw the flash at each detonation and the fireball in each blast source.
    pub show_flash: bool,
    /// Draw the smoke and dust (`Session::particles` with the CPU solver, uploaded with
    /// `Renderer::update_particles`; the GPU solver's own buffer with it).
    pub show_smoke: bool,
    /// Simulated seconds the view plays a real second (the session's playback rate): the
    /// flash's limit of three a second is in real time.
    pub playback: f32,
}

impl Default for View {
    fn default() -> Self {
        Self {
            camera: OrbitCamera::default(),
            background: Vec3::new(0.11, 0.12, 0.14),
            crack_width: REFERENCE_CRACK_WIDTH,
            show_front: false,
            show_slice: false,
            show_ground: true,
            show_arrows: false,
            show_flash: true,
            show_smoke: true,
            playback: 1.0,
        }
    }
}

/// A display option the page can switch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Toggle {
    /// The wave front shell.
    Front,
    /// The speed field on the plane through the blast point.
    Slice,
    /// Velocity lines.
    Arrows,
    /// Crack lines.
    Cracks,
    /// The ground plane.
    Ground,
    /// The flash and the fireball.
    Flash,
    /// The smoke and dust.
    Smoke,
}

impl Toggle {
    /// Every option, by its name.
    pub const ALL: [Toggle; 7] = [
        Toggle::Front,
        Toggle::Slice,
        Toggle::Arrows,
        Toggle::Cracks,
        Toggle::Ground,
        Toggle::Flash,
        Toggle::Smoke,
    ];

    /// The option's name: `front`, `slice`, `arrows`, `cracks`, `ground`, `flash` or
    /// `smoke`.
    pub fn name(self) -> &'static str {
        match self {
            Toggle::Front => "front",
            Toggle::Slice => "slice",
            Toggle::Arrows => "arrows",
            Toggle::Cracks => "cracks",
            Toggle::Ground => "ground",
            Toggle::Flash => "flash",
            Toggle::Smoke => "smoke",
        }
    }

    /// The option called `name`, if any.
    pub fn parse(name: &str) -> Option<Toggle> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

impl fmt::Display for Toggle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl View {
    /// The view a scene starts with: the start camera (backed off for views narrower than
    /// 16:9) and crack lines sized to the model.
    pub fn start(scene: &Scene, aspect: f32) -> Self {
        Self {
            camera: scene.start_camera().widened_for(aspect),
            crack_width: Self::crack_width_for(scene),
            ..Self::default()
        }
    }

    /// Crack-line width for `scene`'s model: the reference width in proportion to its size.
    pub fn crack_width_for(scene: &Scene) -> f32 {
        REFERENCE_CRACK_WIDTH * scene.scale.ratio()
    }

    /// Switches `toggle`; cracks come back at the width that suits `scene`.
    pub fn set(&mut self, toggle: Toggle, on: bool, scene: &Scene) {
        match toggle {
            Toggle::Front => self.show_front = on,
            Toggle::Slice => self.show_slice = on,
            Toggle::Arrows => self.show_arrows = on,
            Toggle::Ground => self.show_ground = on,
            Toggle::Flash => self.show_flash = on,
            Toggle::Smoke => self.show_smoke = on,
            Toggle::Cracks => {
                self.crack_width = if on {
                    Self::crack_width_for(scene)
                } else {
                    0.0
                }
            }
        }
    }

    /// Whether `toggle` is on.
    pub fn is_on(&self, toggle: Toggle) -> bool {
        match toggle {
            Toggle::Front => self.show_front,
            Toggle::Slice => self.show_slice,
            Toggle::Arrows => self.show_arrows,
            Toggle::Ground => self.show_ground,
            Toggle::Flash => self.show_flash,
            Toggle::Smoke => self.show_smoke,
            Toggle::Cracks => self.crack_width > 0.0,
        }
    }
}
