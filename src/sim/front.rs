//! The spherical blast wave front (METHOD §4, Step 4, a reading).
//!
//! ```text
//!   Constant:     r(t) = R + s·t
//!   SedovTaylor:  r(t) = R + s·t^(2/5)        (t in seconds; equal to Constant at t = 1 s)
//!   a fragment is reached when r(t) ≥ |centre − blast point|
//! ```

use super::params::FrontLaw;

/// The front's radius law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Front {
    /// Growth law.
    pub law: FrontLaw,
    /// `s` (m/s for the constant law).
    pub speed: f32,
    /// Radius at t = 0: the blast source radius R (m).
    pub start_radius: f32,
}

impl Front {
    /// Radius of the front `t` seconds after detonation (R for t ≤ 0).
    pub fn radius(&self, t: f32) -> f32 {
        let t = t.max(0.0);
        match self.law {
            FrontLaw::Constant => self.start_radius + self.speed * t,
            // libm: the same bits natively and in wasm.
            FrontLaw::SedovTaylor => self.start_radius + self.speed * libm::powf(t, 0.4),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laws_grow_as_documented() {
        let c = Front {
            law: FrontLaw::Constant,
            speed: 3.0,
            start_radius: 0.5,
        };
        assert_eq!(c.radius(-1.0), 0.5);
        assert!((c.radius(2.0) - 6.5).abs() < 1e-6);
        let s = Front {
            law: FrontLaw::SedovTaylor,
            ..c
        };
        assert!((s.radius(1.0) - c.radius(1.0)).abs() < 1e-6);
        // r − R ∝ t^(2/5): doubling t multiplies the travelled distance by 2^0.4.
        let ratio = (s.radius(0.2) - 0.5) / (s.radius(0.1) - 0.5);
        assert!((ratio - 2f32.powf(0.4)).abs() < 1e-5);
        // Fast at first: ahead of the constant law before 1 s.
        assert!(s.radius(0.1) > c.radius(0.1));
    }
}
