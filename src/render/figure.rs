//! The paper's Fig. 3 for any scene: the blast drawn offscreen at a few moments from the
//! view a user starts with, side by side in one picture (`blastfield figure`).

use super::{sample_count_for, Offscreen, Renderer, View, OFFSCREEN_FORMAT};
use crate::gpu::device::{DeviceError, Wanted};
use crate::scene::Scene;
use crate::sim::smoke::Smoke;

/// An RGBA8 picture, rows top first.
pub struct Picture {
    /// Width (pixels).
    pub width: u32,
    /// Height (pixels).
    pub height: u32,
    /// Tightly packed RGBA8.
    pub rgba: Vec<u8>,
}

impl Picture {
    /// Writes the picture as an RGBA PNG.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_png(&self, path: &str) -> Result<(), String> {
        let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), self.width, self.height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| e.to_string())?;
        w.write_image_data(&self.rgba).map_err(|e| e.to_string())
    }
}

/// A device without a window (lavapipe or llvmpipe when there is no GPU).
///
/// # Errors
/// No adapter or no device.
pub async fn headless_device() -> Result<(wgpu::Adapter, wgpu::Device, wgpu::Queue), String> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::VULKAN | wgpu::Backends::GL | wgpu::Backends::METAL,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let wanted = Wanted {
        power: wgpu::PowerPreference::default(),
        limits: Some(wgpu::Limits::downlevel_webgl2_defaults()),
        label: "blastfield figure device",
        ..Wanted::default()
    };
    match crate::gpu::device::open(&instance, wanted).await {
        Ok(o) => Ok((o.adapter, o.device, o.queue)),
        Err(DeviceError::NoAdapter(e)) => Err(format!(
            "no GPU adapter ({e}); on Linux install mesa-vulkan-drivers"
        )),
        Err(e) => Err(e.to_string()),
    }
}

/// Where a figure is seen from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FigureView {
    /// The view the page starts with, following the debris as the page does.
    #[default]
    Start,
    /// Level with the model's mid-height, looking across the floor (the arcs in profile),
    /// as far back as the start view and following the debris alike.
    Side,
}

impl FigureView {
    /// `start` or `side`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "start" => Some(Self::Start),
            "side" => Some(Self::Side),
            _ => None,
        }
    }
}

/// Runs `scene`'s blast from the start and draws it at each of `times` (simulated seconds)
/// into `panel_width × panel_height` panels, left to right, 2 px apart, seen from `from`.
///
/// # Errors
/// No device, or a failed read-back.
pub async fn figure(
    scene: &mut Scene,
    times: &[f32],
    (panel_width, panel_height): (u32, u32),
    from: FigureView,
) -> Result<Picture, String> {
    let (adapter, device, queue) = headless_device().await?;
    let samples = sample_count_for(&adapter, OFFSCREEN_FORMAT);
    let mut renderer = Renderer::new(&device, &queue, OFFSCREEN_FORMAT, samples);
    renderer.set_model(&scene.fractured, &[]);
    let target = Offscreen::new(&device, panel_width, panel_height);
    let mut view = View::start(scene, panel_width as f32 / panel_height.max(1) as f32);
    if from == FigureView::Side {
        let b = scene.bounds;
        view.camera.target.y = 0.5 * (b.min.y + b.max.y);
        view.camera.pitch = 0.0;
    }
    let start = view.camera;
    const GAP: u32 = 2;
    let n = times.len() as u32;
    let width = n * panel_width + n.saturating_sub(1) * GAP;
    let mut rgba = vec![255u8; (width * panel_height * 4) as usize];
    scene.sim.reset();
    // The smoke and dust step beside the simulation, one step at a time.
    let mut smoke = Smoke::new(&scene.sim);
    for (k, &t) in times.iter().enumerate() {
        let steps = crate::sim::steps_to_reach(t, scene.sim.params().tau);
        while scene.sim.steps() < steps {
            scene.sim.step();
            smoke.step(&scene.sim);
        }
        view.camera = start.following(scene.sim.spread());
        renderer.update(&scene.sim, view.show_slice);
        renderer.update_particles(&{
            let mut rows = Vec::new();
            smoke.rows(&mut rows);
            rows
        });
        renderer.render(&target.view, panel_width, panel_height, &scene.sim, &view);
        let panel = target.read_rgba(&device, &queue).await?;
        let x0 = k as u32 * (panel_width + GAP);
        for y in 0..panel_height {
            let src = (y * panel_width * 4) as usize;
            let dst = ((y * width + x0) * 4) as usize;
            let len = (panel_width * 4) as usize;
            rgba[dst..dst + len].copy_from_slice(&panel[src..src + len]);
        }
    }
    Ok(Picture {
        width,
        height: panel_height,
        rgba,
    })
}
