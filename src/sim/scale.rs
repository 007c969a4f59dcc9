//! Parameters relative to the model's size: one similarity rule for every model from a
//! centimetre to hundreds of metres across, in any unit its file uses.
//!
//! ```text
//!   L      = the diagonal of the model's bounding box (m, after `Units`)
//!   λ      = L / L_ref                      L_ref = REFERENCE_SIZE, the built-in teapot
//!   Froude similarity (gravity stays 9.81 m/s²):
//!     lengths × λ,  times × √λ,  speeds × √λ,  accelerations × 1,  masses × λ³
//!     a parameter in m^a s^b kg^c × λ^(a + b/2 + 3c)        (params::Unit::froude_exponent)
//!   time_scale = √λ: the blast of a model λ times the teapot's size unfolds √λ times slower;
//!   a view plays it at 1 / time_scale to look the same on screen.
//!   relative mode: the values set are the teapot's (reference) values; the effective ones
//!                  are value × λ^e, and the ground is `ground × λ` above the model's bottom.
//!   absolute mode: the values set are used as they are (SI, world y for the ground).
//! ```
//!
//! Why Froude: debris flight is a contest between the blast's push and gravity. Keeping the
//! ratio of speeds to √(gL) fixed keeps the trajectories' shapes, in units of L, identical,
//! with gravity unchanged; the simulation (field, front, fragments, ground) is then the same
//! problem in different units, step for step, so the look is the same at every size.

use crate::math::Length;
use glam::Vec3;

use super::params::BlastParams;

/// The reference size L_ref (m): the bounding-box diagonal of the built-in teapot
/// fragments, the model the default parameters are written for.
pub const REFERENCE_SIZE: f32 = 0.410_243_27;

/// How the values in [`BlastParams`] that a user sets relate to the model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ScaleMode {
    /// Values are for a model [`REFERENCE_SIZE`] across and scale with the model (Froude).
    #[default]
    Relative,
    /// Values are SI and used as they are.
    Absolute,
}

impl ScaleMode {
    /// `"relative"` or `"absolute"`.
    pub fn name(self) -> &'static str {
        match self {
            ScaleMode::Relative => "relative",
            ScaleMode::Absolute => "absolute",
        }
    }

    /// Parses `"relative"` / `"absolute"`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "relative" => Some(ScaleMode::Relative),
            "absolute" => Some(ScaleMode::Absolute),
            _ => None,
        }
    }
}

/// The length unit a model file was authored in (glTF says metres; many files are not).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Units {
    /// Metres (glTF's unit).
    #[default]
    Metre,
    /// Centimetres.
    Centimetre,
    /// Millimetres.
    Millimetre,
    /// Inches.
    Inch,
}

impl Units {
    /// Every unit, for menus.
    pub const ALL: [Units; 4] = [
        Units::Metre,
        Units::Centimetre,
        Units::Millimetre,
        Units::Inch,
    ];

    /// Metres per file unit.
    pub fn metres(self) -> f32 {
        match self {
            Units::Metre => 1.0,
            Units::Centimetre => 0.01,
            Units::Millimetre => 0.001,
            Units::Inch => 0.0254,
        }
    }

    /// `"m"`, `"cm"`, `"mm"` or `"in"`.
    pub fn symbol(self) -> &'static str {
        match self {
            Units::Metre => "m",
            Units::Centimetre => "cm",
            Units::Millimetre => "mm",
            Units::Inch => "in",
        }
    }

    /// Parses a symbol from [`Units::symbol`].
    pub fn parse(s: &str) -> Option<Self> {
        Units::ALL.into_iter().find(|u| u.symbol() == s)
    }
}

/// The size of a model as the similarity rule sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelScale {
    /// Bounding-box diagonal L (m).
    pub diagonal: f32,
    /// Lowest world y of the model (m): where the ground goes in relative mode.
    pub floor: f32,
}

impl Default for ModelScale {
    fn default() -> Self {
        Self {
            diagonal: REFERENCE_SIZE,
            floor: 0.0,
        }
    }
}

impl ModelScale {
    /// The scale of a point set (the reference size for no points or zero extent).
    pub fn of_points<'a>(points: impl IntoIterator<Item = &'a Vec3>) -> Self {
        let mut it = points.into_iter().filter(|p| p.is_finite());
        let Some(&first) = it.next() else {
            return Self::default();
        };
        let (lo, hi) = it.fold((first, first), |(l, h), &p| (l.min(p), h.max(p)));
        let d = (hi - lo).norm();
        Self {
            diagonal: if d.is_finite() && d > 0.0 {
                d
            } else {
                REFERENCE_SIZE
            },
            floor: lo.y,
        }
    }

    /// The scale of an axis-aligned box `lo … hi` (a model's bounds).
    pub fn of_box(lo: Vec3, hi: Vec3) -> Self {
        Self::of_points([lo, hi].iter())
    }

    /// λ = L / L_ref.
    pub fn ratio(&self) -> f32 {
        self.diagonal / REFERENCE_SIZE
    }

    /// √λ: how much slower than the teapot's this model's blast unfolds.
    pub fn time_scale(&self) -> f32 {
        self.ratio().sqrt()
    }

    /// The SI parameters a simulation of this model uses for `params` set in `mode`.
    pub fn effective(&self, params: &BlastParams, mode: ScaleMode) -> BlastParams {
        match mode {
            ScaleMode::Absolute => params.clone(),
            ScaleMode::Relative => {
                let lambda = self.ratio();
                let mut p = params.scaled(lambda);
                p.ground = self.floor + params.ground * lambda;
                p
            }
        }
    }
}

impl ModelScale {
    /// The relative values that give the SI values `effective` on this model: the inverse
    /// of [`ModelScale::effective`] in relative mode (what a UI switching from absolute to
    /// relative mode shows).
    pub fn relative(&self, effective: &BlastParams) -> BlastParams {
        let lambda = self.ratio();
        let mut p = effective.scaled(1.0 / lambda);
        p.ground = (effective.ground - self.floor) / lambda;
        p
    }

    /// `params` set in mode `from`, expressed for mode `to` so that the blast stays the same.
    pub fn convert(&self, params: &BlastParams, from: ScaleMode, to: ScaleMode) -> BlastParams {
        match (from, to) {
            (ScaleMode::Relative, ScaleMode::Absolute) => self.effective(params, from),
            (ScaleMode::Absolute, ScaleMode::Relative) => self.relative(params),
            _ => params.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_values_scale_and_absolute_ones_do_not() {
        let s = ModelScale {
            diagonal: 4.0 * REFERENCE_SIZE,
            floor: -1.0,
        };
        let p = BlastParams::default();
        let e = s.effective(&p, ScaleMode::Relative);
        assert_eq!(s.time_scale(), 2.0);
        assert!((e.tau - 2.0 * p.tau).abs() < 1e-7);
        assert!((e.radius - 4.0 * p.radius).abs() < 1e-6);
        assert!((e.push_alpha - 4.0 * p.push_alpha).abs() < 1e-6);
        assert!((e.a - 8.0 * p.a).abs() < 1e-6);
        assert_eq!(e.gravity, p.gravity);
        assert_eq!(e.ground, -1.0);
        assert_eq!(s.effective(&p, ScaleMode::Absolute), p);
        assert_eq!(ModelScale::default().effective(&p, ScaleMode::Relative), p);
    }

    #[test]
    fn converting_between_modes_keeps_the_effective_values() {
        let s = ModelScale {
            diagonal: 37.0,
            floor: 2.5,
        };
        let p = BlastParams::default();
        let abs = s.convert(&p, ScaleMode::Relative, ScaleMode::Absolute);
        let back = s.convert(&abs, ScaleMode::Absolute, ScaleMode::Relative);
        for f in crate::sim::PARAMS {
            let (a, b) = (p.get(f.name).unwrap(), back.get(f.name).unwrap());
            assert!(
                (a - b).abs() <= 1e-5 * a.abs().max(1e-3),
                "{}: {a} {b}",
                f.name
            );
        }
    }

    #[test]
    fn units_parse_their_symbols() {
        for u in Units::ALL {
            assert_eq!(Units::parse(u.symbol()), Some(u));
        }
        assert_eq!(Units::parse("furlong"), None);
        assert_eq!(ScaleMode::parse("absolute"), Some(ScaleMode::Absolute));
    }
}
