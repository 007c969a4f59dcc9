//! The simulation core: flow field, wave front, fragments (METHOD §2–§4).
//!
//! Depends on glam only: no GPU, no web.

pub mod shape;

pub use shape::{FragmentShape, ShapeProps};
