//! Why a simulation could not be built.

use std::fmt;

use super::params::ParamError;
#[cfg(doc)]
use super::shape::Bodies;

/// Why a simulation could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// A parameter is out of range.
    Param(ParamError),
    /// No blast was given.
    NoBlast,
    /// A blast point or delay is NaN/infinite, or the delay is negative.
    BadBlast {
        /// Index of the blast.
        index: usize,
    },
    /// A fragment has a non-finite vertex (or centre, normal or area, or a negative area).
    BadFragment {
        /// Index of the fragment.
        index: usize,
    },
    /// The fragments' arrays do not fit together ([`Bodies::first_bad`]).
    BadBodies {
        /// What does not fit.
        message: &'static str,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Param(e) => e.fmt(f),
            SimError::NoBlast => write!(f, "a simulation needs at least one blast point"),
            SimError::BadBlast { index } => write!(
                f,
                "blast {index}: the point must be finite and the delay finite and ≥ 0"
            ),
            SimError::BadFragment { index } => {
                write!(
                    f,
                    "fragment {index} has a NaN or infinite vertex, centre or area"
                )
            }
            SimError::BadBodies { message } => write!(f, "the fragments are malformed: {message}"),
        }
    }
}

impl std::error::Error for SimError {}

impl From<ParamError> for SimError {
    fn from(e: ParamError) -> Self {
        SimError::Param(e)
    }
}
