//! Why a mesh could not be fractured.

use std::fmt;

use super::{MAX_PIECES, MAX_PIECES_PER_TRIANGLE};

/// Why a mesh could not be fractured.
#[derive(Clone, Debug, PartialEq)]
pub enum FractureError {
    /// The mesh has no triangles.
    EmptyMesh,
    /// Every triangle is degenerate (zero area).
    NoArea,
    /// A vertex position is NaN or infinite.
    NonFinitePosition { vertex: usize },
    /// `pieces` is 0 or above the limit for this mesh.
    Pieces { requested: u32, max: u32 },
    /// `thickness` is negative, NaN or infinite.
    Thickness(f32),
    /// The focus point or strength is not finite, or the strength is negative.
    Focus,
    /// `min_island` is negative, NaN or infinite.
    MinIsland(f32),
}

impl fmt::Display for FractureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::EmptyMesh => write!(f, "the mesh has no triangles to fracture"),
            Self::NoArea => write!(f, "every triangle of the mesh has zero area"),
            Self::NonFinitePosition { vertex } => {
                write!(f, "vertex {vertex} has a NaN or infinite position")
            }
            Self::Pieces { requested, max } => write!(
                f,
                "cannot cut into {requested} pieces: choose 1 to {max} for this mesh \
                 (at most {MAX_PIECES}, and {MAX_PIECES_PER_TRIANGLE} per triangle)"
            ),
            Self::Thickness(t) => {
                write!(
                    f,
                    "shell thickness must be a finite number ≥ 0 (metres), got {t}"
                )
            }
            Self::MinIsland(v) => {
                write!(
                    f,
                    "min_island must be a finite fraction ≥ 0 of the mean cell area, got {v}"
                )
            }
            Self::Focus => write!(
                f,
                "the blast focus needs a finite point and a finite density strength ≥ 0"
            ),
        }
    }
}
