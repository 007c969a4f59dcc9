//! A compute-capable wgpu device for the GPU tests and benchmarks: the machine's own GPU where
//! it has one, lavapipe (Mesa's software Vulkan) otherwise.

/// A device with `limits`, its queue, and the adapter's name, back end and type
/// ([`blastfield::compute::native_device`]).
pub fn device(limits: wgpu::Limits) -> (wgpu::Device, wgpu::Queue, String) {
    blastfield::compute::native_device(limits)
        .unwrap_or_else(|e| panic!("{e} (`make test` installs mesa-vulkan-drivers)"))
}
