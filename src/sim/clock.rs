//! Simulated time in whole steps of τ: the time after n steps (in f64, so that a long run
//! does not drift), and the steps a given time takes.

/// The simulated time after `steps` steps of `tau` (s): 0, then [`step_end`] of the last.
pub fn step_time(steps: u64, tau: f32) -> f32 {
    match steps {
        0 => 0.0,
        s => step_end(s - 1, tau),
    }
}

/// The time at the end of step `steps` + 1 of `tau` (in f64, so that a long run does not
/// drift).
pub fn step_end(steps: u64, tau: f32) -> f32 {
    ((steps + 1) as f64 * f64::from(tau)) as f32
}

/// The number of steps of `tau` that first reaches time `t` (a time within 0.1 % of a step
/// past a whole number of steps counts as that number: `0.28 / 0.01` is 28 steps, not 29).
pub fn steps_to_reach(t: f32, tau: f32) -> u64 {
    let n = f64::from(t) / f64::from(tau);
    if n.is_finite() {
        (n - 1e-3).ceil().max(0.0) as u64
    } else {
        0
    }
}
