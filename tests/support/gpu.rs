//! A compute-capable wgpu device for the GPU tests and benchmarks: the machine's own GPU where
//! it has one, lavapipe (Mesa's software Vulkan) otherwise.

/// A device with `limits` (raised to what the adapter offers for textures), its queue, and the
/// adapter's name, type and back end.
pub fn device(limits: wgpu::Limits) -> (wgpu::Device, wgpu::Queue, String) {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::VULKAN | wgpu::Backends::METAL | wgpu::Backends::DX12,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        ..Default::default()
    }))
    .expect(
        "a wgpu adapter with compute (install mesa-vulkan-drivers for lavapipe; `make test` does)",
    );
    let info = adapter.get_info();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("blastfield compute device"),
        required_limits: limits.using_resolution(adapter.limits()),
        ..Default::default()
    }))
    .expect("a device with the limits asked for");
    let name = format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type);
    (device, queue, name)
}
