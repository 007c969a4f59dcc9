//! What the page names and lists: the parameter table as rows, the camera as a plain record,
//! and the names of modes, units, display options and solvers, read with a message that says
//! the choices.

use serde::Serialize;

use super::{Session, SessionError};
use crate::sim::{ScaleMode, Units, PARAMS};
use crate::view::Toggle;

/// One row of the parameter table as the page shows it.
#[derive(Serialize)]
pub struct ParamRow {
    /// The parameter's name.
    pub name: &'static str,
    /// Its SI unit's symbol.
    pub unit: &'static str,
    /// The slider's range at the reference size.
    pub min: f32,
    /// The slider's range at the reference size.
    pub max: f32,
    /// What it does.
    pub doc: &'static str,
    /// The default at the reference size.
    pub default: f32,
    /// The accepted range at the reference size, in words.
    pub range: String,
    /// The value scales as λ^exponent with the model's size in relative mode.
    pub exponent: f32,
}

/// Every parameter, in the table's order.
pub fn param_rows() -> Vec<ParamRow> {
    PARAMS
        .iter()
        .map(|f| ParamRow {
            name: f.name,
            unit: f.unit.symbol(),
            min: f.min,
            max: f.max,
            doc: f.doc.trim(),
            default: f.default_value(),
            range: f.range_text(1.0),
            exponent: f.exponent(),
        })
        .collect()
}

/// The camera: `{ target: [x, y, z], yaw, pitch, distance, fovY }` (m, rad).
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
pub struct CameraInfo {
    /// The point it orbits.
    pub target: [f32; 3],
    /// Turn about the vertical (rad).
    pub yaw: f32,
    /// Elevation (rad).
    pub pitch: f32,
    /// From the target (m).
    pub distance: f32,
    /// Vertical field of view (rad).
    pub fov_y: f32,
}

impl Session {
    /// The camera now.
    pub fn camera_info(&self) -> CameraInfo {
        let c = self.view().camera;
        CameraInfo {
            target: c.target.to_array(),
            yaw: c.yaw,
            pitch: c.pitch,
            distance: c.distance,
            fov_y: c.fov_y,
        }
    }

    /// The request for a cut in the loading worker the page names `action`: `load` (a new
    /// model with the cut and settings in force), `cut` (a re-cut into `pieces` with `seed`,
    /// or the model's parts) or `units` (the model declared in `units`).
    ///
    /// # Errors
    /// An unknown action or unit, or a piece count out of range.
    pub fn request_named(
        &self,
        action: &str,
        (pieces, seed, use_parts): (u32, u32, bool),
        units: &str,
    ) -> Result<super::CutRequest, SessionError> {
        match action {
            "load" => Ok(self.request_load()),
            "cut" => self.request_cut(pieces, seed, use_parts),
            "units" => Ok(self.request_units(units_named(units)?)),
            other => Err(SessionError::unknown(
                "cut action",
                other,
                "load, cut or units",
            )),
        }
    }

    /// Switches display option `name` (`front`, `slice`, `arrows`, `cracks`, `ground`,
    /// `flash`).
    ///
    /// # Errors
    /// Another name.
    pub fn set_toggle_named(&mut self, name: &str, on: bool) -> Result<(), SessionError> {
        let toggle = Toggle::parse(name).ok_or_else(|| {
            SessionError::unknown(
                "display option",
                name,
                "front, slice, arrows, cracks, ground or flash",
            )
        })?;
        self.set_toggle(toggle, on);
        Ok(())
    }
}

/// The mode named `name`: `relative` or `absolute`.
///
/// # Errors
/// Another name.
pub fn mode_named(name: &str) -> Result<ScaleMode, SessionError> {
    ScaleMode::parse(name)
        .ok_or_else(|| SessionError::unknown("mode", name, "relative or absolute"))
}

/// The length unit named `name`: `m`, `cm`, `mm` or `in`.
///
/// # Errors
/// Another name.
pub fn units_named(name: &str) -> Result<Units, SessionError> {
    Units::parse(name).ok_or_else(|| SessionError::unknown("units", name, "one of m, cm, mm, in"))
}

/// Which solver a view asks for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SolverChoice {
    /// The GPU where the device has compute shaders (WebGPU), else the CPU.
    #[default]
    Auto,
    /// The CPU always.
    Cpu,
    /// The same as `Auto`: a device without compute shaders runs the CPU's.
    Gpu,
}

impl SolverChoice {
    /// The choice named `name`: `auto`, `cpu` or `gpu`.
    ///
    /// # Errors
    /// Another name.
    pub fn named(name: &str) -> Result<Self, SessionError> {
        match name {
            "auto" => Ok(Self::Auto),
            "cpu" => Ok(Self::Cpu),
            "gpu" => Ok(Self::Gpu),
            other => Err(SessionError::unknown("solver", other, "auto, cpu or gpu")),
        }
    }
}
