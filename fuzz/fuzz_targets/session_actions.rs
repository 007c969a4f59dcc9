//! Any bytes as a script of user actions on a session (`blastfield::session::actions`): no
//! panic, every state finite. `make fuzz` runs it. Each input runs on a copy of one start
//! session, built once per process.
#![no_main]

use blastfield::session::{actions, monotonic_ms, Session};
use libfuzzer_sys::fuzz_target;

thread_local! {
    static START: Session = actions::script_session(monotonic_ms).expect("the start session");
}

fuzz_target!(|data: &[u8]| {
    if let Err(e) = START.with(|s| actions::run_script_on(s, data)) {
        panic!("{e}");
    }
});
