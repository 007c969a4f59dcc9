//! Smoke and dust (`sim::particles`): the law against its closed form in still and moving air
//! (any step size), settling and buoyancy, the ground, the lifetime, the air the field makes,
//! and the scale rule; where the teapot's blast makes them (`sim::smoke`), the same each time.

use blastfield::math::Uniform;
use blastfield::sim::particles::{air_velocity, ParticleKind, ParticleLaw, Particles};
use blastfield::sim::smoke::{Smoke, MAX_OPACITY};
use blastfield::sim::{
    BlastParams, BlastSpec, FragmentShape, FragmentState, ModelScale, ScaleMode, Simulation,
    REFERENCE_SIZE,
};
use glam::Vec3;

fn law() -> ParticleLaw {
    ParticleLaw {
        time_unit: 0.2,
        smoke_drag_time: 0.05,
        dust_drag_time: 0.02,
        buoyancy: 0.0,
        gravity: Vec3::new(0.0, -9.81, 0.0),
        ground: None,
        life: 100.0,
        growth: 3.0,
        air_share: 1.0,
    }
}

#[test]
fn in_moving_air_a_particle_follows_the_closed_form_at_any_step() {
    // Smoke without buoyancy in a steady wind: v = w + (v0 − w) e^(−t/τ),
    // x = x0 + w t + (v0 − w) τ (1 − e^(−t/τ)).
    let law = law();
    let (w, v0, x0) = (
        Vec3::new(3.0, 0.5, -1.0),
        Vec3::new(-2.0, 4.0, 0.0),
        Vec3::new(0.1, 0.2, 0.3),
    );
    let tau = law.smoke_drag_time;
    for (dt, n) in [(0.1f32, 3u32), (0.01, 30), (0.001, 300)] {
        let mut p = Particles::new();
        p.emit(ParticleKind::Smoke, x0, v0, 0.01);
        for _ in 0..n {
            p.step(&law, dt, |_| w);
        }
        let t = 0.3f32;
        let k = (-t / tau).exp();
        let (v, x) = (w + (v0 - w) * k, x0 + w * t + (v0 - w) * (tau * (1.0 - k)));
        assert!(
            (p.velocities[0] - v).length() < 1e-4,
            "dt {dt}: v {} vs {v}",
            p.velocities[0]
        );
        assert!(
            (p.positions[0] - x).length() < 1e-4,
            "dt {dt}: x {} vs {x}",
            p.positions[0]
        );
    }
}

#[test]
fn dust_settles_at_g_tau_and_stops_on_the_ground_while_warm_smoke_rises() {
    let mut law = law();
    law.ground = Some(0.0);
    law.buoyancy = 15.0;
    let mut p = Particles::new();
    p.emit(
        ParticleKind::Dust,
        Vec3::new(0.0, 5.0, 0.0),
        Vec3::ZERO,
        0.01,
    );
    p.emit(
        ParticleKind::Smoke,
        Vec3::new(1.0, 0.5, 0.0),
        Vec3::ZERO,
        0.01,
    );
    for _ in 0..20 {
        p.step(&law, 0.01, |_| Vec3::ZERO);
    }
    let terminal = 9.81 * law.dust_drag_time;
    assert!(
        (p.velocities[0].y + terminal).abs() < 1e-3 * terminal,
        "dust at {}",
        p.velocities[0]
    );
    assert!(
        p.velocities[1].y > 0.0 && p.positions[1].y > 0.5,
        "smoke {:?}",
        p.positions[1]
    );
    // Smoke's lift fades with its heat: slower later than at first.
    let early = p.velocities[1].y;
    for _ in 0..3000 {
        p.step(&law, 0.01, |_| Vec3::ZERO);
    }
    assert_eq!(p.positions[0].y, 0.0, "dust on the ground");
    assert_eq!(p.velocities[0], Vec3::ZERO, "dust at rest on the ground");
    assert!(
        p.velocities[1].y < 0.5 * early,
        "smoke still rising at {} (was {early})",
        p.velocities[1].y
    );
}

#[test]
fn particles_go_at_the_end_of_their_life_and_the_others_keep_their_order() {
    let mut law = law();
    law.life = 1.0;
    let mut p = Particles::new();
    for i in 0..4 {
        p.emit(ParticleKind::Smoke, Vec3::X * i as f32, Vec3::ZERO, 0.01);
        p.step(&law, 0.25, |_| Vec3::ZERO);
    }
    // Ages 1.0, 0.75, 0.5, 0.25 after the fourth step: the first has gone.
    assert_eq!(p.len(), 3);
    assert_eq!(
        p.positions.iter().map(|x| x.x).collect::<Vec<_>>(),
        [1.0, 2.0, 3.0]
    );
    let (young, old) = (p.look(&law, 2), p.look(&law, 0));
    assert!(old.0 > young.0, "older is larger: {old:?} {young:?}");
    assert!(old.1 < young.1, "older is fainter: {old:?} {young:?}");
    assert!(p.look(&law, 0).1 <= 1.0 && p.look(&law, 0).1 >= 0.0);
}

fn plate(c: Vec3, s: f32) -> FragmentShape {
    let (u, v) = (Vec3::X * s, Vec3::Z * s);
    FragmentShape {
        vertices: vec![c - u - v, c + u - v, c + u + v, c - u + v],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

#[test]
fn the_air_moves_out_from_the_blast_point_at_the_fields_speed() {
    let point = Vec3::new(0.0, 0.1, 0.0);
    let mut sim = Simulation::new(
        BlastParams::default(),
        &[plate(Vec3::new(0.3, 0.1, 0.0), 0.01)],
        &[BlastSpec { point, delay: 0.02 }],
    )
    .unwrap();
    let p = point + Vec3::new(0.1, 0.05, -0.05);
    assert_eq!(air_velocity(&sim, p), Vec3::ZERO, "before the detonation");
    for _ in 0..5 {
        sim.step();
    }
    let w = air_velocity(&sim, p);
    let speed = sim.field(0).sample(p).x;
    assert!(speed > 1.0, "the field at p: {speed}");
    assert!((w.length() - speed).abs() < 1e-4 * speed, "{w} vs {speed}");
    assert!(
        w.normalize().dot((p - point).normalize()) > 0.9999,
        "{w} not along r"
    );
}

#[test]
fn a_model_400_times_larger_has_dust_settling_20_times_faster_over_20_times_longer() {
    let at = |k: f32| {
        let scale = ModelScale {
            diagonal: REFERENCE_SIZE * k,
            floor: 0.0,
        };
        let params = scale.effective(&BlastParams::default(), ScaleMode::Relative);
        let sim = Simulation::with_scale(
            params,
            &[plate(Vec3::new(0.3, 0.1, 0.0) * k, 0.01 * k)],
            &[BlastSpec::at(Vec3::ZERO)],
            scale,
        )
        .unwrap();
        ParticleLaw::for_simulation(&sim)
    };
    let (small, large) = (at(1.0), at(400.0));
    let close = |a: f32, b: f32| (a - b).abs() <= 1e-4 * b.abs();
    assert!(close(large.life, 20.0 * small.life));
    assert!(close(large.dust_drag_time, 20.0 * small.dust_drag_time));
    assert!(close(large.smoke_drag_time, 20.0 * small.smoke_drag_time));
    assert!(
        close(large.buoyancy, small.buoyancy),
        "an acceleration stays"
    );
}

fn teapot_sim() -> Simulation {
    let s = blastfield::session::Session::new(blastfield::session::monotonic_ms).unwrap();
    let mut sim = s.scene().sim.clone();
    sim.reset();
    sim
}

/// Runs `sim` and its smoke `steps` steps from the detonation.
fn run(sim: &mut Simulation, steps: u32) -> Smoke {
    let mut smoke = Smoke::new(sim);
    for _ in 0..steps {
        sim.step();
        smoke.step(sim);
    }
    smoke
}

#[test]
fn the_teapots_blast_makes_smoke_and_dust_the_same_each_time_within_its_budget() {
    let mut sim = teapot_sim();
    let n = sim.fragments().len();
    let smoke = run(&mut sim, 5);
    // Five steps in: the cracks of every woken fragment have given dust and smoke.
    let woken = n - sim.fragments().count(FragmentState::Still);
    assert!(woken > 0);
    let dust = smoke
        .particles
        .kinds
        .iter()
        .filter(|&&k| k == ParticleKind::Dust)
        .count();
    assert!(
        dust >= 2 * woken,
        "{dust} dust particles from {woken} woken fragments"
    );
    // Later the fading fireball adds smoke, and the pieces that land raise dust.
    let mut later = teapot_sim();
    let a = run(&mut later, 120);
    let smokes = a
        .particles
        .kinds
        .iter()
        .filter(|&&k| k == ParticleKind::Smoke)
        .count();
    assert!(smokes > 500, "{smokes} smoke particles at 1.2 s");
    assert!(a.particles.len() <= sim.params().particles as usize);
    let mut again = teapot_sim();
    let b = run(&mut again, 120);
    assert_eq!(
        a.particles, b.particles,
        "the same steps, the same particles"
    );
    // Every particle finite, above the ground, and the cloud about the model's size.
    let diagonal = sim.scale().diagonal;
    let ground = sim.params().ground_height().unwrap();
    let centre = sim.blast(0).point;
    let far = a
        .particles
        .positions
        .iter()
        .map(|p| (*p - centre).length())
        .fold(0.0f32, f32::max);
    assert!(a
        .particles
        .positions
        .iter()
        .all(|p| p.is_finite() && p.y >= ground));
    assert!(
        far < 4.0 * diagonal,
        "a particle {far} m from the blast point ({diagonal} m model)"
    );
    // A reset starts the smoke afresh.
    let mut c = a.clone();
    later.reset();
    later.step();
    c.step(&later);
    assert_eq!(c.particles.len(), 0, "particles after a reset");
}

#[test]
fn smoke_stays_finite_over_random_parameters() {
    let mut u = Uniform::new(0x1234_5678_9abc_def1);
    let mut next = move || u.next_f32();
    let shapes: Vec<_> = (0..12)
        .map(|i| {
            plate(
                Vec3::new(
                    (i as f32 * 0.7).cos() * 0.2,
                    0.05 + 0.02 * i as f32,
                    (i as f32 * 0.7).sin() * 0.2,
                ),
                0.02,
            )
        })
        .collect();
    let mut built = 0;
    for _ in 0..60 {
        let mut p = BlastParams::default();
        for info in blastfield::sim::PARAMS {
            let v = info.min + next() * (info.max - info.min);
            let _ = p.set(info.name, v);
        }
        p.grid_nodes = 9;
        let Ok(mut sim) = Simulation::new(p, &shapes, &[BlastSpec::at(Vec3::new(0.0, 0.1, 0.0))])
        else {
            continue;
        };
        built += 1;
        let smoke = run(&mut sim, 80);
        let ps = &smoke.particles;
        for i in 0..ps.len() {
            assert!(
                ps.positions[i].is_finite() && ps.velocities[i].is_finite(),
                "{:?}",
                sim.params()
            );
            let (size, opacity) = ps.look(&smoke.law, i);
            assert!(size.is_finite() && size > 0.0 && (0.0..=1.0).contains(&opacity));
        }
        let mut rows = Vec::new();
        smoke.rows(&mut rows);
        assert_eq!(rows.len(), ps.len());
        for r in &rows {
            assert!(r.iter().all(|x| x.is_finite()), "{r:?}");
            assert!((0.0..=MAX_OPACITY).contains(&r[7]) && r[3] > 0.0, "{r:?}");
        }
    }
    assert!(built > 20, "only {built} sets built");
}

/// The teapot's scene with parameter `name` set to `value` (in the session's relative mode:
/// the teapot is the reference size, so the value is the simulation's).
fn teapot_with(name: &str, value: f32) -> Simulation {
    let mut s = blastfield::session::Session::new(blastfield::session::monotonic_ms).unwrap();
    s.set_param(name, value).unwrap();
    let mut sim = s.scene().sim.clone();
    sim.reset();
    sim
}

fn kinds(smoke: &Smoke) -> (usize, usize) {
    let k = &smoke.particles.kinds;
    let smokes = k.iter().filter(|&&k| k == ParticleKind::Smoke).count();
    (smokes, k.len() - smokes)
}

#[test]
fn the_parameter_table_sets_the_count_the_amounts_the_lifetime_and_the_palette() {
    let (smokes, dusts) = kinds(&run(&mut teapot_sim(), 60));
    assert!(
        smokes > 300 && dusts > 100,
        "{smokes} smoke, {dusts} dust at 0.6 s"
    );
    // Amounts: none of a kind at 0, about twice as many at 2.
    assert_eq!(kinds(&run(&mut teapot_with("smoke_amount", 0.0), 60)).0, 0);
    assert_eq!(kinds(&run(&mut teapot_with("dust_amount", 0.0), 60)).1, 0);
    let (more, _) = kinds(&run(&mut teapot_with("smoke_amount", 2.0), 60));
    assert!(
        (1.7..2.3).contains(&(more as f32 / smokes as f32)),
        "{more} against {smokes}"
    );
    // The budget caps them; 0 makes none.
    assert_eq!(
        run(&mut teapot_with("particles", 200.0), 60)
            .particles
            .len(),
        200
    );
    assert!(run(&mut teapot_with("particles", 0.0), 60)
        .particles
        .is_empty());
    // The lifetime: at 0.3 s none of the first particles is left, and the law says so.
    let short = run(&mut teapot_with("particle_life", 0.3), 60);
    assert!((short.law.life - 0.3).abs() < 1e-6);
    assert!(short.particles.ages.iter().all(|&a| a < 0.3));
    // The palette: the same particles, other colours.
    let rows = |sim: &mut Simulation| {
        let mut r = Vec::new();
        run(sim, 60).rows(&mut r);
        r
    };
    let (grey, white) = (
        rows(&mut teapot_sim()),
        rows(&mut teapot_with("particle_palette", 2.0)),
    );
    assert_eq!(grey.len(), white.len());
    let light = |r: &[[f32; 8]]| r.iter().map(|r| r[4] + r[5] + r[6]).sum::<f32>() / r.len() as f32;
    assert!(
        light(&white) > 1.5 * light(&grey),
        "{} against {}",
        light(&white),
        light(&grey)
    );
    assert!(grey
        .iter()
        .zip(&white)
        .all(|(a, b)| a[..4] == b[..4] && a[7] == b[7]));
}
