//! A compute-capable wgpu device for the GPU tests and benchmarks: the machine's own GPU where
//! it has one, lavapipe (Mesa's software Vulkan) otherwise.
//!
//! A GPU test never passes for want of a device: without one it fails, saying what to
//! install. Only a run that says so, with `BLASTFIELD_NO_GPU=1`, skips the GPU tests, and
//! each says it was skipped.

#![allow(dead_code)] // each test crate uses part of this

/// Whether the GPU tests are skipped in this run (`BLASTFIELD_NO_GPU=1`); says so for `test`.
pub fn skipped(test: &str) -> bool {
    let skip = std::env::var("BLASTFIELD_NO_GPU").is_ok_and(|v| v == "1");
    if skip {
        // Past the test harness's capture, which hides what a passing test prints.
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), "{test}: skipped (BLASTFIELD_NO_GPU=1)");
    }
    skip
}

/// A device with `limits`, its queue, and the adapter's name, back end and type
/// ([`blastfield::compute::native_device`]); `None` when [`skipped`].
///
/// # Panics
/// No device, unless the GPU tests are skipped.
#[cfg(not(target_arch = "wasm32"))]
pub fn device(limits: wgpu::Limits) -> Option<(wgpu::Device, wgpu::Queue, String)> {
    if skipped(std::thread::current().name().unwrap_or("a GPU test")) {
        return None;
    }
    Some(
        blastfield::compute::native_device(limits)
            .unwrap_or_else(|e| panic!("{e} (`make test` installs mesa-vulkan-drivers)")),
    )
}
