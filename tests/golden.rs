//! The golden determinism hash, natively (the browser test checks the same constant).

#[path = "common/golden.rs"]
mod golden;

#[test]
fn default_teapot_scene_matches_the_golden_hash() {
    let h = golden::golden_run();
    println!("golden hash after {} steps: {h:#018x}", golden::STEPS);
    assert_eq!(h, golden::golden_run(), "two runs differ");
    assert_eq!(
        h,
        golden::GOLDEN_HASH,
        "state hash {h:#018x} differs from the golden value"
    );
}
