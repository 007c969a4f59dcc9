//! The simulation core: flow field, wave front, fragments (docs/method.md §2–§4).
//!
//! ```text
//!   params ──validate──▶ Simulation::new ──▶ per blast: Grid + Field (Douglas ADI) + Front
//!                                       └──▶ Fragments (from FragmentShape: centre, normal, mass)
//!   Simulation::step:  front → wake + tumble → Douglas x/y/z → gradient → move fragments
//!                      (motion.rs: the law per fragment; checkpoint.rs: the state kept)
//!   effects.rs: the flash and fireball seen at a time, from the same parameters
//!   particles.rs: smoke and dust carried by the air at v(r) r̂ (the law)
//!   smoke.rs: where they come from, stepped after each step (Smoke::step), and their rows
//! ```
//!
//! Depends on glam only: no GPU, no web. The same code runs natively and in wasm.

pub mod checkpoint;
pub mod clock;
pub mod effects;
pub mod error;
pub mod field;
pub mod fragment;
pub mod front;
pub mod grid;
mod lanes;
pub mod look;
pub mod lowest;
pub mod motion;
pub mod params;
pub mod particles;
mod plane;
pub mod scale;
pub mod shape;
pub mod simulation;
pub mod smoke;
pub mod support;
mod sweep;
pub mod tridiag;

pub use checkpoint::Checkpoint;
pub use clock::{step_end, step_time, steps_to_reach};
pub use error::SimError;
pub use field::Field;
pub use fragment::{FragmentState, Fragments, Tumble};
pub use front::Front;
pub use grid::Grid;
pub use look::Look;
pub use motion::{Contact, DRAG_STEP, MAX_SPEED, MAX_SUBSTEPS};
pub use params::{
    param, param_name, BlastParams, FrontLaw, Kind, ParamError, ParamInfo, PushLaw, Unit, PARAMS,
};
pub use scale::{ModelScale, ScaleMode, Units, REFERENCE_SIZE};
pub use shape::{Bodies, FragmentShape, ShapeProps};
pub use simulation::{BlastSpec, Simulation, Wake, LAUNCH_AFTER};
pub use tridiag::ThomasFactors;

/// Uniform values in [0, 1) from a xorshift generator (24 bits each), for the unit tests'
/// random grids.
#[cfg(test)]
pub(crate) fn uniform(seed: u64) -> impl FnMut() -> f32 {
    let mut u = crate::math::Uniform::new(seed);
    move || u.next_f32()
}
