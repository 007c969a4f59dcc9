//! A canvas made a [`Screen`]: the wgpu instance for the backend asked for, the canvas's
//! surface, and the messages a page shows when that fails.

use wasm_bindgen::JsValue;
use web_sys::HtmlCanvasElement;

use super::{console_error, err, now_ms};
use crate::screen::{Platform, Screen, ScreenError};

/// Opens `canvas` with `backend` (`auto`, `webgpu` or `webgl`).
///
/// # Errors
/// No adapter, no device, or a canvas that cannot be drawn into.
pub async fn open(canvas: HtmlCanvasElement, backend: &str) -> Result<Screen, JsValue> {
    let desc = wgpu::InstanceDescriptor {
        backends: backends(backend)?,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    };
    let instance = wgpu::util::new_instance_with_webgpu_detection(desc).await;
    let size = (canvas.width().max(1), canvas.height().max(1));
    let surface = instance
        .create_surface(wgpu::SurfaceTarget::Canvas(canvas))
        .map_err(|e| {
            err(format!(
                "the canvas cannot be drawn into with {backend}: {e}"
            ))
        })?;
    let platform = Platform {
        now: now_ms,
        spawn: std::rc::Rc::new(wasm_bindgen_futures::spawn_local),
        warn: console_error,
    };
    Screen::open(&instance, surface, size, platform)
        .await
        .map_err(|e| match e {
            ScreenError::NoAdapter(e) => err(format!(
                "no GPU adapter for {backend} ({e}); this browser may lack WebGPU and WebGL2, or have them disabled"
            )),
            e => err(e),
        })
}

/// The wgpu backends a `backend` name asks for.
fn backends(backend: &str) -> Result<wgpu::Backends, JsValue> {
    // The WebGL2 build (`www/pkg`, feature `webgl2`) has no WebGPU back end.
    let webgl_only = cfg!(feature = "webgl2") && !cfg!(feature = "gpu");
    match backend {
        "webgpu" if webgl_only => Err(err(
            "this is the WebGL2 build (www/pkg): WebGPU draws with the WebGPU build \
             (www/pkg-webgpu), which <blast-view> loads wherever WebGPU works",
        )),
        "auto" | "" if webgl_only => Ok(wgpu::Backends::GL),
        "webgpu" => Ok(wgpu::Backends::BROWSER_WEBGPU),
        "webgl" => Ok(wgpu::Backends::GL),
        "auto" | "" => Ok(wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL),
        other => Err(err(format!(
            "unknown backend `{other}`: use auto, webgpu or webgl"
        ))),
    }
}
