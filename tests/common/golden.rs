//! The golden determinism scene, shared by the native and the browser tests: the same inputs
//! must give the same bits on every platform (no platform libm in the core: glam uses libm).

use blastfield::fracture::FractureParams;
use blastfield::model::teapot_default;
use blastfield::scene::{Scene, Settings};

/// Steps simulated before hashing.
pub const STEPS: u32 = 200;

/// `Simulation::state_hash` of the default teapot scene after [`STEPS`] steps. Changing the
/// defaults, the teapot, the fracture or the integrator changes it: update it deliberately.
pub const GOLDEN_HASH: u64 = 0x4c78_2fa4_54ff_0a46;

/// Runs the golden scene and returns its state hash.
pub fn golden_run() -> u64 {
    let mut scene = Scene::new(
        &teapot_default(),
        &FractureParams::default(),
        &Settings::default(),
        &[],
    )
    .expect("the default scene builds");
    for _ in 0..STEPS {
        scene.sim.step();
    }
    scene.sim.state_hash()
}
