//! Every parameter of the simulation, written once: one table gives each parameter's name,
//! unit, default, accepted range, slider range and description, and generates the struct
//! [`BlastParams`], its `Default`, [`BlastParams::get`] / [`BlastParams::set`] by name,
//! [`BlastParams::validate`] and the [`PARAMS`] list that user interfaces and the generated
//! parameter reference (`docs/parameters.md`, `blastfield params`) read.
//!
//! Values come from users (a page, a command line), so they are validated once, at the edge;
//! inside the crate a violated range is a bug.
//!
//! ```text
//! Froude similarity (see `scale`): a parameter whose unit is m^a · s^b · kg^c scales with
//! the model's size ratio λ = L / L_ref as λ^(a + b/2 + 3c):
//!   lengths λ, times √λ, speeds √λ, accelerations 1, masses λ³, m²/s λ^1.5, kg/m² λ
//! Accepted ranges are stated for the reference size (λ = 1) and scale by the same rule.
//! ```

use std::fmt;

use glam::Vec3;

/// How the radius of the spherical wave front grows with time (a reading of the method).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FrontLaw {
    /// `r(t) = R + s·t`: constant speed `s` = [`BlastParams::front_speed`].
    #[default]
    Constant,
    /// `r(t) = R + s·t₀·(t/t₀)^(2/5)` (Sedov–Taylor-like: fast at first, slowing down), with
    /// `t₀` = 1 s × the model's time scale, where it meets the constant law.
    SedovTaylor,
}

/// How the field pushes a fragment: the force along `d = −∇v/|∇v|`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PushLaw {
    /// `F = α · g · s` (the reading the project follows): g = |∇v|, s = interpolated speed.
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

/// A parameter's unit: its symbol and how it scales under Froude similarity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    /// A pure number.
    One,
    /// m
    Metre,
    /// s
    Second,
    /// 1/s
    PerSecond,
    /// m/s
    MetrePerSecond,
    /// m/s²
    MetrePerSecondSquared,
    /// m²/s
    SquareMetrePerSecond,
    /// kg
    Kilogram,
    /// kg/m²
    KilogramPerSquareMetre,
    /// kg/m³
    KilogramPerCubicMetre,
    /// rad/(s·m²), the tumbling coefficient
    RadianPerSecondSquareMetre,
    /// grid nodes
    Nodes,
    /// simulation steps
    Steps,
}

impl Unit {
    /// The symbol shown next to a value.
    pub const fn symbol(self) -> &'static str {
        match self {
            Unit::One => "",
            Unit::Metre => "m",
            Unit::Second => "s",
            Unit::PerSecond => "1/s",
            Unit::MetrePerSecond => "m/s",
            Unit::MetrePerSecondSquared => "m/s²",
            Unit::SquareMetrePerSecond => "m²/s",
            Unit::Kilogram => "kg",
            Unit::KilogramPerSquareMetre => "kg/m²",
            Unit::KilogramPerCubicMetre => "kg/m³",
            Unit::RadianPerSecondSquareMetre => "rad/(s·m²)",
            Unit::Nodes => "nodes",
            Unit::Steps => "steps",
        }
    }

    /// `(a, b, c)` for m^a · s^b · kg^c.
    pub const fn dimensions(self) -> (i8, i8, i8) {
        match self {
            Unit::One | Unit::Nodes | Unit::Steps => (0, 0, 0),
            Unit::Metre => (1, 0, 0),
            Unit::Second => (0, 1, 0),
            Unit::PerSecond => (0, -1, 0),
            Unit::MetrePerSecond => (1, -1, 0),
            Unit::MetrePerSecondSquared => (1, -2, 0),
            Unit::SquareMetrePerSecond => (2, -1, 0),
            Unit::Kilogram => (0, 0, 1),
            Unit::KilogramPerSquareMetre => (-2, 0, 1),
            Unit::KilogramPerCubicMetre => (-3, 0, 1),
            Unit::RadianPerSecondSquareMetre => (-2, -1, 0),
        }
    }

    /// The exponent e of λ^e under Froude similarity: lengths λ, times √λ, masses λ³
    /// (density is kept, so a mass scales as a volume).
    pub fn froude_exponent(self) -> f32 {
        let (a, b, c) = self.dimensions();
        f32::from(a) + 0.5 * f32::from(b) + 3.0 * f32::from(c)
    }
}

/// What values a parameter accepts, stated at the reference size; real ranges scale with the
/// parameter's unit (see [`Unit::froude_exponent`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// A real number in `lo < x ≤ hi` (`lo_open`) or `lo ≤ x ≤ hi`.
    Real {
        /// Lower bound.
        lo: f32,
        /// Whether the lower bound itself is excluded.
        lo_open: bool,
        /// Upper bound (included).
        hi: f32,
    },
    /// 0 (automatic) or a real number in `lo ≤ x ≤ hi`.
    AutoOrReal {
        /// Lower bound of a set value.
        lo: f32,
        /// Upper bound.
        hi: f32,
    },
    /// An integer in `lo ..= hi`, odd when `odd`.
    Integer {
        /// Lower bound.
        lo: u32,
        /// Upper bound.
        hi: u32,
        /// Only odd values.
        odd: bool,
    },
    /// 0 or 1.
    Switch,
}

/// One parameter as user interfaces see it; built by the table in this file.
#[derive(Clone, Copy)]
pub struct ParamInfo {
    /// Name accepted by [`BlastParams::get`] / [`BlastParams::set`] (the struct field's name).
    pub name: &'static str,
    /// Unit and scaling.
    pub unit: Unit,
    /// Accepted values at the reference size.
    pub kind: Kind,
    /// Suggested lower end of a slider (reference size).
    pub min: f32,
    /// Suggested upper end of a slider (reference size).
    pub max: f32,
    /// What it does: the field's documentation.
    pub doc: &'static str,
    get: fn(&BlastParams) -> f32,
    put: fn(&mut BlastParams, f32),
}

impl fmt::Debug for ParamInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ParamInfo")
            .field("name", &self.name)
            .field("unit", &self.unit)
            .field("kind", &self.kind)
            .finish_non_exhaustive()
    }
}

impl ParamInfo {
    /// The first sentence of [`ParamInfo::doc`], for a tooltip or a table.
    pub fn summary(&self) -> &'static str {
        let d = self.doc.trim_start();
        let end = d.find(['\n']).unwrap_or(d.len());
        d[..end].trim_end()
    }

    /// The default value (as a number: switches 0/1, enumerations their index).
    pub fn default_value(&self) -> f32 {
        (self.get)(&BlastParams::default())
    }

    /// Writes `v` into `p` as this parameter's number, with no check at all: for tests that
    /// must hand [`BlastParams::validate`] values no setter would let through.
    pub fn write_unchecked(&self, p: &mut BlastParams, v: f32) {
        (self.put)(p, v);
    }

    /// Froude exponent of the unit.
    pub fn exponent(&self) -> f32 {
        self.unit.froude_exponent()
    }

    /// The accepted range in words, with the unit, at size ratio `scale` (1 = reference).
    pub fn range_text(&self, scale: f32) -> String {
        let unit = self.unit.symbol();
        let f = scale_factor(self.unit, scale);
        let num = |x: f32| format_number(x * f);
        let u = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        match self.kind {
            Kind::Real { lo, lo_open, hi } => {
                let rel = if lo_open { "<" } else { "≤" };
                format!("{} {rel} {} ≤ {}{u}", num(lo), self.name, num(hi))
            }
            Kind::AutoOrReal { lo, hi } => {
                format!(
                    "0 (automatic) or {} ≤ {} ≤ {}{u}",
                    num(lo),
                    self.name,
                    num(hi)
                )
            }
            Kind::Integer { lo, hi, odd } => {
                let odd = if odd { "an odd" } else { "an" };
                format!("{odd} integer from {lo} to {hi}{u}")
            }
            Kind::Switch => "0 (off) or 1 (on)".into(),
        }
    }

    /// Checks `v` against this parameter's range at size ratio `scale`.
    fn check(&self, v: f32, scale: f32) -> Result<(), ParamError> {
        let f = scale_factor(self.unit, scale);
        // Scaled bounds carry one rounding of their own: allow it on closed bounds.
        let slack = if f == 1.0 { 0.0 } else { 1e-5 };
        let ok = v.is_finite()
            && match self.kind {
                Kind::Real { lo, lo_open, hi } => {
                    let (lo, hi) = (lo * f, hi * f);
                    let above = if lo_open {
                        v > lo
                    } else {
                        v >= lo - slack * lo.abs()
                    };
                    above && v <= hi + slack * hi.abs()
                }
                Kind::AutoOrReal { lo, hi } => {
                    let (lo, hi) = (lo * f, hi * f);
                    v == 0.0 || (v >= lo * (1.0 - slack) && v <= hi * (1.0 + slack))
                }
                Kind::Integer { lo, hi, odd } => {
                    v.fract() == 0.0
                        && v >= lo as f32
                        && v <= hi as f32
                        && (!odd || (v as u32) % 2 == 1)
                }
                Kind::Switch => v == 0.0 || v == 1.0,
            };
        if ok {
            Ok(())
        } else {
            Err(ParamError {
                name: self.name,
                value: format_number(v),
                range: self.range_text(scale),
            })
        }
    }
}

/// λ^e for `unit` at size ratio `scale`.
pub fn scale_factor(unit: Unit, scale: f32) -> f32 {
    let e = unit.froude_exponent();
    if e == 0.0 || scale == 1.0 {
        1.0
    } else {
        libm::powf(scale, e)
    }
}

/// A number as a person would write it: no trailing zeros, exponent form for very large or
/// small magnitudes.
pub fn format_number(x: f32) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-3..1e6).contains(&a) {
        let s = format!("{:.6}", x);
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_owned()
    } else {
        format!("{x:e}")
    }
}

/// A parameter outside its accepted range; the message names the parameter and the range.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// Parameter name, as in [`PARAMS`].
    pub name: &'static str,
    /// The rejected value, formatted.
    pub value: String,
    /// The accepted range, in words, with the unit.
    pub range: String,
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

/// Writes the struct, its `Default` and the [`PARAMS`] table from one list. Each entry:
/// doc lines, `name: Type = default`, then `[unit, accepted values, slider min, slider max]`
/// and how to read and write it as a number.
macro_rules! parameters {
    ($(
        $(#[doc = $doc:literal])+
        $name:ident : $ty:ty = $default:expr,
        [$unit:ident, $kind:expr, $min:expr, $max:expr],
        |$g:ident| $get:expr,
        |$s:ident, $v:ident| $set:expr;
    )+) => {
        /// Parameters of one simulation, in SI units at whatever size the model has. The
        /// defaults are the reference values for the built-in teapot (a model
        /// [`crate::sim::scale::REFERENCE_SIZE`] across); [`crate::sim::scale`] turns them into
        /// values for a model of any size. Every parameter names its unit and accepted range (at
        /// the reference size) in [`PARAMS`] and in `docs/parameters.md`.
        #[derive(Clone, Debug, PartialEq)]
        pub struct BlastParams {
            $(
                $(#[doc = $doc])+
                #[doc = ""]
                #[doc = concat!("Unit `", stringify!($unit), "`; default `", stringify!($default),
                                "`; accepted: `", stringify!($kind), "`.")]
                pub $name: $ty,
            )+
        }

        impl Default for BlastParams {
            fn default() -> Self {
                Self { $($name: $default,)+ }
            }
        }

        /// Every parameter settable by name, in display order.
        pub const PARAMS: &[ParamInfo] = &[
            $(ParamInfo {
                name: stringify!($name),
                unit: Unit::$unit,
                kind: $kind,
                min: $min,
                max: $max,
                doc: concat!($($doc, "\n"),+),
                get: |$g: &BlastParams| -> f32 { $get },
                put: |$s: &mut BlastParams, $v: f32| { $set },
            },)+
        ];
    };
}

const fn real(lo: f32, hi: f32) -> Kind {
    Kind::Real {
        lo,
        lo_open: false,
        hi,
    }
}

const fn positive(hi: f32) -> Kind {
    Kind::Real {
        lo: 0.0,
        lo_open: true,
        hi,
    }
}

parameters! {
    /// Initial air speed inside the blast source, `u`.
    u: f32 = 100.0,
    [MetrePerSecond, positive(1e4), 1.0, 200.0], |p| p.u, |p, v| p.u = v;

    /// Radius of the blast source, `R`: nodes within R of the blast point start at speed u;
    /// the front starts there.
    radius: f32 = 0.2,
    [Metre, positive(1e3), 0.01, 0.3], |p| p.radius, |p, v| p.radius = v;

    /// Diffusivity of the speed field, `a` (μ/ρ in eq. 4).
    a: f32 = 0.066,
    [SquareMetrePerSecond, real(0.0, 1e4), 0.0, 0.5], |p| p.a, |p, v| p.a = v;

    /// The constant pressure-gradient term `c` of eq. 4; ≤ 0: the pressure gradient behind
    /// the front slows the flow down.
    c: f32 = -7.2,
    [MetrePerSecondSquared, real(-1e6, 0.0), -100.0, 0.0], |p| p.c, |p, v| p.c = v;

    /// Clamp the speed at v ≥ 0 after every step (1, the project's reading: air speed is a
    /// magnitude) or let c drive it negative (0).
    clamp: bool = true,
    [One, Kind::Switch, 0.0, 1.0], |p| f32::from(u8::from(p.clamp)), |p, v| p.clamp = v != 0.0;

    /// Fixed time step `τ` (the paper's 0.01 s). Bounded below so that 10 s (× the model's
    /// time scale) is at most 10 000 steps.
    tau: f32 = 0.01,
    [Second, real(1e-3, 0.1), 0.001, 0.05], |p| p.tau, |p, v| p.tau = v;

    /// Grid nodes per axis; odd so that the centre node is the blast point (21 = the paper's
    /// 20 cells).
    grid_nodes: u32 = 21,
    [Nodes, Kind::Integer { lo: 5, hi: 257, odd: true }, 5.0, 129.0],
    |p| p.grid_nodes as f32, |p, v| p.grid_nodes = v as u32;

    /// Half the grid's edge length: the grid spans blast ± extent on every axis. 0: automatic,
    /// 3 × the radius of the fragments' bounding sphere and at least 1.5 × the farthest
    /// vertex from the blast along an axis.
    extent: f32 = 0.0,
    [Metre, Kind::AutoOrReal { lo: 1e-3, hi: 1e4 }, 0.0, 2.0], |p| p.extent, |p, v| p.extent = v;

    /// How the front's radius grows: 0 constant speed, 1 Sedov–Taylor-like t^(2/5).
    front_law: FrontLaw = FrontLaw::Constant,
    [One, Kind::Switch, 0.0, 1.0], |p| f32::from(u8::from(p.front_law == FrontLaw::SedovTaylor)),
    |p, v| p.front_law = if v == 0.0 { FrontLaw::Constant } else { FrontLaw::SedovTaylor };

    /// Speed `s` of the wave front's radius law.
    front_speed: f32 = 2.4,
    [MetrePerSecond, positive(1e5), 0.1, 20.0], |p| p.front_speed, |p, v| p.front_speed = v;

    /// Air-resistance coefficient `k`, per m² of a fragment's outer area A:
    /// F_r = k · A · |v|² against the fragment's velocity.
    drag_k: f32 = 80.0,
    [KilogramPerCubicMetre, real(0.0, 1e6), 0.0, 200.0], |p| p.drag_k, |p, v| p.drag_k = v;

    /// Push coefficient `α` of the field, per m² of a fragment's outer area A:
    /// F = α · A · |∇v| · s along −∇v (product law).
    push_alpha: f32 = 0.062,
    [KilogramPerSquareMetre, real(0.0, 1e6), 0.0, 1.0], |p| p.push_alpha, |p, v| p.push_alpha = v;

    /// Which push law: 0 α·g·s (the reading followed), 1 α·g + s.
    push_law: PushLaw = PushLaw::Product,
    [One, Kind::Switch, 0.0, 1.0], |p| f32::from(u8::from(p.push_law == PushLaw::Sum)),
    |p, v| p.push_law = if v == 0.0 { PushLaw::Product } else { PushLaw::Sum };

    /// Tumbling coefficient `b`: T = b (d_f − d_n) l sets the spin once, at wake-up.
    torque_b: f32 = 230000.0,
    [RadianPerSecondSquareMetre, real(0.0, 1e8), 0.0, 500000.0],
    |p| p.torque_b, |p, v| p.torque_b = v;

    /// Gravity acceleration (the y component is the one settable by name; x and z are
    /// checked against the same range).
    gravity: Vec3 = Vec3::new(0.0, -9.81, 0.0),
    [MetrePerSecondSquared, real(-1e3, 1e3), -30.0, 0.0], |p| p.gravity.y, |p, v| p.gravity.y = v;

    /// Material density: mass = outer area × thickness × density.
    density: f32 = 2400.0,
    [KilogramPerCubicMetre, positive(1e5), 10.0, 20000.0], |p| p.density, |p, v| p.density = v;

    /// Shell thickness: the fracture's inner walls are this far behind the surface, and the
    /// mass uses it (the one owner of the thickness).
    thickness: f32 = 0.005,
    [Metre, positive(10.0), 0.0005, 0.03], |p| p.thickness, |p, v| p.thickness = v;

    /// Ground plane on (1) or off (0).
    ground_enabled: bool = true,
    [One, Kind::Switch, 0.0, 1.0],
    |p| f32::from(u8::from(p.ground_enabled)), |p, v| p.ground_enabled = v != 0.0;

    /// Height of the ground plane (world y). In relative mode: above the model's lowest point.
    ground: f32 = 0.0,
    [Metre, real(-1e4, 1e4), -0.5, 0.5], |p| p.ground, |p, v| p.ground = v;

    /// Fraction of the normal speed kept in a bounce off the ground.
    restitution: f32 = 0.26,
    [One, real(0.0, 1.0), 0.0, 1.0], |p| p.restitution, |p, v| p.restitution = v;

    /// Coulomb friction coefficient against the ground.
    friction: f32 = 0.15,
    [One, real(0.0, 10.0), 0.0, 2.0], |p| p.friction, |p, v| p.friction = v;

    /// Rate at which ground contact damps a fragment's spin: ω ← ω·exp(−rate·t) over the
    /// time spent touching the ground.
    spin_damping: f32 = 0.8,
    [PerSecond, real(0.0, 1e4), 0.0, 100.0], |p| p.spin_damping, |p, v| p.spin_damping = v;

    /// Below this speed a fragment touching the ground, with no field push, comes to rest.
    rest_speed: f32 = 0.05,
    [MetrePerSecond, real(0.0, 1e3), 0.0, 0.5], |p| p.rest_speed, |p, v| p.rest_speed = v;

    /// Rest only in a pose that stands (1): a slow piece whose centre of mass is past its
    /// support, or barely over it, tips over its nearest support edge first (src/sim/support.rs);
    /// 0: a slow piece rests in whatever pose it is in.
    topple: bool = true,
    [One, Kind::Switch, 0.0, 1.0], |p| f32::from(u8::from(p.topple)), |p, v| p.topple = v != 0.0;

    /// Most fixed steps one `Simulation::advance` call may take; the rest of the time is
    /// dropped so that a slow tab slows the blast down instead of spiralling.
    max_steps_per_advance: u32 = 8,
    [Steps, Kind::Integer { lo: 1, hi: 1000, odd: false }, 1.0, 64.0],
    |p| p.max_steps_per_advance as f32, |p, v| p.max_steps_per_advance = v as u32;

    /// Smoke and dust particles a scene holds at most (0: none). However many, the cloud does
    /// not hide the debris: each billboard is at most 35 % opaque and thins as it spreads.
    particles: u32 = 6000,
    [One, Kind::Integer { lo: 0, hi: 100000, odd: false }, 0.0, 20000.0],
    |p| p.particles as f32, |p, v| p.particles = v as u32;

    /// How long a smoke or dust particle lives: it grows and fades over this time (3 s for the
    /// teapot, 15 of its time units √(L/g)).
    particle_life: f32 = 3.0,
    [Second, real(0.05, 600.0), 0.2, 10.0], |p| p.particle_life, |p, v| p.particle_life = v;

    /// Smoke given off, as a multiple of the default amount (from the cracks and the fading
    /// fireball); 0: none.
    smoke_amount: f32 = 1.0,
    [One, real(0.0, 50.0), 0.0, 5.0], |p| p.smoke_amount, |p, v| p.smoke_amount = v;

    /// Dust raised, as a multiple of the default amount (from the cracks and where pieces
    /// strike the ground); 0: none.
    dust_amount: f32 = 1.0,
    [One, real(0.0, 50.0), 0.0, 5.0], |p| p.dust_amount, |p, v| p.dust_amount = v;

    /// The particles' colours: 0 grey smoke and earth-brown dust, 1 black smoke and dark
    /// dust (oil, rubber), 2 white smoke and pale dust (plaster, snow, steam).
    particle_palette: u32 = 0,
    [One, Kind::Integer { lo: 0, hi: 2, odd: false }, 0.0, 2.0],
    |p| p.particle_palette as f32, |p, v| p.particle_palette = v as u32;
}

/// Largest memory the grids of one simulation may take (bytes).
pub const MAX_GRID_BYTES: f64 = 256.0 * 1024.0 * 1024.0;
/// Largest mesh ratio r = a τ / h² accepted: the scheme is stable for any r, but beyond this
/// the f32 factors lose the field to rounding.
pub const MAX_MESH_RATIO: f32 = 1e6;

impl BlastParams {
    /// Checks every parameter against its range at the reference size.
    ///
    /// # Errors
    /// The first parameter found outside its range (NaN and infinities are always outside).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.validate_at(1.0)
    }

    /// Checks every parameter against its range scaled to size ratio `scale` = L / L_ref (see
    /// [`Unit::froude_exponent`]); `scale` itself must be positive and finite.
    ///
    /// # Errors
    /// The first parameter found outside its range.
    pub fn validate_at(&self, scale: f32) -> Result<(), ParamError> {
        let scale = if scale.is_finite() && scale > 0.0 {
            scale
        } else {
            1.0
        };
        for f in PARAMS {
            f.check((f.get)(self), scale)?;
        }
        let gravity = param("gravity").expect("gravity is in the table");
        for (name, g) in [("gravity.x", self.gravity.x), ("gravity.z", self.gravity.z)] {
            gravity
                .check(g, scale)
                .map_err(|e| ParamError { name, ..e })?;
        }
        Ok(())
    }

    /// The conditions that join several parameters with the grid a blast gets: spacing h > 0,
    /// mesh ratio a τ / h² finite and ≤ [`MAX_MESH_RATIO`], and `blasts` grids of
    /// `grid_nodes`³ within [`MAX_GRID_BYTES`].
    ///
    /// # Errors
    /// The parameter to change, with the reason.
    pub fn check_grid(
        &self,
        half_extent: f32,
        blasts: usize,
        bytes_per_node: usize,
    ) -> Result<(), ParamError> {
        let n = self.grid_nodes.max(2) as f32;
        let h = 2.0 * half_extent / (n - 1.0);
        if !(h.is_finite() && h > 0.0 && h.is_normal()) {
            return Err(ParamError {
                name: "extent",
                value: format_number(half_extent),
                range: "a grid spacing 2·extent/(grid_nodes − 1) that is positive and finite"
                    .into(),
            });
        }
        let r = self.mesh_ratio(h);
        if !(r.is_finite() && r <= MAX_MESH_RATIO) {
            return Err(ParamError {
                name: "a",
                value: format_number(self.a),
                range: format!(
                    "a mesh ratio a·τ/h² ≤ {} (now {}: lower a or tau, or widen the grid)",
                    format_number(MAX_MESH_RATIO),
                    format_number(r)
                ),
            });
        }
        let nodes = f64::from(self.grid_nodes).powi(3);
        let bytes = nodes * bytes_per_node as f64 * blasts.max(1) as f64;
        if bytes > MAX_GRID_BYTES {
            return Err(ParamError {
                name: "grid_nodes",
                value: self.grid_nodes.to_string(),
                range: format!(
                    "grids within {} MB ({blasts} blast(s) × {}³ nodes need {:.0} MB)",
                    MAX_GRID_BYTES / 1048576.0,
                    self.grid_nodes,
                    bytes / 1048576.0
                ),
            });
        }
        Ok(())
    }

    /// `r = a τ / h²`, the mesh ratio of the Douglas scheme for spacing `h`.
    pub fn mesh_ratio(&self, h: f32) -> f32 {
        self.a * self.tau / (h * h)
    }

    /// The ground height when the ground is on.
    pub fn ground_height(&self) -> Option<f32> {
        self.ground_enabled.then_some(self.ground)
    }

    /// The grid's half extent when set, `None` for automatic.
    pub fn fixed_extent(&self) -> Option<f32> {
        (self.extent != 0.0).then_some(self.extent)
    }

    /// Every parameter's value, in the order of [`PARAMS`].
    pub fn values(&self) -> Vec<f32> {
        PARAMS.iter().map(|f| (f.get)(self)).collect()
    }

    /// Parameters from [`BlastParams::values`]' list, unchecked (they were checked when set);
    /// `None` when the list's length is not the table's.
    pub fn from_values(values: &[f32]) -> Option<Self> {
        if values.len() != PARAMS.len() {
            return None;
        }
        let mut p = Self::default();
        for (f, &v) in PARAMS.iter().zip(values) {
            (f.put)(&mut p, v);
        }
        Some(p)
    }

    /// The value of parameter `name` (see [`PARAMS`]), `None` for an unknown name.
    pub fn get(&self, name: &str) -> Option<f32> {
        param(name).map(|f| (f.get)(self))
    }

    /// Sets parameter `name` to `value` when it is within its range at the reference size;
    /// on error `self` is unchanged and the message names the parameter and its range.
    ///
    /// # Errors
    /// An unknown name, a non-integer for an integer or switch parameter, or a value outside
    /// the parameter's range.
    pub fn set(&mut self, name: &str, value: f32) -> Result<(), ParamError> {
        self.set_at(name, value, 1.0)
    }

    /// [`BlastParams::set`] with the range scaled to size ratio `scale` (absolute values for
    /// a model of that size).
    ///
    /// # Errors
    /// As [`BlastParams::set`].
    pub fn set_at(&mut self, name: &str, value: f32, scale: f32) -> Result<(), ParamError> {
        let f = param(name).ok_or_else(|| ParamError {
            name: "name",
            value: name.to_owned(),
            range: format!("one of {}", names().collect::<Vec<_>>().join(", ")),
        })?;
        f.check(value, scale)?;
        (f.put)(self, value);
        Ok(())
    }

    /// Every parameter multiplied by λ^e for its unit (`scale` = λ): the values for a model
    /// `scale` times the size these are for, under Froude similarity. Switches, counts and
    /// dimensionless numbers are unchanged; so are gravity and density.
    pub fn scaled(&self, scale: f32) -> BlastParams {
        let mut p = self.clone();
        for f in PARAMS {
            if f.exponent() != 0.0 {
                (f.put)(&mut p, (f.get)(self) * scale_factor(f.unit, scale));
            }
        }
        p
    }
}

/// The table entry for `name`.
pub fn param(name: &str) -> Option<&'static ParamInfo> {
    PARAMS.iter().find(|f| f.name == name)
}

/// The `&'static str` spelling of a parameter name from [`PARAMS`].
pub fn param_name(name: &str) -> Option<&'static str> {
    param(name).map(|f| f.name)
}

fn names() -> impl Iterator<Item = &'static str> {
    PARAMS.iter().map(|f| f.name)
}

/// The parameter reference as a Markdown page: how values relate to the model's size, then
/// one row per parameter (name, unit, default, accepted range, slider range, Froude exponent,
/// description). `docs/parameters.md` is this text (`make docs` writes it; a test checks it).
pub fn markdown_reference() -> String {
    let mut s = String::from(
        "# Parameters\n\n\
         Generated from the table in `src/sim/params.rs` (`make docs`); do not edit by hand.\n\n\
         In **relative** mode (the default) every value is the one for the built-in teapot, a \
         model 0.41 m across, and the simulation uses it scaled to the model's size L by Froude \
         similarity: with λ = L / 0.41 m, a parameter whose unit is m^a·s^b·kg^c is multiplied \
         by λ^(a + b/2 + 3c) (the column *scales as λ^*): lengths × λ, times and speeds × √λ, \
         accelerations (gravity, c) unchanged. The ground is then `ground × λ` above the \
         model's lowest point. In **absolute** mode the values are SI and used as they are; \
         their accepted ranges are the ones below scaled the same way to the model's size. \
         The file's length unit (`--units` / the page's *File unit*: m, cm, mm, in) is applied \
         to the model first.\n\n",
    );
    s.push_str(&markdown_table());
    s
}

/// The parameter table in Markdown (see [`markdown_reference`]).
pub fn markdown_table() -> String {
    let mut s = String::from(
        "| name | unit | default | accepted (reference size) | slider | scales as λ^ | what it does |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for f in PARAMS {
        let doc = f.doc.split_whitespace().collect::<Vec<_>>().join(" ");
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} … {} | {} | {} |\n",
            f.name,
            f.unit.symbol(),
            format_number(f.default_value()),
            f.range_text(1.0),
            format_number(f.min),
            format_number(f.max),
            format_number(f.exponent()),
            doc
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_inside_their_sliders() {
        BlastParams::default().validate().unwrap();
        for f in PARAMS {
            let d = f.default_value();
            assert!(
                f.min <= d && d <= f.max,
                "{}: {d} outside its slider",
                f.name
            );
            f.check(f.min, 1.0)
                .unwrap_or_else(|e| panic!("slider min: {e}"));
            f.check(f.max, 1.0)
                .unwrap_or_else(|e| panic!("slider max: {e}"));
        }
    }

    #[test]
    fn rejects_nan_infinite_and_out_of_range_with_the_name() {
        let d = BlastParams::default;
        let cases: Vec<(BlastParams, &str)> = vec![
            (BlastParams { u: f32::NAN, ..d() }, "u"),
            (
                BlastParams {
                    tau: f32::INFINITY,
                    ..d()
                },
                "tau",
            ),
            (BlastParams { tau: 0.0, ..d() }, "tau"),
            (BlastParams { tau: 1e-4, ..d() }, "tau"),
            (BlastParams { a: -1.0, ..d() }, "a"),
            (BlastParams { c: 1.0, ..d() }, "c"),
            (
                BlastParams {
                    grid_nodes: 20,
                    ..d()
                },
                "grid_nodes",
            ),
            (
                BlastParams {
                    grid_nodes: 3,
                    ..d()
                },
                "grid_nodes",
            ),
            (
                BlastParams {
                    extent: -2.0,
                    ..d()
                },
                "extent",
            ),
            (
                BlastParams {
                    extent: 1e-30,
                    ..d()
                },
                "extent",
            ),
            (
                BlastParams {
                    gravity: Vec3::new(0.0, f32::NAN, 0.0),
                    ..d()
                },
                "gravity",
            ),
            (
                BlastParams {
                    gravity: Vec3::new(1e9, -9.81, 0.0),
                    ..d()
                },
                "gravity.x",
            ),
            (
                BlastParams {
                    restitution: 1.5,
                    ..d()
                },
                "restitution",
            ),
            (
                BlastParams {
                    max_steps_per_advance: 0,
                    ..d()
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

    #[test]
    fn every_param_round_trips_and_bad_values_leave_params_unchanged() {
        let mut p = BlastParams::default();
        for f in PARAMS {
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
            let e = p.set(name, v).unwrap_err();
            assert_eq!(e.name, name, "{e}");
            assert_eq!(p, BlastParams::default());
        }
        assert!(p.set("nonsense", 1.0).is_err());
        p.set("ground_enabled", 0.0).unwrap();
        assert_eq!(p.ground_height(), None);
        p.set("extent", 2.0).unwrap();
        assert_eq!(p.fixed_extent(), Some(2.0));
    }

    #[test]
    fn froude_exponents_follow_the_units() {
        let e = |name: &str| param(name).unwrap().exponent();
        assert_eq!(e("u"), 0.5);
        assert_eq!(e("tau"), 0.5);
        assert_eq!(e("radius"), 1.0);
        assert_eq!(e("a"), 1.5);
        assert_eq!(e("c"), 0.0);
        assert_eq!(e("gravity"), 0.0);
        assert_eq!(e("drag_k"), 0.0);
        assert_eq!(e("push_alpha"), 1.0);
        assert_eq!(e("torque_b"), -2.5);
        assert_eq!(e("spin_damping"), -0.5);
        assert_eq!(e("density"), 0.0);
    }

    #[test]
    fn scaled_values_pass_the_scaled_ranges_at_the_bounds() {
        for scale in [0.01f32, 0.0241, 1.0, 3.7, 488.0, 1e3] {
            for f in PARAMS {
                if let Kind::Real { lo, lo_open, hi } = f.kind {
                    for v in [if lo_open { hi * 1e-6 } else { lo }, hi] {
                        let mut p = BlastParams::default();
                        (f.put)(&mut p, v);
                        let s = p.scaled(scale);
                        s.validate_at(scale)
                            .unwrap_or_else(|e| panic!("λ = {scale}, {} = {v}: {e}", f.name));
                    }
                }
            }
        }
    }

    #[test]
    fn grid_conditions_name_the_parameter() {
        let p = BlastParams::default();
        assert_eq!(p.check_grid(0.0, 1, 28).unwrap_err().name, "extent");
        assert_eq!(p.check_grid(1e-38, 1, 28).unwrap_err().name, "extent");
        let fine = BlastParams {
            a: 1e4,
            tau: 0.1,
            grid_nodes: 257,
            ..p.clone()
        };
        assert_eq!(fine.check_grid(1e-3, 1, 28).unwrap_err().name, "a");
        let big = BlastParams {
            grid_nodes: 257,
            ..p.clone()
        };
        assert_eq!(big.check_grid(1.0, 1, 28).unwrap_err().name, "grid_nodes");
        p.check_grid(1.0, 4, 28).unwrap();
    }
}
