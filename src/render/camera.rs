//! An orbit camera: yaw/pitch/distance around a target, with pan and zoom.

use glam::{Mat4, Vec3, Vec4};

/// Orbit camera looking at `target` from `distance` along the direction set by yaw and pitch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Point looked at (m).
    pub target: Vec3,
    /// Rotation about +Y (rad).
    pub yaw: f32,
    /// Elevation above the horizontal (rad), kept inside (−89°, 89°).
    pub pitch: f32,
    /// Distance from the target (m).
    pub distance: f32,
    /// Vertical field of view (rad).
    pub fov_y: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            target: Vec3::ZERO,
            yaw: 0.6,
            pitch: 0.35,
            distance: 3.0,
            fov_y: 45f32.to_radians(),
        }
    }
}

const MAX_PITCH: f32 = 1.55;

impl OrbitCamera {
    /// A camera framing a bounding sphere (centre, radius) from the default direction.
    pub fn framing(centre: Vec3, radius: f32) -> Self {
        let mut c = Self {
            target: centre,
            ..Self::default()
        };
        let r = if radius.is_finite() && radius > 0.0 {
            radius
        } else {
            1.0
        };
        c.distance = r / (0.5 * c.fov_y).sin();
        c
    }

    /// Eye position (m).
    pub fn eye(&self) -> Vec3 {
        let dir = Vec3::new(
            self.pitch.cos() * self.yaw.sin(),
            self.pitch.sin(),
            self.pitch.cos() * self.yaw.cos(),
        );
        self.target + dir * self.distance
    }

    /// View-projection matrix for an aspect ratio (width / height), WebGPU depth [0, 1].
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let near = (self.distance * 0.01).max(1e-4);
        let far = self.distance * 100.0 + 10.0;
        perspective_rh(self.fov_y, aspect.max(1e-3), near, far)
            * look_at_rh(self.eye(), self.target)
    }

    /// Rotates by pixel deltas (`dx`, `dy`) scaled by `speed` rad per pixel.
    pub fn orbit(&mut self, dx: f32, dy: f32, speed: f32) {
        if dx.is_finite() && dy.is_finite() {
            self.yaw -= dx * speed;
            self.pitch = (self.pitch + dy * speed).clamp(-MAX_PITCH, MAX_PITCH);
        }
    }

    /// Multiplies the distance by `factor` (> 1 zooms out).
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).clamp(1e-3, 1e5);
        }
    }

    /// Moves the target in the view plane by a fraction (`dx`, `dy`) of the view height.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        if !(dx.is_finite() && dy.is_finite()) {
            return;
        }
        let forward = (self.target - self.eye()).normalize();
        let right = forward.cross(Vec3::Y).normalize_or(Vec3::X);
        let up = right.cross(forward);
        let h = 2.0 * self.distance * (0.5 * self.fov_y).tan();
        self.target += (-dx * right + dy * up) * h;
    }

    /// World-space ray (origin, unit direction) through normalised device coordinates
    /// (`x`, `y` in [−1, 1], +y up).
    pub fn ray(&self, x: f32, y: f32, aspect: f32) -> (Vec3, Vec3) {
        let inv = self.view_proj(aspect).inverse();
        let near = inv * Vec4::new(x, y, 0.0, 1.0);
        let far = inv * Vec4::new(x, y, 1.0, 1.0);
        let (a, b) = (near.truncate() / near.w, far.truncate() / far.w);
        (a, (b - a).normalize_or(Vec3::NEG_Z))
    }
}

/// Right-handed perspective projection with depth mapped to [0, 1] (WebGPU convention).
fn perspective_rh(fov_y: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let f = 1.0 / (0.5 * fov_y).tan();
    let r = far / (near - far);
    Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, r, -1.0),
        Vec4::new(0.0, 0.0, r * near, 0.0),
    )
}

/// Right-handed view matrix from `eye` towards `target` with +Y up (a view straight up or down
/// uses +Z as the up hint instead).
fn look_at_rh(eye: Vec3, target: Vec3) -> Mat4 {
    let f = (target - eye).normalize_or(Vec3::NEG_Z);
    let s = f
        .cross(Vec3::Y)
        .try_normalize()
        .unwrap_or_else(|| f.cross(Vec3::Z).normalize());
    let u = s.cross(f);
    Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_projects_to_the_centre_and_rays_go_through_it() {
        let c = OrbitCamera::framing(Vec3::new(1.0, 2.0, 3.0), 0.5);
        let p = c.view_proj(1.5) * c.target.extend(1.0);
        assert!((p.x / p.w).abs() < 1e-5 && (p.y / p.w).abs() < 1e-5);
        let (o, d) = c.ray(0.0, 0.0, 1.5);
        let closest = o + d * (c.target - o).dot(d);
        assert!((closest - c.target).length() < 1e-3);
    }

    #[test]
    fn pitch_is_clamped_and_bad_input_ignored() {
        let mut c = OrbitCamera::default();
        c.orbit(0.0, 1e6, 1.0);
        assert!(c.pitch <= MAX_PITCH);
        let before = c;
        c.orbit(f32::NAN, 1.0, 1.0);
        c.zoom(f32::NAN);
        c.zoom(-1.0);
        c.pan(f32::INFINITY, 0.0);
        assert_eq!(c, before);
    }
}
