//! Any byte string must give a model or an error from the glTF loader, never a panic.
//!
//! Run: `cargo +nightly fuzz run load_gltf` (seed corpus: `fuzz/corpus/load_gltf`).

#![no_main]

use blastfield::model::{load_gltf, NoResources};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(model) = load_gltf(data, &NoResources) {
        model.mesh.assert_valid();
    }
});
