//! Any sequence of user actions with any arguments, on the platform-independent session: no
//! panic, every refusal a message, every state finite (`blastfield::session::actions`). The
//! fuzz target `session_actions` runs the same scripts unbounded; this is its fixed-seed share
//! in `make test` (`BLASTFIELD_ACTION_SCRIPTS` sets how many). A script starts on the teapot
//! cut or shown whole (`start_of`).

use blastfield::session::actions::{decode, run_script, start_of, Action};
use blastfield::session::monotonic_ms;

#[path = "common/rng.rs"]
mod rng;
use rng::Rng;

#[test]
fn random_action_scripts_never_panic_and_keep_the_state_finite() {
    let scripts: usize = std::env::var("BLASTFIELD_ACTION_SCRIPTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000);
    let mut rng = Rng(0x5eed_b1a5_7f1e_1d00);
    let (mut actions, mut whole) = (0, 0);
    for k in 0..scripts {
        let len = 8 + (rng.next() % 120) as usize;
        let bytes = rng.bytes(len);
        whole += start_of(&bytes);
        match run_script(&bytes, monotonic_ms) {
            Ok(n) => actions += n,
            Err(e) => panic!("script {k} ({bytes:02x?}): {e}"),
        }
    }
    assert!(
        actions > scripts * 4,
        "{actions} actions in {scripts} scripts"
    );
    // Both starts: the teapot cut, and shown whole as a view starts.
    assert!(
        whole > scripts / 4 && whole < scripts * 3 / 4,
        "{whole} whole starts"
    );
}

#[test]
fn the_awkward_orders_are_fine() {
    // Frames before a detonation, detonate twice, reset mid-run, a 0 × 0 canvas, a frame at
    // a time before the last, a step while paused, a bake of nothing.
    let scripts: [&[u8]; 6] = [
        &[14, 2, 0, 9, 9, 14, 0, 5, 10, 12],
        &[
            19, 0, 0, 0, 19, 0, 3, 8, 0, 0, 0, 0, 0, 0, 8, 0, 0, 0, 0, 0, 0,
        ],
        &[9, 14, 2, 90, 14, 2, 10, 11, 1, 12, 12, 10],
        &[21, 0, 0, 0, 0, 0, 0, 0, 0, 0, 21, 8, 0, 0],
        &[0, 0, 2, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1, 9, 12],
        &[1, 4, b'g', b'l', b'T', b'F', 9, 12],
    ];
    for bytes in scripts {
        let n = run_script(bytes, monotonic_ms).unwrap_or_else(|e| panic!("{bytes:?}: {e}"));
        assert!(n > 0);
    }
}

#[test]
fn the_fuzzers_findings_run_clean() {
    // A re-cut whose packed start view had a bit flipped (a distance near f32::MAX), then a
    // 7e-6 aspect and Frame: the camera went to infinity (fuzz/RUNS.md, 2026-12-20).
    let scripts: [&[u8]; 1] = [&[
        0x2c, 0x98, 0xb8, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x29, 0xde, 0x00, 0x08, 0x00, 0xff,
        0xff, 0xff, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x57, 0x57, 0x57, 0x96, 0xbd, 0x2b, 0x0a,
        0x00, 0x96, 0x96, 0x96, 0x96, 0xad, 0x96, 0xdf, 0x60, 0xa7, 0xa4, 0x16, 0xf1, 0xa7, 0xa7,
        0xac, 0xa7, 0x96, 0x96, 0x96, 0x96, 0x9e, 0xad, 0x96, 0x96, 0xa0, 0x58, 0x5b, 0x05, 0x96,
        0x96, 0xad, 0x96, 0x60, 0x96, 0x96, 0x70, 0x69, 0x96, 0xad, 0x5a, 0x00, 0x00, 0x00, 0x09,
        0x00, 0x40, 0x00, 0x00, 0x2a, 0x2a, 0x2a, 0x2a, 0x2a, 0x2a, 0x2a, 0x2a, 0x2a, 0x2a, 0x00,
        0x91, 0xff, 0x3a, 0xeb, 0x36, 0x3a, 0x78, 0xb3, 0x78, 0x1f, 0x52, 0x6f, 0x6f, 0x6f, 0x6f,
        0x6f, 0x6f, 0x6f, 0xc4, 0x1b, 0x00, 0x1b, 0xc4, 0x6f, 0x91, 0xff, 0x00, 0x00, 0x7f, 0xff,
        0x3a, 0xeb, 0x36, 0x3a, 0x78, 0xb3, 0x78, 0x1f, 0x52, 0x6f, 0x6f, 0x6f, 0x6f, 0x6e, 0x73,
    ]];
    for bytes in scripts {
        run_script(bytes, monotonic_ms).unwrap_or_else(|e| panic!("{bytes:02x?}: {e}"));
    }
}

#[test]
fn every_byte_string_decodes_to_a_bounded_script() {
    assert!(decode(&[]).is_empty());
    let long = vec![9u8; 10_000];
    let script = decode(&long);
    assert_eq!(script.len(), 64);
    assert!(script.iter().all(|a| *a == Action::Detonate));
}
