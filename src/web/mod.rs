//! What JavaScript calls, in two kinds of build from one source:
//!
//! - the view builds (feature `web`: WebGPU, with WebGL2 too where `webgl` is on; or `webgl2`:
//!   WebGL2 alone): one `#[wasm_bindgen]` type, [`BlastView`], that holds a
//!   [`crate::session::Session`] (everything the user does) and a GPU side (the canvas's
//!   surface and renderer), and only translates between JavaScript and them;
//! - the core build (feature `worker`, no wgpu): the loading worker's [`worker_cut`], which
//!   parses, decodes and cuts a model off the page's thread and hands it back packed, and
//!   [`worker_bake`]. It holds the loader and the baker, which the view builds leave out (half
//!   their size); where no worker can run, the page runs this build on its own thread.
//!
//! Plain scalars, typed arrays and plain objects cross the boundary; every fallible call
//! returns `Result<_, JsValue>` whose error is a message a user can read.

#[cfg(all(feature = "bench-exports", browser))]
pub mod bench;
#[cfg(browser)]
mod gpu;
#[cfg(browser)]
#[cfg(browser)]
mod view;
#[cfg(feature = "worker")]
mod worker;

use std::sync::Mutex;

use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

use crate::session::wire::Packed;

#[cfg(browser)]
pub use view::{parameter_table, unit_names, BlastView, CutStage, GpuContext};
#[cfg(feature = "worker")]
pub use worker::{
    gltf_buffers, gltf_external_uris, worker_bake, worker_cut, worker_forget, worker_has_model,
    StepWorker,
};

#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_namespace = console, js_name = error)]
    fn console_error(message: &str);
    /// `performance.now()`: a page and a worker both have it.
    #[wasm_bindgen(js_namespace = performance, js_name = now)]
    fn performance_now() -> f64;
}

/// Milliseconds from the page's (or the worker's) time origin.
fn now_ms() -> f64 {
    performance_now()
}

/// Installs the panic hook so that a panic, if one ever happens, reaches the console and the
/// page (through [`last_panic`]) instead of an opaque `unreachable`.
#[wasm_bindgen(start)]
pub fn start() {
    std::panic::set_hook(Box::new(|info| {
        let msg = info.to_string();
        *PANIC.lock().unwrap_or_else(|e| e.into_inner()) = Some(msg.clone());
        console_error(&format!("blastfield panicked: {msg}"));
    }));
}

static PANIC: Mutex<Option<String>> = Mutex::new(None);

/// The message of the last panic, if any.
#[wasm_bindgen]
pub fn last_panic() -> Option<String> {
    PANIC.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

/// Panics with `message`: the page's and the widget's recovery from a panic is tested with
/// it (a panic poisons the module instance; they start a fresh one and rebuild their views).
#[wasm_bindgen]
pub fn self_test_panic(message: String) {
    panic!("{message}");
}

/// A plain JavaScript object (or array) of `value`'s fields.
#[cfg(browser)]
fn to_js<T: serde::Serialize>(value: &T) -> JsValue {
    serde_json::to_string(value)
        .ok()
        .and_then(|text| js_sys::JSON::parse(&text).ok())
        .unwrap_or(JsValue::NULL)
}

/// A JavaScript `Error` with `msg`.
fn err(msg: impl std::fmt::Display) -> JsValue {
    js_sys::Error::new(&msg.to_string()).into()
}

/// A [`Packed`] as JavaScript holds it between the page and the worker: an array whose first
/// element is the `meta` bytes (`Uint8Array`) and whose others are the sections
/// (`Uint32Array`s), each with its own buffer, so that `postMessage` can transfer them.
fn packed_to_js(packed: Packed) -> js_sys::Array {
    let mut parts = PackedParts::new(packed);
    let out = js_sys::Array::new_with_length(parts.remaining());
    for i in 0..out.length() {
        out.set(i, parts.next());
    }
    out
}

/// A [`Packed`] copied into JavaScript a part at a time, in the order and form of
/// [`packed_to_js`]'s array: the caller can yield to the page between parts, so a cut of tens
/// of megabytes is not one long task. Each part's memory here is freed as it is handed over.
#[wasm_bindgen]
pub struct PackedParts {
    meta: Option<Vec<u8>>,
    sections: std::vec::IntoIter<Vec<u32>>,
}

impl PackedParts {
    fn new(packed: Packed) -> Self {
        Self {
            meta: Some(packed.meta),
            sections: packed.sections.into_iter(),
        }
    }
}

#[wasm_bindgen]
impl PackedParts {
    /// The parts still to come.
    pub fn remaining(&self) -> u32 {
        (usize::from(self.meta.is_some()) + self.sections.len()) as u32
    }

    /// The next part: the `meta` bytes (`Uint8Array`) first, then each section
    /// (`Uint32Array`); `undefined` after the last.
    #[allow(clippy::should_implement_trait)] // JavaScript's name; wasm-bindgen exports no traits
    pub fn next(&mut self) -> JsValue {
        if let Some(meta) = self.meta.take() {
            return js_sys::Uint8Array::from(&meta[..]).into();
        }
        self.sections.next().map_or(JsValue::UNDEFINED, |s| {
            js_sys::Uint32Array::from(&s[..]).into()
        })
    }
}

/// Reads what [`packed_to_js`] made (after a trip through `postMessage`), and appends `more`
/// (a second packed part written after the first, such as the model of a re-cut).
///
/// # Errors
/// Anything else than a `Uint8Array` followed by `Uint32Array`s.
fn packed_from_js(parts: &[&js_sys::Array]) -> Result<Packed, JsValue> {
    let malformed = || err("the prepared model is malformed (not the typed arrays it was sent as)");
    let mut packed = Packed::default();
    for part in parts {
        let meta = part
            .get(0)
            .dyn_into::<js_sys::Uint8Array>()
            .map_err(|_| malformed())?;
        packed.meta.extend(meta.to_vec());
        for i in 1..part.length() {
            let s = part
                .get(i)
                .dyn_into::<js_sys::Uint32Array>()
                .map_err(|_| malformed())?;
            packed.sections.push(s.to_vec());
        }
    }
    Ok(packed)
}
