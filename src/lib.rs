//! # blastfield
//!
//! Real-time explosion fragmentation after Chen & Xiong, "Simulation of Explosion
//! Fragmentation Effect Based on Flow Field": the air speed behind a spherical blast front is
//! a scalar field obeying a diffusion equation, advanced with the Douglas ADI scheme; its
//! speed and gradient push rigid fragments, which tumble by a torque rule.
//!
//! - [`math`]: square roots, `max` and `min` with the same bits natively and in wasm.
//! - [`sim`]: the flow field, the wave front, fragment motion and the per-step loop.
//! - [`model`]: meshes, glTF import, the built-in Utah teapot.
//! - [`fracture`]: cutting a mesh into fragments.
//! - [`bake`]: a blast baked into an animated glTF (`.glb`) for other tools.
//! - [`scene`]: mesh → fragments → simulation, with parameters scaled to the model.
//! - [`report`]: what a viewer sees of a blast, as numbers (displacement, rotation, in view).
//! - [`camera`]: the orbit camera and the start view that frames the debris.
//! - [`view`]: the camera and display options a renderer draws with.
//! - [`session`]: one blast view's state and every user action on it, without GPU or web.
//! - `gpu` (feature `gpu`, or `webgl2`): the foundation `render` and `compute` share:
//!   devices, shaders, the transforms' layout, read-backs.
//! - `render` (feature `gpu`, or `webgl2`): the wgpu renderer, offscreen pictures.
//! - `compute` (feature `gpu`, or `webgl2`): the simulation's steps in compute shaders, checked against
//!   [`sim`].
//! - `screen` (feature `gpu`, or `webgl2`): a session drawn on a wgpu surface a frame at a
//!   time, and the view that holds both.
//! - [`workload`]: the benchmarks' workloads (the native benches and the page's).
//! - `web` (feature `web`, or `webgl2`; wasm32 only): the browser handle, marshalling only.

// `cfg(draw)` and `cfg(browser)` (set by build.rs) are what `gpu`, `web` and `webgl2` share.
pub mod bake;
pub mod camera;
#[cfg(draw)]
pub mod compute;
pub mod fracture;
#[cfg(draw)]
pub mod gpu;
pub mod math;
pub mod model;
#[cfg(draw)]
pub mod render;
pub mod report;
pub mod scene;
#[cfg(draw)]
pub mod screen;
pub mod session;
pub mod sim;
pub mod view;
#[cfg(all(target_arch = "wasm32", any(browser, feature = "worker")))]
pub mod web;
pub mod workload;

/// The examples of `docs/library.md`, compiled and run as doctests so that they stay true.
#[cfg(doctest)]
#[doc = include_str!("../docs/library.md")]
pub struct LibraryExamples;
