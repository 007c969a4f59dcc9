//! Any bytes as a script of user actions on a session (`blastfield::session::actions`): no
//! panic, every state finite. `make fuzz` runs it.
#![no_main]

use blastfield::session::{actions, monotonic_ms};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = actions::run_script(data, monotonic_ms) {
        panic!("{e}");
    }
});
