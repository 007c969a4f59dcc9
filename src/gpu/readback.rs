//! Reading GPU buffers back to the CPU, natively (a blocking poll) and in the browser (the
//! map callback fires from the event loop on WebGPU, from `poll` on WebGL2).

use std::future::Future;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll, Waker};

/// Copies `source` (a buffer with `COPY_SRC`) into a mapped buffer and returns its bytes.
///
/// # Errors
/// When mapping the read-back buffer fails (device lost).
pub async fn read_buffer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    source: &wgpu::Buffer,
) -> Result<Vec<u8>, String> {
    let size = source.size();
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("blastfield buffer read-back"),
        size,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(source, 0, &buffer, 0, size);
    queue.submit(Some(encoder.finish()));
    map_read(device, &buffer).await
}

/// Maps `buffer` (`MAP_READ`, its copy already submitted) once the GPU is done with it, and
/// returns its bytes, unmapping it.
pub async fn map_read(device: &wgpu::Device, buffer: &wgpu::Buffer) -> Result<Vec<u8>, String> {
    let done = OneShot::default();
    let signal = done.clone();
    buffer.map_async(wgpu::MapMode::Read, .., move |r| {
        signal.set(r.map_err(|e| e.to_string()))
    });
    wait(device, &done).await?;
    let bytes = buffer
        .slice(..)
        .get_mapped_range()
        .map_err(|e| e.to_string())?
        .to_vec();
    buffer.unmap();
    Ok(bytes)
}

/// The result slot and the waker of a [`OneShot`].
type Slot = (Option<Result<(), String>>, Option<Waker>);

/// Waits for the map callback. Natively the callback runs inside a blocking poll. In the
/// browser, WebGPU fires it from the event loop, while WebGL2 (wgpu-core) fires it from
/// `poll`, which must not block there: poll, then yield to the event loop, until done.
async fn wait(device: &wgpu::Device, done: &OneShot) -> Result<(), String> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| format!("waiting for the GPU failed: {e}"))?;
        done.clone().await
    }
    #[cfg(target_arch = "wasm32")]
    {
        // WebGPU: the browser's own callback wakes the future, so nothing is polled (a 1 ms
        // poll loop was 200 timer tasks a second on the page's thread while the GPU solver ran).
        if device.adapter_info().backend == wgpu::Backend::BrowserWebGpu {
            return done.clone().await;
        }
        for _ in 0..20_000 {
            let _ = device.poll(wgpu::PollType::Poll);
            if let Some(r) = done.take() {
                return r;
            }
            sleep_ms(1).await;
        }
        Err("the GPU did not finish the read-back within 20 s".into())
    }
}

#[cfg(target_arch = "wasm32")]
async fn sleep_ms(ms: i32) {
    let promise = js_sys::Promise::new(&mut |resolve, _| {
        if let Some(w) = web_sys::window() {
            let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, ms);
        }
    });
    let _ = wasm_bindgen_futures::JsFuture::from(promise).await;
}

/// A minimal one-shot future fulfilled by the buffer-map callback.
#[derive(Clone, Default)]
struct OneShot(Arc<Mutex<Slot>>);

impl OneShot {
    #[cfg(target_arch = "wasm32")]
    fn take(&self) -> Option<Result<(), String>> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).0.take()
    }

    fn set(&self, value: Result<(), String>) {
        let mut g = self.0.lock().unwrap_or_else(|e| e.into_inner());
        g.0 = Some(value);
        if let Some(w) = g.1.take() {
            w.wake();
        }
    }
}

impl Future for OneShot {
    type Output = Result<(), String>;
    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Self::Output> {
        let mut g = self.0.lock().unwrap_or_else(|e| e.into_inner());
        match g.0.take() {
            Some(v) => Poll::Ready(v),
            None => {
                g.1 = Some(cx.waker().clone());
                Poll::Pending
            }
        }
    }
}
