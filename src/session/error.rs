//! What can go wrong in a session, each with a message a user can read.

use std::fmt;

use super::{wire, MAX_FILE_BYTES, MAX_TIME_SCALE};
use crate::bake::BakeError;
use crate::fracture::FractureError;
use crate::model::LoadError;
use crate::scene::SceneError;
use crate::sim::ParamError;

/// Why an action was refused. `Display` gives a message for the user.
#[derive(Clone, Debug, PartialEq)]
pub enum SessionError {
    /// A file above [`MAX_FILE_BYTES`].
    FileTooLarge {
        /// The file's name.
        name: String,
        /// Its size.
        bytes: usize,
    },
    /// The loader rejected a file.
    Load {
        /// The file's name.
        name: String,
        /// Why.
        error: LoadError,
    },
    /// The model could not be cut or simulated.
    Scene {
        /// The model's name.
        name: String,
        /// Why.
        error: SceneError,
    },
    /// The cut settings are out of range.
    Cut(FractureError),
    /// A parameter value out of range, or an unknown parameter.
    Param(ParamError),
    /// The blast point is not three finite numbers.
    BlastPoint,
    /// A playback rate outside (0, [`MAX_TIME_SCALE`]].
    TimeScale(f32),
    /// The bake options are out of range.
    Bake(BakeError),
    /// A cut made elsewhere came back damaged.
    Malformed(wire::WireError),
    /// A state read back from the GPU that does not fit the session's simulation.
    Checkpoint {
        /// Why.
        message: String,
    },
    /// A name that is not one of the choices (a mode, a unit, a display option).
    Unknown {
        /// What was named.
        what: &'static str,
        /// The name given.
        given: String,
        /// The choices, in words.
        choices: &'static str,
    },
}

impl fmt::Display for SessionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::FileTooLarge { name, bytes } => write!(
                f,
                "{name} is {} MB; the page accepts files up to {} MB",
                bytes >> 20,
                MAX_FILE_BYTES >> 20
            ),
            Self::Load { name, error } => write!(f, "{name}: {error}"),
            Self::Scene { name, error } => write!(f, "{name}: {error}"),
            Self::Cut(e) => e.fmt(f),
            Self::Param(e) => e.fmt(f),
            Self::BlastPoint => f.write_str("the blast point must be three finite numbers"),
            Self::TimeScale(s) => write!(f, "time scale {s} must be in (0, {MAX_TIME_SCALE}]"),
            Self::Bake(e) => e.fmt(f),
            Self::Malformed(e) => e.fmt(f),
            Self::Checkpoint { message } => write!(
                f,
                "the state handed back by the GPU or the step worker: {message}"
            ),
            Self::Unknown {
                what,
                given,
                choices,
            } => write!(f, "{what} `{given}`: use {choices}"),
        }
    }
}

impl std::error::Error for SessionError {}

impl SessionError {
    /// `given` is not one of the `choices` for `what`.
    pub fn unknown(what: &'static str, given: &str, choices: &'static str) -> Self {
        Self::Unknown {
            what,
            given: given.to_owned(),
            choices,
        }
    }
}
