//! The GPU foundation under the renderer ([`crate::render`]) and the compute solver
//! ([`crate::compute`]), which sit beside each other on it and never import each other:
//!
//! - [`shader`]: the crate's shaders (`shaders/*.wgsl`) as wgpu modules (WGSL, or the naga IR
//!   build.rs made for the WebGL2 build), and naga readers for the layout tests;
//! - [`transforms`]: the fragments' transforms as both sides hold them ([`FragmentRaw`] rows);
//! - [`readback`]: buffers read back to the CPU;
//! - [`device`]: the one way a device is made (the CLI, tests, benchmarks, figures, the web).

pub mod device;
pub mod readback;
pub mod shader;
pub mod transforms;

pub use transforms::FragmentRaw;
