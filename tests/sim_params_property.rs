//! Every parameter set `validate()` accepts is a promise: it runs with finite transforms and
//! no panic. Sets are drawn at random (fixed seed) over the whole input space — inside the
//! ranges, exactly at the bounds, and hostile (NaN, ±∞, ±10³⁰, 10⁻³⁰, negative, zero) — for
//! models from 1 cm to 200 m, in relative and absolute mode, on grids of at most 33 nodes.
//! A rejected set must name the parameter and its range.
//!
//! `make test` runs 1 200 sets for 300 steps each. `make soak` runs the same property with
//! `BLASTFIELD_SOAK_SETS=100000 BLASTFIELD_SOAK_SECONDS=10` (10 s of simulated time × the
//! model's time scale per set) and prints the counts.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use blastfield::sim::{
    BlastParams, BlastSpec, FragmentShape, Kind, ModelScale, ScaleMode, SimError, Simulation,
    PARAMS,
};
use glam::Vec3;

/// SplitMix64: a tiny, good, reproducible generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[(self.next() % xs.len() as u64) as usize]
    }
}

const HOSTILE: [f32; 12] = [
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    1e30,
    -1e30,
    1e-30,
    -1e-30,
    -1.0,
    0.0,
    1e9,
    -7.5,
    f32::MAX,
];

/// A value for one parameter: mostly inside its range (at size ratio `scale`), sometimes at a
/// bound, sometimes hostile.
fn draw(rng: &mut Rng, kind: Kind, factor: f32) -> f32 {
    let roll = rng.unit();
    if roll < 0.08 {
        return rng.pick(&HOSTILE);
    }
    match kind {
        Kind::Real { lo, hi, .. } | Kind::AutoOrReal { lo, hi } => {
            let (lo, hi) = (lo * factor, hi * factor);
            if roll < 0.2 {
                return rng.pick(&[lo, hi, 0.0]);
            }
            if lo > 0.0 && hi / lo > 100.0 {
                // Log-uniform over wide positive ranges.
                lo * (hi / lo).powf(rng.unit())
            } else {
                lo + (hi - lo) * rng.unit()
            }
        }
        Kind::Integer { lo, hi, odd } => {
            if roll < 0.2 {
                return rng.pick(&[lo as f32, hi as f32, (hi + 1) as f32, 2.5]);
            }
            // Grids stay small so that a run is fast; odd by construction when needed.
            let hi = if odd { hi.min(33) } else { hi };
            let mut v = lo + (rng.next() % u64::from(hi - lo + 1)) as u32;
            if odd && v.is_multiple_of(2) {
                v += 1;
            }
            v as f32
        }
        Kind::Switch => rng.pick(&[0.0, 1.0, 1.0, 0.5]),
    }
}

/// A parameter set as a page would send it, with the raw fields written directly (so that
/// out-of-range values reach `validate`), for a model of size ratio `scale`.
fn params(rng: &mut Rng, scale: f32, mode: ScaleMode) -> BlastParams {
    let mut p = BlastParams::default();
    // Only a few fields differ from the defaults in most sets, all of them in some.
    let touch = if rng.unit() < 0.3 { 1.0 } else { 0.35 };
    for f in PARAMS {
        if rng.unit() > touch {
            continue;
        }
        let factor = match mode {
            ScaleMode::Relative => 1.0,
            ScaleMode::Absolute => blastfield::sim::params::scale_factor(f.unit, scale),
        };
        let v = draw(rng, f.kind, factor);
        // Straight into the field, so that bad values reach `validate`; gravity's x and z,
        // which no name reaches, get a share of the same value.
        f.write_unchecked(&mut p, v);
        if f.name == "gravity" {
            p.gravity.x = 0.1 * v;
            p.gravity.z = -0.05 * v;
        }
    }
    if mode == ScaleMode::Relative && p.grid_nodes > 33 {
        p.grid_nodes = 33;
    }
    p
}

/// A model of `k` times a 0.5 m cloud of plates, resting on y = 0.
fn model(k: f32, count: usize) -> Vec<FragmentShape> {
    FragmentShape::plate_cloud(count)
        .into_iter()
        .map(|s| FragmentShape {
            vertices: s
                .vertices
                .iter()
                .map(|v| (*v + Vec3::new(0.0, 0.26, 0.0)) * k)
                .collect(),
            ..s
        })
        .collect()
}

#[derive(Default)]
struct Counts {
    sets: AtomicUsize,
    accepted: AtomicUsize,
    rejected: AtomicUsize,
    steps: AtomicUsize,
    by_name: Mutex<Vec<(String, usize)>>,
    failures: Mutex<Vec<String>>,
}

impl Counts {
    fn rejected_by(&self, name: &str) {
        let mut v = self.by_name.lock().unwrap();
        match v.iter_mut().find(|(n, _)| n == name) {
            Some((_, c)) => *c += 1,
            None => v.push((name.to_owned(), 1)),
        }
    }
}

fn one_set(seed: u64, seconds: Option<f32>, counts: &Counts) {
    let mut rng = Rng(seed);
    // 1 cm … 200 m across.
    let size = 0.01 * 20_000f32.powf(rng.unit());
    let k = size / 0.52;
    let shapes = model(k, 6 + (rng.next() % 20) as usize);
    let scale = ModelScale::of_points(shapes.iter().flat_map(|s| s.vertices.iter()));
    let mode = if rng.unit() < 0.5 {
        ScaleMode::Relative
    } else {
        ScaleMode::Absolute
    };
    let set = params(&mut rng, scale.ratio(), mode);
    let effective = scale.effective(&set, mode);
    let blasts: Vec<BlastSpec> = (0..1 + rng.next() % 2)
        .map(|i| BlastSpec {
            point: Vec3::new(0.05, 0.3, -0.02) * k + Vec3::splat(0.1 * k * i as f32),
            delay: 0.02 * i as f32,
        })
        .collect();
    counts.sets.fetch_add(1, Ordering::Relaxed);
    let label = format!("seed {seed:#x}, {size:.3} m, {mode:?}: {effective:?}");
    let run = catch_unwind(AssertUnwindSafe(|| {
        let mut sim = match Simulation::with_scale(effective.clone(), &shapes, &blasts, scale) {
            Ok(sim) => sim,
            Err(SimError::Param(e)) => {
                let text = e.to_string();
                assert!(
                    PARAMS.iter().any(|f| f.name == e.name)
                        || ["gravity.x", "gravity.z"].contains(&e.name),
                    "rejection names no parameter: {text}"
                );
                assert!(text.contains(e.name) && text.contains("expected"), "{text}");
                counts.rejected.fetch_add(1, Ordering::Relaxed);
                counts.rejected_by(e.name);
                return;
            }
            Err(e) => panic!("unexpected error {e}"),
        };
        counts.accepted.fetch_add(1, Ordering::Relaxed);
        let tau = sim.params().tau;
        let steps = match seconds {
            Some(s) => blastfield::sim::steps_to_reach(s * scale.time_scale(), tau),
            None => 300,
        };
        for step in 0..steps {
            sim.step();
            let f = sim.fragments();
            for i in 0..f.len() {
                let (t, q) = f.transform(i);
                assert!(
                    t.is_finite() && q.is_finite() && f.velocity[i].is_finite(),
                    "step {step}: fragment {i} has a non-finite transform {t} {q}"
                );
            }
        }
        for b in 0..sim.blast_count() {
            assert!(sim.field(b).max_speed().is_finite(), "field {b} not finite");
        }
        counts.steps.fetch_add(steps as usize, Ordering::Relaxed);
    }));
    if let Err(e) = run {
        let msg = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| (*s).to_owned()))
            .unwrap_or_default();
        counts
            .failures
            .lock()
            .unwrap()
            .push(format!("{label}\n  → {msg}"));
    }
}

#[test]
fn every_accepted_parameter_set_runs_finite_and_every_rejection_names_its_parameter() {
    let sets: u64 = std::env::var("BLASTFIELD_SOAK_SETS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1200);
    let seconds: Option<f32> = std::env::var("BLASTFIELD_SOAK_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok());
    let counts = Counts::default();
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get()) as u64;
    std::thread::scope(|s| {
        for t in 0..threads {
            let counts = &counts;
            s.spawn(move || {
                let mut i = t;
                while i < sets {
                    one_set(0x5eed_0000 + i, seconds, counts);
                    i += threads;
                }
            });
        }
    });
    let failures = counts.failures.lock().unwrap();
    let mut by_name = counts.by_name.lock().unwrap().clone();
    by_name.sort_by_key(|e| std::cmp::Reverse(e.1));
    println!(
        "{} sets: {} accepted ({} steps run, all finite), {} rejected, {} failed",
        counts.sets.load(Ordering::Relaxed),
        counts.accepted.load(Ordering::Relaxed),
        counts.steps.load(Ordering::Relaxed),
        counts.rejected.load(Ordering::Relaxed),
        failures.len()
    );
    println!("rejections by parameter: {by_name:?}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The draw must exercise both sides of the promise.
    let (acc, rej) = (
        counts.accepted.load(Ordering::Relaxed),
        counts.rejected.load(Ordering::Relaxed),
    );
    assert!(
        acc as u64 >= sets / 4 && rej as u64 >= sets / 10,
        "{acc} accepted, {rej} rejected"
    );
}
