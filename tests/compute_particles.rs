//! Smoke and dust on the GPU (`blastfield::compute::particles`, `step_particles` in
//! `shaders/fragments.wgsl`) against the CPU's law (`sim::particles`), on a real wgpu device
//! (lavapipe natively): the same cloud, seeded the same, stepped beside the same blast on both
//! for 60 steps (0.6 s), ends within 1e-4 of the model's diagonal of the CPU's, with the same
//! looks; newborns wait their step; a full ring gives the oldest way; and hostile parameter
//! sets leave every billboard finite.

#![cfg(not(target_arch = "wasm32"))]

#[path = "common/gpu.rs"]
mod gpu;

use blastfield::compute::particles::ParticleSlot;
use blastfield::compute::GpuSimulation;
use blastfield::math::Uniform;
use blastfield::sim::particles::{air_velocity, ParticleKind};
use blastfield::sim::smoke::{ParticleRow, Smoke};
use blastfield::sim::{BlastParams, BlastSpec, Simulation, PARAMS};
use blastfield::workload;
use glam::Vec3;

/// `sim`'s fragments and blast point with parameters `params`, from the start.
fn with_params(sim: &Simulation, params: BlastParams) -> Option<Simulation> {
    let blasts = [BlastSpec::at(sim.blast(0).point)];
    Simulation::from_bodies(params, sim.bodies(), &blasts, sim.scale()).ok()
}

/// The CPU's rows for `particles` now.
fn cpu_rows(
    sim: &Simulation,
    particles: &blastfield::sim::particles::Particles,
) -> Vec<ParticleRow> {
    let mut smoke = Smoke::new(sim);
    smoke.particles = particles.clone();
    let mut rows = Vec::new();
    smoke.rows(&mut rows);
    rows
}

/// Largest gap between the CPU's and the GPU's rows (positions and sizes over `diagonal`,
/// colours and opacities as they are), the GPU's row per slot in the CPU's order.
fn gap(cpu: &[ParticleRow], gpu: &[ParticleRow], diagonal: f32) -> (f32, f32) {
    let (mut place, mut look) = (0.0f32, 0.0f32);
    for (c, g) in cpu.iter().zip(gpu) {
        for k in 0..4 {
            place = place.max((c[k] - g[k]).abs() / diagonal);
        }
        for k in 4..8 {
            look = look.max((c[k] - g[k]).abs());
        }
    }
    (place, look)
}

#[test]
fn the_gpu_steps_smoke_and_dust_by_the_cpus_law() {
    let Some((device, queue, adapter)) = gpu::device(wgpu::Limits::default()) else {
        return;
    };
    let count = 4000;
    let (sim, law, mut cloud) = workload::particle_cloud(count).expect("the teapot scene");
    // Half of them moving already, every direction and speed up to a few metres a second.
    let mut u = Uniform::new(0xc10d);
    for v in cloud.velocities.iter_mut().step_by(2) {
        *v = u.direction() * (4.0 * u.next_f32());
    }
    let mut gpu = GpuSimulation::new(&device, &sim).expect("a GPU simulation");
    gpu.attach_particles(&device, &sim)
        .expect("particles on this device");
    gpu.particles_mut().unwrap().emit_cpu(&queue, &cloud);
    let mut cpu = sim.clone();
    let diagonal = sim.scale().diagonal;
    let mut worst = (0.0f32, 0.0f32);
    for round in 0..12 {
        gpu.step(&device, &queue, 5);
        for _ in 0..5 {
            cpu.step();
            cloud.step(&law, cpu.params().tau, |p| air_velocity(&cpu, p));
        }
        let rows = pollster::block_on(gpu.particles().unwrap().read_rows(&device, &queue)).unwrap();
        assert_eq!(cloud.len(), count, "none dies in 0.6 s");
        let g = gap(&cpu_rows(&cpu, &cloud), &rows, diagonal);
        worst = (worst.0.max(g.0), worst.1.max(g.1));
        assert!(
            rows[count..].iter().all(|r| *r == [0.0; 8]),
            "round {round}: an empty slot drew"
        );
    }
    let moved = cloud
        .positions
        .iter()
        .zip(workload::particle_cloud(count).unwrap().2.positions)
        .map(|(a, b)| a.distance(b))
        .fold(0.0f32, f32::max);
    eprintln!(
        "{adapter}: {count} particles, 60 steps: positions within {:.2e} of the diagonal (the farthest moved {:.2} diagonals), looks within {:.2e}",
        worst.0,
        moved / diagonal,
        worst.1
    );
    assert!(
        moved > 0.1 * diagonal,
        "the particles hardly moved: {moved} m"
    );
    assert!(
        worst.0 <= 1e-4,
        "positions {:e} of the diagonal apart",
        worst.0
    );
    assert!(worst.1 <= 1e-4, "looks {:e} apart", worst.1);
}

#[test]
fn newborns_wait_their_step_and_a_full_ring_gives_the_oldest_way() {
    let Some((device, queue, _)) = gpu::device(wgpu::Limits::default()) else {
        return;
    };
    let (scene, _, _) = workload::particle_cloud(0).expect("the teapot scene");
    let mut p = scene.params().clone();
    p.particles = 8;
    let sim = with_params(&scene, p).expect("valid parameters");
    let mut gpu = GpuSimulation::new(&device, &sim).expect("a GPU simulation");
    gpu.attach_particles(&device, &sim)
        .expect("particles on this device");
    assert_eq!(gpu.particles().unwrap().capacity(), 8);
    let at = |i: usize| Vec3::new(0.01 * i as f32, 0.3, 0.0);
    let born: Vec<_> = (0..6)
        .map(|i| ParticleSlot::born(ParticleKind::Dust, at(i), Vec3::ZERO, 0.01, i as u32 % 3))
        .collect();
    gpu.particles_mut().unwrap().emit(&queue, &born);
    let read = |gpu: &GpuSimulation| {
        pollster::block_on(gpu.particles().unwrap().read_rows(&device, &queue)).unwrap()
    };
    let drawn = |rows: &[ParticleRow]| rows.iter().filter(|r| r[7] > 0.0 || r[3] > 0.0).count();
    gpu.step(&device, &queue, 1);
    assert_eq!(
        drawn(&read(&gpu)),
        2,
        "only those born at the first step are drawn after it"
    );
    gpu.step(&device, &queue, 2);
    assert_eq!(drawn(&read(&gpu)), 6);
    // Four more in a ring of eight: the two oldest slots are taken over.
    let more: Vec<_> = (6..10)
        .map(|i| ParticleSlot::born(ParticleKind::Smoke, at(i), Vec3::ZERO, 0.01, 0))
        .collect();
    gpu.particles_mut().unwrap().emit(&queue, &more);
    gpu.step(&device, &queue, 1);
    let rows = read(&gpu);
    assert_eq!(drawn(&rows), 8);
    assert!(
        (rows[0][0] - at(8).x).abs() < 1e-3 && (rows[1][0] - at(9).x).abs() < 1e-3,
        "{rows:?}"
    );
}

#[test]
fn hostile_parameter_sets_leave_every_billboard_finite() {
    let Some((device, queue, _)) = gpu::device(wgpu::Limits::default()) else {
        return;
    };
    let mut u = Uniform::new(0x0dd5);
    let mut tried = 0;
    for _ in 0..12 {
        let (scene, _, cloud) = workload::particle_cloud(500).expect("the teapot scene");
        let mut p = scene.params().clone();
        for info in PARAMS
            .iter()
            .filter(|i| i.name != "grid_nodes" && i.name != "particles")
        {
            let _ = p.set(info.name, info.min + u.next_f32() * (info.max - info.min));
        }
        p.particles = 512;
        let Some(sim) = with_params(&scene, p) else {
            continue;
        };
        let Ok(mut gpu) = GpuSimulation::new(&device, &sim) else {
            continue;
        };
        tried += 1;
        gpu.attach_particles(&device, &sim)
            .expect("particles on this device");
        gpu.particles_mut().unwrap().emit_cpu(&queue, &cloud);
        gpu.step(&device, &queue, 40);
        let rows = pollster::block_on(gpu.particles().unwrap().read_rows(&device, &queue)).unwrap();
        for r in &rows {
            assert!(
                r.iter().all(|x| x.is_finite()) && r[7] >= 0.0,
                "{r:?} with {:?}",
                sim.params()
            );
        }
    }
    assert!(tried >= 6, "only {tried} sets ran");
}

#[test]
fn the_gpu_copy_of_the_teapots_blast_gives_off_smoke_and_dust_as_the_cpu_does() {
    let Some((device, queue, adapter)) = gpu::device(wgpu::Limits::default()) else {
        return;
    };
    let session = blastfield::session::Session::new(blastfield::session::monotonic_ms).unwrap();
    let mut sim = session.scene().sim.clone();
    sim.reset();
    let mut gpu = GpuSimulation::new(&device, &sim).expect("a GPU simulation");
    gpu.attach_particles(&device, &sim)
        .expect("particles on this device");
    let mut cpu = sim.clone();
    let mut smoke = Smoke::new(&cpu);
    let diagonal = sim.scale().diagonal;
    for _ in 0..6 {
        gpu.particles_mut().unwrap().emit_births(&queue, &sim, 10);
        gpu.step(&device, &queue, 10);
        for _ in 0..10 {
            cpu.step();
            smoke.step(&cpu);
        }
    }
    let rows = pollster::block_on(gpu.particles().unwrap().read_rows(&device, &queue)).unwrap();
    let drawn: Vec<_> = rows.iter().filter(|r| r[3] > 0.0).collect();
    let on_cpu = smoke.particles.len();
    eprintln!(
        "{adapter}: at 0.6 s the GPU draws {} particles, the CPU {on_cpu}",
        drawn.len()
    );
    // The same births but the ground strikes' (the CPU's alone).
    assert!(
        drawn.len() as f32 >= 0.6 * on_cpu as f32 && drawn.len() <= on_cpu,
        "{} on the GPU, {on_cpu} on the CPU",
        drawn.len()
    );
    let point = sim.blast(0).point;
    for r in drawn {
        assert!(r.iter().all(|x| x.is_finite()));
        assert!(
            Vec3::new(r[0], r[1], r[2]).distance(point) < 4.0 * diagonal,
            "{r:?}"
        );
    }
    assert!(gpu.particles().unwrap().alive_until() > gpu.time());
}
