//! The benchmarks' workloads, built one way for the native benchmarks (`benches/`, criterion)
//! and the page's (`make bench`, the `bench-exports` build), so that a key measured both
//! ways measures the same thing.

use glam::Vec3;

use crate::fracture::{fracture, FractureError, FractureParams};
use crate::math::Uniform;
use crate::model::teapot_default;
use crate::scene::{Scene, SceneError};
use crate::sim::particles::{air_velocity, ParticleKind, ParticleLaw, Particles};
use crate::sim::{BlastParams, BlastSpec, Field, FragmentShape, Grid, SimError, Simulation};

/// Steps the paper's scene takes after detonation before it is timed.
pub const PAPER_WARM_UP_STEPS: usize = 3;

/// A field on an `n`³ grid (`n` made odd, 5 to 257) a few steps after detonation: values
/// spread over the grid, as in use.
pub fn warm_field(n: usize) -> Field {
    let n = (n | 1).clamp(5, 257);
    let mut f = Field::new(Grid::centred(Vec3::ZERO, 0.6, n), 0.2, -15.0, 0.01);
    f.set_sphere(80.0, 0.2);
    for _ in 0..3 {
        f.step();
    }
    f
}

/// The paper's scene (the built-in teapot cut into 86 pieces, a 21³ grid, the default
/// settings and blast point), [`PAPER_WARM_UP_STEPS`] steps after detonation.
///
/// # Errors
/// Not expected (the teapot and the defaults are valid).
pub fn paper_scene() -> Result<Simulation, SceneError> {
    let mut sim = Scene::with_defaults(&teapot_default())?.sim;
    for _ in 0..PAPER_WARM_UP_STEPS {
        sim.step();
    }
    Ok(sim)
}

/// `count` small plates around the blast point, every one woken (the front past them) while
/// the field is still strong, with no ground: every step moves all of them through the field.
///
/// # Errors
/// A count the simulation refuses.
pub fn woken_plates(count: usize) -> Result<Simulation, SimError> {
    let params = BlastParams {
        ground_enabled: false,
        ..BlastParams::default()
    };
    let shapes = FragmentShape::plate_cloud(count);
    let mut sim = Simulation::new(params, &shapes, &[BlastSpec::at(Vec3::ZERO)])?;
    for _ in 0..5 {
        sim.step();
    }
    Ok(sim)
}

/// Cuts the built-in teapot into `pieces` fragments.
///
/// # Errors
/// A piece count out of range.
pub fn cut_teapot(pieces: u32) -> Result<(), FractureError> {
    let params = FractureParams {
        pieces,
        ..FractureParams::default()
    };
    fracture(&teapot_default(), &params).map(drop)
}

/// Mean milliseconds of `run` over `iters` calls (at least one), timed with `clock` (ms).
pub fn mean_ms(clock: fn() -> f64, iters: u32, mut run: impl FnMut()) -> f64 {
    let iters = iters.max(1);
    let t0 = clock();
    for _ in 0..iters {
        run();
    }
    (clock() - t0) / f64::from(iters)
}

/// Mean milliseconds of one Douglas step with its gradient in compute shaders
/// ([`crate::compute::GpuField`]) on [`warm_field`]`(n)`, on a device from `instance`:
/// `steps` steps recorded in one submission, waited for by reading the speed back (included),
/// after five steps and a read-back untimed. Returns the time and the adapter's name.
///
/// # Errors
/// No adapter or device, or a failed read-back, in words.
#[cfg(draw)]
pub async fn gpu_douglas_ms(
    instance: &wgpu::Instance,
    n: usize,
    steps: u32,
    clock: fn() -> f64,
) -> Result<(f64, String), String> {
    let opened = crate::gpu::device::open(instance, Default::default())
        .await
        .map_err(|e| format!("no WebGPU device: {e}"))?;
    let (device, queue) = (&opened.device, &opened.queue);
    let mut gpu = crate::compute::GpuField::new(device, &warm_field(n))
        .map_err(|e| format!("no GPU field: {e}"))?;
    let read = |e| format!("read-back: {e}");
    gpu.step(device, queue, 5);
    gpu.read_speed(device, queue).await.map_err(read)?;
    let steps = steps.max(1);
    let t0 = clock();
    gpu.step(device, queue, steps);
    gpu.read_speed(device, queue).await.map_err(read)?;
    let ms = (clock() - t0) / f64::from(steps);
    let info = opened.info;
    Ok((
        ms,
        format!("{} {}", info.name, info.driver).trim().to_owned(),
    ))
}

/// The paper's scene ([`paper_scene`]) with `count` smoke and dust particles (alternately)
/// spread uniformly through its blast's grid, at rest and newly born: the particle step
/// ([`Particles::step`]) of every one samples the field. Stepping them does not step the
/// scene.
///
/// # Errors
/// Not expected (the teapot and the defaults are valid).
pub fn particle_cloud(count: usize) -> Result<(Simulation, ParticleLaw, Particles), SceneError> {
    let sim = paper_scene()?;
    let law = ParticleLaw::for_simulation(&sim);
    let grid = sim.field(0).grid();
    let (centre, half) = (grid.centre(), grid.half_extent());
    let mut u = Uniform::new(0x5eed_0f5a_0e11);
    let mut particles = Particles::new();
    for i in 0..count {
        let p = centre + Vec3::new(u.next_f32(), u.next_f32(), u.next_f32()) * (2.0 * half) - half;
        let kind = if i % 2 == 0 {
            ParticleKind::Smoke
        } else {
            ParticleKind::Dust
        };
        particles.emit(kind, p, Vec3::ZERO, 0.02);
    }
    Ok((sim, law, particles))
}

/// One step (τ) of `particles` in `sim`'s air, by `law`.
pub fn step_particles(sim: &Simulation, law: &ParticleLaw, particles: &mut Particles) {
    particles.step(law, sim.params().tau, |p| air_velocity(sim, p));
}
