//! An orbit camera: yaw/pitch/distance around a target, with pan and zoom, and the start view
//! that frames the volume a blast's debris will reach.

use crate::math::{greater, lesser};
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
/// The most view heights one pan moves.
pub const MAX_PAN: f32 = 10.0;
/// How far from the origin the camera target may be panned (m).
pub const MAX_TARGET: f32 = 1e6;
/// Share of the view's height the intact model spans in [`OrbitCamera::start_view`].
pub const START_VIEW_HEIGHT: f32 = 0.37;
/// Elevation of [`OrbitCamera::start_view`] (rad).
pub const START_VIEW_PITCH: f32 = 0.55;
/// Height of [`OrbitCamera::start_view`]'s target, as a share of the model's height above
/// its lowest point.
pub const START_VIEW_AIM: f32 = -0.3;

/// The most the start view backs off as the debris spreads ([`OrbitCamera::following`]):
/// twice its distance.
pub const FOLLOW_MAX: f32 = 2.0;
/// The debris spread (model diagonals, `Simulation::spread`) at which the following view is
/// at its farthest.
pub const FOLLOW_SPREAD: f32 = 1.0;

impl OrbitCamera {
    /// This (start) view backed off for debris that has spread `spread` model diagonals
    /// (`Simulation::spread`, which never decreases while a blast runs): the distance ×
    /// (1 + (FOLLOW_MAX − 1) smoothstep(spread / FOLLOW_SPREAD)). Never closer, at most twice as
    /// far, and as smooth in time as the spread: a function of the simulation's state alone,
    /// so the page, the report's `in_view` and the figure agree.
    #[must_use]
    pub fn following(mut self, spread: f32) -> Self {
        let x = if spread.is_finite() {
            (spread / FOLLOW_SPREAD).clamp(0.0, 1.0)
        } else {
            0.0
        };
        self.distance *= 1.0 + (FOLLOW_MAX - 1.0) * x * x * (3.0 - 2.0 * x);
        self
    }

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

    /// The view a scene starts with: from the default direction, looking down at
    /// [`START_VIEW_PITCH`] on a target at [`START_VIEW_AIM`] of the model's height, as far
    /// back as keeps the intact model (its `points`) at [`START_VIEW_HEIGHT`] of the view's
    /// height: room around it for the debris of the first half second.
    pub fn start_view(points: &[Vec3]) -> Self {
        let finite = points.iter().filter(|p| p.is_finite());
        let (lo, hi) = finite.fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(l, h), &p| {
            (l.min(p), h.max(p))
        });
        let (lo, hi, pts): (Vec3, Vec3, &[Vec3]) =
            if lo.cmple(hi).all() && (hi - lo).max_element() > 0.0 {
                (lo, hi, points)
            } else {
                (
                    Vec3::splat(-0.5),
                    Vec3::splat(0.5),
                    &[Vec3::splat(-0.5), Vec3::splat(0.5)],
                )
            };
        let centre = 0.5 * (lo + hi);
        let size = hi - lo;
        let mut c = Self {
            target: Vec3::new(centre.x, lo.y + START_VIEW_AIM * size.y, centre.z),
            pitch: START_VIEW_PITCH,
            ..Self::default()
        };
        // The projected height shrinks about as 1/distance: start from a guess and correct.
        c.distance = size.length();
        for _ in 0..6 {
            let span = c.projected_height(pts);
            if !(span.is_finite() && span > 0.0) {
                break;
            }
            c.distance *= span / START_VIEW_HEIGHT;
        }
        c
    }

    /// [`OrbitCamera::start_view`] for a view narrower than 16:9: backed off so that about
    /// as much floor to the sides stays in view (at most 1.6 times as far).
    pub fn widened_for(mut self, aspect: f32) -> Self {
        if aspect.is_finite() && aspect > 0.0 {
            self.distance *= (16.0 / 9.0 / aspect).clamp(1.0, 1.6);
        }
        self
    }

    /// The share of the view's height (0 … 1 and beyond) the points cover; infinite when
    /// one is behind the eye.
    pub fn projected_height(&self, points: &[Vec3]) -> f32 {
        let vp = self.view_proj(1.0);
        // Rows y and w of `vp * p.extend(1.0)`, in glam's order of operations; compares and
        // selects for max and min (calls to fmaxf / fminf in wasm).
        let (cy, cw) = (vp.row(1), vp.row(3));
        let (mut top, mut bottom) = (f32::NEG_INFINITY, f32::INFINITY);
        for p in points.iter().filter(|p| p.is_finite()) {
            let w = ((cw.x * p.x + cw.y * p.y) + cw.z * p.z) + cw.w;
            if w <= 0.0 {
                return f32::INFINITY;
            }
            let y = (((cy.x * p.x + cy.y * p.y) + cy.z * p.z) + cy.w) / w;
            top = greater(top, y);
            bottom = lesser(bottom, y);
        }
        0.5 * (top - bottom)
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
        let (yaw, pitch) = (dx * speed, dy * speed);
        if yaw.is_finite() && pitch.is_finite() {
            // Kept in [0, 2π) so that a long spin never loses precision.
            self.yaw = (self.yaw - yaw).rem_euclid(std::f32::consts::TAU);
            self.pitch = (self.pitch + pitch).clamp(-MAX_PITCH, MAX_PITCH);
        }
    }

    /// Multiplies the distance by `factor` (> 1 zooms out).
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).clamp(1e-3, 1e5);
        }
    }

    /// Moves the target in the view plane by a fraction (`dx`, `dy`) of the view height, at
    /// most [`MAX_PAN`] view heights per call and never beyond [`MAX_TARGET`] from the origin.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        if !(dx.is_finite() && dy.is_finite()) {
            return;
        }
        let (dx, dy) = (dx.clamp(-MAX_PAN, MAX_PAN), dy.clamp(-MAX_PAN, MAX_PAN));
        let forward = (self.target - self.eye()).normalize_or(Vec3::NEG_Z);
        let right = forward.cross(Vec3::Y).normalize_or(Vec3::X);
        let up = right.cross(forward);
        let h = 2.0 * self.distance * (0.5 * self.fov_y).tan();
        let target = self.target + (-dx * right + dy * up) * h;
        if target.is_finite() {
            self.target = target.clamp(Vec3::splat(-MAX_TARGET), Vec3::splat(MAX_TARGET));
        }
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
    fn the_start_view_keeps_the_model_at_its_share_of_the_height() {
        for (lo, hi) in [
            (Vec3::ZERO, Vec3::new(0.32, 0.16, 0.2)),
            (Vec3::splat(-100.0), Vec3::new(50.0, 20.0, 80.0)),
            (Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.01, 0.002, 0.01)),
        ] {
            let pts = [lo, hi, 0.5 * (lo + hi), Vec3::new(lo.x, hi.y, lo.z)];
            let c = OrbitCamera::start_view(&pts);
            let share = c.projected_height(&pts);
            assert!((share - START_VIEW_HEIGHT).abs() < 0.01, "{share}");
        }
        // Nonsense or no points still give a usable camera.
        for pts in [&[Vec3::NAN, Vec3::ONE][..], &[], &[Vec3::ONE]] {
            let c = OrbitCamera::start_view(pts);
            assert!(c.distance.is_finite() && c.distance > 0.0);
        }
    }

    #[test]
    fn the_projected_height_is_the_full_projections_bit_for_bit() {
        let c = OrbitCamera::framing(Vec3::new(0.3, -1.0, 2.0), 4.0);
        let vp = c.view_proj(1.0);
        let mut s = 0x9e37_79b9_u32;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            (s >> 8) as f32 / (1 << 24) as f32 * 6.0 - 3.0
        };
        let pts: Vec<Vec3> = (0..500)
            .map(|_| Vec3::new(next(), next(), next()))
            .collect();
        let ys = pts.iter().map(|p| vp * p.extend(1.0)).map(|c| c.y / c.w);
        let (top, bottom) = ys.fold((f32::NEG_INFINITY, f32::INFINITY), |(t, b), y| {
            (t.max(y), b.min(y))
        });
        assert_eq!(
            c.projected_height(&pts).to_bits(),
            (0.5 * (top - bottom)).to_bits()
        );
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
