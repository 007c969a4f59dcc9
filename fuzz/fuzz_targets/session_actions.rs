//! Any bytes as a script of user actions on a session (`blastfield::session::actions`): no
//! panic, every state finite. `make fuzz` runs it. Each input runs on a copy of one of two
//! start sessions (the teapot cut, or shown whole: `actions::start_of`), built once per
//! process.
#![no_main]

use blastfield::session::{actions, monotonic_ms, Session};
use libfuzzer_sys::fuzz_target;

thread_local! {
    static STARTS: [Session; 2] = actions::script_sessions(monotonic_ms).expect("the start sessions");
}

fuzz_target!(|data: &[u8]| {
    if let Err(e) = STARTS.with(|s| actions::run_script_on(&s[actions::start_of(data)], data)) {
        panic!("{e}");
    }
});
