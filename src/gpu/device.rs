//! The one way the crate makes a GPU device: the CLI's figures, the compute solver natively,
//! the tests and benchmarks, and the browser view all ask [`open`], with what they need.

/// What a caller needs of a device.
pub struct Wanted<'a> {
    /// The surface the device must present to (the browser's canvas), if any.
    pub surface: Option<&'a wgpu::Surface<'a>>,
    /// Which adapter to prefer.
    pub power: wgpu::PowerPreference,
    /// The limits asked for; `None`: WebGPU's defaults, which hold the compute passes,
    /// except on a GL adapter (WebGL2 has no compute), which gets WebGL2's. Either is raised
    /// to the adapter's texture sizes.
    pub limits: Option<wgpu::Limits>,
    /// The device's label.
    pub label: &'static str,
}

impl Default for Wanted<'_> {
    fn default() -> Self {
        Self {
            surface: None,
            power: wgpu::PowerPreference::HighPerformance,
            limits: None,
            label: "blastfield device",
        }
    }
}

/// A device made by [`open`], with its adapter and what the adapter says of itself.
pub struct Opened {
    /// The adapter the device is on.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's name, back end and type.
    pub info: wgpu::AdapterInfo,
    /// The limits the device was made with.
    pub limits: wgpu::Limits,
}

impl Opened {
    /// "name (back end, type)".
    pub fn name(&self) -> String {
        let i = &self.info;
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }
}

/// Why [`open`] made no device.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DeviceError {
    /// No adapter fits (wgpu's words).
    NoAdapter(String),
    /// The adapter refused a device with the limits asked for (wgpu's words).
    Refused(String),
}

impl std::fmt::Display for DeviceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NoAdapter(e) => write!(f, "no GPU adapter ({e})"),
            Self::Refused(e) => write!(f, "the GPU refused a device: {e}"),
        }
    }
}

impl std::error::Error for DeviceError {}

/// A device from `instance` with what `wanted` asks.
///
/// # Errors
/// No adapter, or a device refused.
pub async fn open(instance: &wgpu::Instance, wanted: Wanted<'_>) -> Result<Opened, DeviceError> {
    let adapter = instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wanted.power,
            force_fallback_adapter: false,
            compatible_surface: wanted.surface,
            apply_limit_buckets: false,
        })
        .await
        .map_err(|e| DeviceError::NoAdapter(e.to_string()))?;
    let info = adapter.get_info();
    let limits = wanted
        .limits
        .unwrap_or_else(|| {
            if info.backend == wgpu::Backend::Gl {
                wgpu::Limits::downlevel_webgl2_defaults()
            } else {
                wgpu::Limits::default()
            }
        })
        .using_resolution(adapter.limits());
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor {
            label: Some(wanted.label),
            required_limits: limits.clone(),
            ..Default::default()
        })
        .await
        .map_err(|e| DeviceError::Refused(e.to_string()))?;
    Ok(Opened {
        adapter,
        device,
        queue,
        info,
        limits,
    })
}
