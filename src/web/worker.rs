//! The loading worker's side (the core build: no wgpu, no canvas): a model is parsed, decoded
//! and cut here, off the page's thread, and handed back packed for
//! [`crate::session::Session::install_cut`] in the page's instance. The worker keeps the last
//! model it made for each view (a `slot`, [`Cutter`]), so a re-cut needs no model sent over. Bakes are
//! made here too, from the scene a view packs ([`worker_bake`]).

use std::cell::RefCell;
use std::collections::HashMap;

use wasm_bindgen::prelude::*;

use super::{err, now_ms, packed_from_js, packed_to_js};
use crate::bake::BakeOptions;
use crate::session::{run_bake, BakeRequest, Cutter, Job, StepServer};

thread_local! {
    /// The last model made or received for each view.
    static CUTTER: RefCell<Cutter> = RefCell::new(Cutter::default());
}

/// Whether the worker holds a model for `slot` (a re-cut sent without one needs it).
#[wasm_bindgen]
pub fn worker_has_model(slot: u32) -> bool {
    CUTTER.with(|c| c.borrow().has_model(slot))
}

/// Forgets the model of `slot` (its view is gone).
#[wasm_bindgen]
pub fn worker_forget(slot: u32) {
    CUTTER.with(|c| c.borrow_mut().forget(slot));
}

/// Carries out a cut request for view `slot`. `kind`: `"gltf"` (the file `name`, `bytes`,
/// with the other files as `names` / `files`), `"teapot"`, or `"recut"` (the model in `model`,
/// packed by the page, or else the one this worker made last for `slot`). `request` is the
/// packed [`crate::session::CutRequest`]; `progress` hears the fraction done (0 to 1) now and then. Returns the
/// packed [`crate::session::CutResult`].
///
/// # Errors
/// A malformed request, an unknown `kind`, a re-cut with no model, a file the loader rejects,
/// or a model that cannot be cut with these settings: each as a readable message.
#[allow(clippy::too_many_arguments)]
#[wasm_bindgen]
pub fn worker_cut(
    slot: u32,
    kind: &str,
    request: &js_sys::Array,
    model: Option<js_sys::Array>,
    name: String,
    bytes: &[u8],
    names: Vec<String>,
    files: js_sys::Array,
    progress: &js_sys::Function,
) -> Result<js_sys::Array, JsValue> {
    let parts: Vec<&js_sys::Array> = std::iter::once(request).chain(model.as_ref()).collect();
    let packed = packed_from_js(&parts)?;
    let resources = resource_map(names, &files);
    let job = Job::named(kind, &name, bytes, &resources).map_err(err)?;
    let mut tell = |f: f32| {
        let _ = progress.call1(&JsValue::NULL, &JsValue::from_f64(f64::from(f)));
    };
    let result = CUTTER.with(|c| c.borrow_mut().cut(slot, packed, job, now_ms, &mut tell));
    Ok(packed_to_js(result.map_err(err)?))
}

/// Bakes the scene a view packed ([`crate::web::BlastView::bake_request`]) into an animated
/// `.glb` (`seconds` long, `fps` samples per second), as the view's session would have baked
/// it: the same bytes.
///
/// # Errors
/// A malformed request, options out of range, or a scene that cannot be simulated.
#[wasm_bindgen]
pub fn worker_bake(request: &js_sys::Array, seconds: f32, fps: f32) -> Result<Vec<u8>, JsValue> {
    let request = BakeRequest::unpack(packed_from_js(&[request])?).map_err(err)?;
    let opts = BakeOptions {
        seconds,
        fps,
        ..Default::default()
    };
    let (bytes, _) = run_bake(request, &opts).map_err(err)?;
    Ok(bytes)
}

/// The step worker's copy of one view's blast (`www/step-worker.js`, a dedicated worker per
/// view on the core build): it answers the view's requests
/// ([`crate::web::BlastView::worker_messages`]) with the fragments' state after the steps
/// asked for, so that the page's thread runs no simulation step.
#[wasm_bindgen]
pub struct StepWorker(StepServer);

#[wasm_bindgen]
impl StepWorker {
    /// A worker with no blast yet.
    #[wasm_bindgen(constructor)]
    #[allow(clippy::new_without_default)]
    pub fn new() -> StepWorker {
        StepWorker(StepServer::new())
    }

    /// Carries out one request; a step request returns the reply to post back (its buffers
    /// transferred), a new copy returns `undefined`.
    ///
    /// # Errors
    /// A malformed request, or a blast that cannot be simulated: the page then takes the
    /// blast back.
    pub fn handle(&mut self, message: &js_sys::Array) -> Result<Option<js_sys::Array>, JsValue> {
        let packed = packed_from_js(&[message])?;
        let reply = self.0.handle(packed, now_ms).map_err(err)?;
        Ok(reply.map(packed_to_js))
    }
}

/// The files a `.gltf` (given as its bytes) refers to and the loader will ask for, as
/// [`crate::model::external_uris`] lists them: percent-decoded, relative to the `.gltf`'s
/// folder, `data:` and absolute URIs left out. The widget fetches these (it asks the loading
/// worker for the list); the command line reads the same list from disk.
///
/// # Errors
/// Bytes that are not glTF, with the loader's message.
#[wasm_bindgen]
pub fn gltf_external_uris(bytes: &[u8]) -> Result<Vec<String>, JsValue> {
    crate::model::external_uris(bytes).map_err(err)
}

/// The bytes of each buffer of a `.glb` or `.gltf` (given as its bytes, with the other files
/// as `names` / `files`, as for loading it), found as the loader finds them: an array with a
/// `Uint8Array` per buffer, `undefined` where a buffer cannot be had. The Draco decoder
/// (draco.js, in the loading worker) reads the compressed data through this, so that it finds
/// files exactly as the loader does, whatever extensions the file requires.
///
/// # Errors
/// Bytes that are not glTF, with the loader's message.
#[wasm_bindgen]
pub fn gltf_buffers(
    bytes: &[u8],
    names: Vec<String>,
    files: js_sys::Array,
) -> Result<js_sys::Array, JsValue> {
    let resources = resource_map(names, &files);
    let buffers = crate::model::buffer_contents(bytes, &resources).map_err(err)?;
    Ok(buffers
        .into_iter()
        .map(|b| {
            b.map_or(JsValue::UNDEFINED, |b| {
                js_sys::Uint8Array::from(&b[..]).into()
            })
        })
        .collect())
}

/// The files the page supplies with a `.gltf`, by name.
fn resource_map(names: Vec<String>, files: &js_sys::Array) -> HashMap<String, Vec<u8>> {
    names
        .into_iter()
        .zip(files.iter())
        .map(|(n, f)| (n, js_sys::Uint8Array::new(&f).to_vec()))
        .collect()
}
