//! Every parameter of the simulation in one struct, with units, defaults and valid ranges.
//!
//! Values come from users (a page, a command line), so they are validated once, at the edge,
//! by [`BlastParams::validate`]; inside the crate a violated range is a bug.

use std::fmt;

use glam::Vec3;

/// How the radius of the spherical wave front grows with time (METHOD §4, a reading).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FrontLaw {
    /// `r(t) = R + s·t`: constant speed `s` = [`BlastParams::front_speed`].
    #[default]
    Constant,
    /// `r(t) = R + s·t^(2/5)` (Sedov–Taylor-like: fast at first, slowing down); at t = 1 s the
    /// front has travelled `s` × 1 m, as the constant law would.
    SedovTaylor,
}

/// How the field pushes a fragment: the force along `d = −∇v/|∇v|` (METHOD §4, Translation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PushLaw {
    /// `F = α · g · s` (the reading METHOD.md follows): g = |∇v|, s = interpolated speed.
    #[default]
    Product,
    /// `F = α · g + s`: the alternative reading of the garbled formula.
    Sum,
}

impl PushLaw {
    /// Magnitude of the push for gradient magnitude `g` and speed `s`.
    #[inline]
    pub fn magnitude(self, alpha: f32, g: f32, s: f32) -> f32 {
        match self {
            PushLaw::Product => alpha * g * s,
            PushLaw::Sum => alpha * g + s,
        }
    }
}

/// Parameters of one simulation. `Default` gives a believable blast for a teapot-sized
/// (≈ 0.3 m) object; every field names its unit, default and accepted range.
#[derive(Clone, Debug, PartialEq)]
pub struct BlastParams {
    /// `u`: air speed inside the blast source at t = 0 (m/s). Default 80. Range (0, 10⁴].
    pub u: f32,
    /// `R`: radius of the blast source (m). Default 0.1. Range (0, 10³].
    /// Nodes within R of the blast point start at speed `u`.
    pub radius: f32,
    /// `a`: diffusivity of the speed field, μ/ρ in eq. (4) (m²/s). Default 0.2. Range [0, 10⁴].
    pub a: f32,
    /// `c`: the constant pressure-gradient term of eq. (4) (m/s²). Default −15. Range [−10⁶, 0]:
    /// the pressure gradient behind the front decelerates the flow; speed is clamped at 0.
    pub c: f32,
    /// `τ`: fixed time step (s). Default 0.01 (the paper's). Range (0, 0.1].
    pub tau: f32,
    /// Grid nodes per axis; odd so that the centre node is the blast point. Default 21 (the
    /// paper's 20 cells). Range [5, 257], odd.
    pub grid_nodes: u32,
    /// Half the grid's edge length (m): the grid spans `blast ± extent` on every axis.
    /// `None` (default): 3 × the radius of the fragments' bounding sphere. Range (0, 10⁴].
    pub extent: Option<f32>,
    /// How the wave front's radius grows. Default [`FrontLaw::Constant`].
    pub front_law: FrontLaw,
    /// Wave front speed `s` of the front law (m/s). Default 4. Range (0, 10⁵].
    pub front_speed: f32,
    /// `k`: air-resistance coefficient, F_r = k |v|² against the velocity (kg/m).
    /// Default 0.002. Range [0, 10³].
    pub drag_k: f32,
    /// `α`: push coefficient of the field (kg for the product law). Default 0.006. Range [0, 10⁶].
    pub push_alpha: f32,
    /// Which push law to use. Default [`PushLaw::Product`].
    pub push_law: PushLaw,
    /// `b`: tumbling coefficient, T = b (d_f − d_n) l (rad/(s·m²)). Default 6000. Range [0, 10⁸].
    pub torque_b: f32,
    /// Gravity acceleration (m/s²). Default (0, −9.81, 0). Each component in [−10³, 10³].
    pub gravity: Vec3,
    /// Material density (kg/m³). Default 2400 (ceramic). Range (0, 10⁵].
    pub density: f32,
    /// Shell thickness used for the mass, m = area × thickness × density (m).
    /// Default 0.005 (the fracture's default shell). Range (0, 10].
    pub thickness: f32,
    /// Height of the ground plane (m, world y), `None` for no ground. Default `Some(0.0)`.
    /// Range [−10⁴, 10⁴].
    pub ground: Option<f32>,
    /// Fraction of the normal speed kept in a bounce off the ground. Default 0.3. Range [0, 1].
    pub restitution: f32,
    /// Coulomb friction coefficient against the ground. Default 0.6. Range [0, 10].
    pub friction: f32,
    /// Most fixed steps one [`crate::sim::Simulation::advance`] call may take; the rest of the
    /// time is dropped so a slow tab slows the blast down instead of spiralling.
    /// Default 8. Range [1, 1000].
    pub max_steps_per_advance: u32,
}

impl Default for BlastParams {
    fn default() -> Self {
        Self {
            u: 80.0,
            radius: 0.1,
            a: 0.2,
            c: -15.0,
            tau: 0.01,
            grid_nodes: 21,
            extent: None,
            front_law: FrontLaw::Constant,
            front_speed: 4.0,
            drag_k: 0.002,
            push_alpha: 0.006,
            push_law: PushLaw::Product,
            torque_b: 6000.0,
            gravity: Vec3::new(0.0, -9.81, 0.0),
            density: 2400.0,
            thickness: 0.005,
            ground: Some(0.0),
            restitution: 0.3,
            friction: 0.6,
            max_steps_per_advance: 8,
        }
    }
}

/// A parameter outside its accepted range; the message names the parameter and the range.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// Field name, as in [`BlastParams`].
    pub name: &'static str,
    /// The rejected value, formatted.
    pub value: String,
    /// The accepted range, in words, with the unit.
    pub range: &'static str,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "parameter `{}` = {} is out of range: expected {}",
            self.name, self.value, self.range
        )
    }
}

impl std::error::Error for ParamError {}

/// Inclusive/exclusive bound check that also rejects NaN and infinities.
fn check(
    name: &'static str,
    v: f32,
    lo: f32,
    lo_open: bool,
    hi: f32,
    range: &'static str,
) -> Result<(), ParamError> {
    let above = if lo_open { v > lo } else { v >= lo };
    if v.is_finite() && above && v <= hi {
        Ok(())
    } else {
        Err(ParamError {
            name,
            value: format!("{v}"),
            range,
        })
    }
}

impl BlastParams {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// The first field found outside its range (NaN and infinities are always outside).
    pub fn validate(&self) -> Result<(), ParamError> {
        check("u", self.u, 0.0, true, 1e4, "0 < u ≤ 10000 m/s")?;
        check("radius", self.radius, 0.0, true, 1e3, "0 < radius ≤ 1000 m")?;
        check("a", self.a, 0.0, false, 1e4, "0 ≤ a ≤ 10000 m²/s")?;
        check("c", self.c, -1e6, false, 0.0, "−10⁶ ≤ c ≤ 0 m/s²")?;
        check("tau", self.tau, 0.0, true, 0.1, "0 < tau ≤ 0.1 s")?;
        if !(5..=257).contains(&self.grid_nodes) || self.grid_nodes % 2 == 0 {
            return Err(ParamError {
                name: "grid_nodes",
                value: self.grid_nodes.to_string(),
                range: "an odd node count per axis from 5 to 257",
            });
        }
        if let Some(e) = self.extent {
            check("extent", e, 0.0, true, 1e4, "0 < extent ≤ 10000 m")?;
        }
        check(
            "front_speed",
            self.front_speed,
            0.0,
            true,
            1e5,
            "0 < front_speed ≤ 10⁵ m/s",
        )?;
        check(
            "drag_k",
            self.drag_k,
            0.0,
            false,
            1e3,
            "0 ≤ drag_k ≤ 1000 kg/m",
        )?;
        check(
            "push_alpha",
            self.push_alpha,
            0.0,
            false,
            1e6,
            "0 ≤ push_alpha ≤ 10⁶",
        )?;
        check(
            "torque_b",
            self.torque_b,
            0.0,
            false,
            1e8,
            "0 ≤ torque_b ≤ 10⁸ rad/(s·m²)",
        )?;
        for (name, g) in [
            ("gravity.x", self.gravity.x),
            ("gravity.y", self.gravity.y),
            ("gravity.z", self.gravity.z),
        ] {
            check(
                name,
                g,
                -1e3,
                false,
                1e3,
                "−1000 ≤ gravity ≤ 1000 m/s² per component",
            )?;
        }
        check(
            "density",
            self.density,
            0.0,
            true,
            1e5,
            "0 < density ≤ 10⁵ kg/m³",
        )?;
        check(
            "thickness",
            self.thickness,
            0.0,
            true,
            10.0,
            "0 < thickness ≤ 10 m",
        )?;
        if let Some(g) = self.ground {
            check("ground", g, -1e4, false, 1e4, "−10⁴ ≤ ground ≤ 10⁴ m")?;
        }
        check(
            "restitution",
            self.restitution,
            0.0,
            false,
            1.0,
            "0 ≤ restitution ≤ 1",
        )?;
        check(
            "friction",
            self.friction,
            0.0,
            false,
            10.0,
            "0 ≤ friction ≤ 10",
        )?;
        if !(1..=1000).contains(&self.max_steps_per_advance) {
            return Err(ParamError {
                name: "max_steps_per_advance",
                value: self.max_steps_per_advance.to_string(),
                range: "1 to 1000 steps",
            });
        }
        Ok(())
    }

    /// `r = a τ / h²`, the mesh ratio of the Douglas scheme for spacing `h`.
    pub fn mesh_ratio(&self, h: f32) -> f32 {
        self.a * self.tau / (h * h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        BlastParams::default().validate().unwrap();
    }

    #[test]
    fn rejects_nan_infinite_and_out_of_range_with_the_name() {
        let cases: Vec<(BlastParams, &str)> = vec![
            (
                BlastParams {
                    u: f32::NAN,
                    ..Default::default()
                },
                "u",
            ),
            (
                BlastParams {
                    tau: f32::INFINITY,
                    ..Default::default()
                },
                "tau",
            ),
            (
                BlastParams {
                    tau: 0.0,
                    ..Default::default()
                },
                "tau",
            ),
            (
                BlastParams {
                    a: -1.0,
                    ..Default::default()
                },
                "a",
            ),
            (
                BlastParams {
                    c: 1.0,
                    ..Default::default()
                },
                "c",
            ),
            (
                BlastParams {
                    grid_nodes: 20,
                    ..Default::default()
                },
                "grid_nodes",
            ),
            (
                BlastParams {
                    grid_nodes: 3,
                    ..Default::default()
                },
                "grid_nodes",
            ),
            (
                BlastParams {
                    extent: Some(-2.0),
                    ..Default::default()
                },
                "extent",
            ),
            (
                BlastParams {
                    gravity: Vec3::new(0.0, f32::NAN, 0.0),
                    ..Default::default()
                },
                "gravity.y",
            ),
            (
                BlastParams {
                    restitution: 1.5,
                    ..Default::default()
                },
                "restitution",
            ),
            (
                BlastParams {
                    max_steps_per_advance: 0,
                    ..Default::default()
                },
                "max_steps_per_advance",
            ),
        ];
        for (p, name) in cases {
            let e = p.validate().unwrap_err();
            assert_eq!(e.name, name);
            assert!(e.to_string().contains(name), "{e}");
        }
    }

    #[test]
    fn c_zero_and_a_zero_are_allowed() {
        BlastParams {
            c: 0.0,
            a: 0.0,
            ..Default::default()
        }
        .validate()
        .unwrap();
    }
}

/// Describes one numeric parameter for user interfaces: name (as in [`BlastParams::set`]),
/// unit, suggested slider range and a one-line description. Validation is always
/// [`BlastParams::validate`]; the range here is only what a slider offers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldInfo {
    /// Name accepted by [`BlastParams::get`] / [`BlastParams::set`].
    pub name: &'static str,
    /// Unit, for display.
    pub unit: &'static str,
    /// Suggested lower end of a slider.
    pub min: f32,
    /// Suggested upper end of a slider.
    pub max: f32,
    /// What it does.
    pub doc: &'static str,
}

const fn info(
    name: &'static str,
    unit: &'static str,
    min: f32,
    max: f32,
    doc: &'static str,
) -> FieldInfo {
    FieldInfo {
        name,
        unit,
        min,
        max,
        doc,
    }
}

/// Every parameter settable by name, in display order. Enumerations are numbers:
/// `front_law` 0 = constant, 1 = Sedov–Taylor; `push_law` 0 = α·g·s, 1 = α·g + s.
/// `extent` 0 means automatic; `ground_enabled` 0/1.
pub const FIELDS: &[FieldInfo] = &[
    info(
        "u",
        "m/s",
        1.0,
        400.0,
        "initial air speed inside the blast source",
    ),
    info("radius", "m", 0.01, 1.0, "blast source radius R"),
    info(
        "a",
        "m²/s",
        0.0,
        2.0,
        "diffusivity of the speed field (μ/ρ)",
    ),
    info(
        "c",
        "m/s²",
        -200.0,
        0.0,
        "pressure-gradient term (decelerates the flow)",
    ),
    info("tau", "s", 0.001, 0.05, "fixed time step τ"),
    info(
        "grid_nodes",
        "nodes",
        5.0,
        129.0,
        "grid nodes per axis (odd)",
    ),
    info(
        "extent",
        "m",
        0.0,
        20.0,
        "grid half size (0 = 3 × model radius)",
    ),
    info(
        "front_law",
        "",
        0.0,
        1.0,
        "front radius law: 0 constant speed, 1 Sedov–Taylor t^(2/5)",
    ),
    info("front_speed", "m/s", 0.1, 50.0, "wave-front speed"),
    info("drag_k", "kg/m", 0.0, 0.05, "air resistance k (F = k v²)"),
    info("push_alpha", "kg", 0.0, 0.1, "push coefficient α"),
    info("push_law", "", 0.0, 1.0, "push law: 0 α·g·s, 1 α·g + s"),
    info(
        "torque_b",
        "rad/(s·m²)",
        0.0,
        50000.0,
        "tumbling coefficient b",
    ),
    info("gravity", "m/s²", -30.0, 0.0, "gravity (y component)"),
    info("density", "kg/m³", 10.0, 20000.0, "material density"),
    info(
        "thickness",
        "m",
        0.0005,
        0.05,
        "shell thickness for the mass",
    ),
    info(
        "ground_enabled",
        "",
        0.0,
        1.0,
        "ground plane on (1) or off (0)",
    ),
    info("ground", "m", -10.0, 10.0, "ground height"),
    info(
        "restitution",
        "",
        0.0,
        1.0,
        "bounce: fraction of normal speed kept",
    ),
    info("friction", "", 0.0, 2.0, "ground friction coefficient"),
];

impl BlastParams {
    /// The value of parameter `name` (see [`FIELDS`]), `None` for an unknown name.
    pub fn get(&self, name: &str) -> Option<f32> {
        Some(match name {
            "u" => self.u,
            "radius" => self.radius,
            "a" => self.a,
            "c" => self.c,
            "tau" => self.tau,
            "grid_nodes" => self.grid_nodes as f32,
            "extent" => self.extent.unwrap_or(0.0),
            "front_law" => (self.front_law == FrontLaw::SedovTaylor) as u8 as f32,
            "front_speed" => self.front_speed,
            "drag_k" => self.drag_k,
            "push_alpha" => self.push_alpha,
            "push_law" => (self.push_law == PushLaw::Sum) as u8 as f32,
            "torque_b" => self.torque_b,
            "gravity" => self.gravity.y,
            "density" => self.density,
            "thickness" => self.thickness,
            "ground_enabled" => self.ground.is_some() as u8 as f32,
            "ground" => self.ground.unwrap_or(0.0),
            "restitution" => self.restitution,
            "friction" => self.friction,
            _ => return None,
        })
    }

    /// Sets parameter `name` to `value` and validates the result; on error `self` is
    /// unchanged and the message names the parameter and its range.
    ///
    /// # Errors
    /// An unknown name, a non-integer for an integer or switch parameter, or a value outside
    /// the parameter's range.
    pub fn set(&mut self, name: &'static str, value: f32) -> Result<(), ParamError> {
        let mut p = self.clone();
        let bad = |range: &'static str| ParamError {
            name,
            value: format!("{value}"),
            range,
        };
        let switch = |v: f32| -> Result<bool, ParamError> {
            match v {
                0.0 => Ok(false),
                1.0 => Ok(true),
                _ => Err(bad("0 or 1")),
            }
        };
        match name {
            "u" => p.u = value,
            "radius" => p.radius = value,
            "a" => p.a = value,
            "c" => p.c = value,
            "tau" => p.tau = value,
            "grid_nodes" => {
                if value.fract() != 0.0 || !(0.0..=1e6).contains(&value) {
                    return Err(bad("an odd node count per axis from 5 to 257"));
                }
                p.grid_nodes = value as u32;
            }
            "extent" => p.extent = if value == 0.0 { None } else { Some(value) },
            "front_law" => {
                p.front_law = if switch(value)? {
                    FrontLaw::SedovTaylor
                } else {
                    FrontLaw::Constant
                }
            }
            "front_speed" => p.front_speed = value,
            "drag_k" => p.drag_k = value,
            "push_alpha" => p.push_alpha = value,
            "push_law" => {
                p.push_law = if switch(value)? {
                    PushLaw::Sum
                } else {
                    PushLaw::Product
                }
            }
            "torque_b" => p.torque_b = value,
            "gravity" => p.gravity.y = value,
            "density" => p.density = value,
            "thickness" => p.thickness = value,
            "ground_enabled" => p.ground = switch(value)?.then_some(self.ground.unwrap_or(0.0)),
            "ground" => p.ground = Some(value),
            "restitution" => p.restitution = value,
            "friction" => p.friction = value,
            _ => {
                return Err(ParamError {
                    name,
                    value: format!("{value}"),
                    range: "a known parameter name",
                })
            }
        }
        p.validate()?;
        *self = p;
        Ok(())
    }
}

/// The `&'static str` spelling of a parameter name from [`FIELDS`], for [`BlastParams::set`].
pub fn field_name(name: &str) -> Option<&'static str> {
    FIELDS.iter().find(|f| f.name == name).map(|f| f.name)
}

#[cfg(test)]
mod field_tests {
    use super::*;

    #[test]
    fn every_field_round_trips_and_bad_values_leave_params_unchanged() {
        let mut p = BlastParams::default();
        for f in FIELDS {
            let v = p.get(f.name).unwrap_or_else(|| panic!("get {}", f.name));
            p.set(f.name, v)
                .unwrap_or_else(|e| panic!("set {}: {e}", f.name));
            assert_eq!(p.get(f.name), Some(v), "{}", f.name);
        }
        assert_eq!(p, BlastParams::default());
        for (name, v) in [
            ("u", f32::NAN),
            ("grid_nodes", 20.0),
            ("grid_nodes", 21.5),
            ("push_law", 0.5),
            ("tau", -1.0),
        ] {
            let e = p.set(field_name(name).unwrap(), v).unwrap_err();
            assert_eq!(e.name, name, "{e}");
            assert_eq!(p, BlastParams::default());
        }
        assert!(p.set("nonsense", 1.0).is_err());
        p.set("ground_enabled", 0.0).unwrap();
        assert_eq!(p.ground, None);
        p.set("extent", 2.0).unwrap();
        assert_eq!(p.extent, Some(2.0));
    }
}
