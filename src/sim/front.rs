//! The spherical blast wave front (docs/method.md §4.1, a reading).
//!
//! ```text
//!   Constant:     r(t) = R + s·t
//!   SedovTaylor:  r(t) = R + s·t₀·(t/t₀)^(2/5)      (equal to Constant at t = t₀)
//!   t₀ = 1 s × the model's time scale (1 s for the reference size)
//!   a fragment at distance d is reached when r(t) ≥ d, at t = r⁻¹(d)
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
    /// `t₀` of the Sedov–Taylor law (s): 1 s × the model's time scale.
    pub time_unit: f32,
}

impl Front {
    /// Radius of the front `t` seconds after detonation (R for t ≤ 0).
    pub fn radius(&self, t: f32) -> f32 {
        let t = t.max(0.0);
        match self.law {
            FrontLaw::Constant => self.start_radius + self.speed * t,
            // libm: the same bits natively and in wasm.
            FrontLaw::SedovTaylor => {
                let t0 = self.time_unit;
                self.start_radius + self.speed * t0 * libm::powf(t / t0, 0.4)
            }
        }
    }

    /// The time at which the radius reaches `d` (0 when it starts beyond `d`).
    pub fn time_to_reach(&self, d: f32) -> f32 {
        let travel = (d - self.start_radius).max(0.0) / self.speed;
        let t = match self.law {
            FrontLaw::Constant => travel,
            FrontLaw::SedovTaylor => self.time_unit * libm::powf(travel / self.time_unit, 2.5),
        };
        if t.is_finite() {
            t
        } else {
            0.0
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
            time_unit: 1.0,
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
        // The reach time inverts the radius law.
        for law in [c, s] {
            for t in [0.0f32, 0.05, 0.3, 2.0] {
                let back = law.time_to_reach(law.radius(t));
                assert!((back - t).abs() < 1e-5 * (1.0 + t), "{law:?} {t} {back}");
            }
        }
        let slow = Front {
            time_unit: 4.0,
            ..s
        };
        assert!((slow.radius(4.0) - c.radius(4.0)).abs() < 1e-5);
    }
}
