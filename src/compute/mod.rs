//! The simulation on the GPU (WebGPU compute, through wgpu): the paper's closing step, "solving
//! the speed model is naturally parallel ... implementing the method on the GPU". The CPU core
//! in [`crate::sim`] stays the reference; what runs here is checked against it
//! (`tests/compute.rs`).
//!
//! - [`GpuField`]: one blast's speed field advanced by the Douglas ADI step in compute shaders
//!   (`shaders/douglas.wgsl`: the right-hand side, the x-, y- and z-line Thomas solves with
//!   the update, the gradient), starting from a [`crate::sim::Field`]'s state and factors.
//! - [`GpuSimulation`]: a whole [`crate::sim::Simulation`] step: the wake-up, every blast's
//!   [`GpuField`], and the fragments' motion (`shaders/fragments.wgsl`: trilinear sampling,
//!   push, exact drag with sub-steps, gravity, tumbling, ground contact), the transforms
//!   written in the renderer's layout.

mod field;
mod simulation;

pub use field::{GpuField, DOUGLAS_WGSL};
pub use simulation::{GpuSimulation, FRAGMENTS_WGSL, MAX_GPU_BLASTS};
