//! The flash and the fireball (`sim::effects`): the fireball's heat against the field it
//! stands for, its growth, the flash's decay and its limit of three a second, the scale rule,
//! and finite values over random and hostile parameters.

use blastfield::sim::effects::{
    centre_speed, fireball, flash, flash_time, FIREBALL_GONE, FIREBALL_START,
};
use blastfield::sim::{
    BlastParams, BlastSpec, Field, FragmentShape, Grid, ModelScale, ScaleMode, Simulation, PARAMS,
    REFERENCE_SIZE,
};
use glam::Vec3;

fn plate(c: Vec3) -> FragmentShape {
    let (u, v) = (Vec3::X * 0.01, Vec3::Z * 0.01);
    FragmentShape {
        vertices: vec![c - u - v, c + u - v, c + u + v, c - u + v],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

fn sim_with(params: BlastParams, blasts: &[BlastSpec]) -> Simulation {
    let shapes = [
        plate(Vec3::new(0.3, 0.0, 0.0)),
        plate(Vec3::new(-0.2, 0.1, 0.0)),
    ];
    Simulation::new(params, &shapes, blasts).expect("a simulation")
}

#[test]
fn the_fireballs_heat_is_the_fields_speed_at_the_blast_point() {
    // A fine grid (R = 8 spacings) and no boundary in reach: the field's centre node
    // against the closed form, while the heat is above a tenth.
    let (u, r, a, c, tau) = (100.0f32, 0.2f32, 0.066f32, -7.2f32, 0.002f32);
    let grid = Grid::centred(Vec3::ZERO, 1.0, 81);
    let mut f = Field::new(grid, a, c, tau);
    f.set_sphere(u, r);
    let centre = grid.index(40, 40, 40);
    let mut worst = 0.0f32;
    for step in 1..=150u32 {
        f.step();
        let t = step as f32 * tau;
        let exact = centre_speed(u, r, a, c, true, t);
        if exact < 0.1 * u {
            break;
        }
        worst = worst.max((f.speed()[centre] - exact).abs() / u);
    }
    assert!(
        worst < 0.02,
        "centre speed off the closed form by {worst} of u"
    );
    // Limits: u at t = 0; a = 0 is the pressure term alone; clamped at 0 or not.
    assert_eq!(centre_speed(u, r, a, c, true, 0.0), u);
    assert!((centre_speed(u, r, 0.0, c, true, 2.0) - (u + 2.0 * c)).abs() < 1e-3);
    assert_eq!(centre_speed(u, r, a, c, true, 100.0), 0.0);
    assert!(centre_speed(u, r, a, c, false, 100.0) < 0.0);
}

#[test]
fn the_fireball_grows_with_the_front_to_the_source_radius_then_cools_and_goes() {
    let params = BlastParams::default();
    let delay = 0.05;
    let sim = sim_with(
        params.clone(),
        &[BlastSpec {
            point: Vec3::new(0.0, 0.1, 0.0),
            delay,
        }],
    );
    assert_eq!(fireball(&sim, 0, 0.0), None, "before its detonation");
    let first = fireball(&sim, 0, delay).expect("at the detonation");
    assert!((first.radius - FIREBALL_START * params.radius).abs() < 1e-6);
    assert_eq!(first.heat, 1.0);
    assert_eq!(first.centre, Vec3::new(0.0, 0.1, 0.0));
    let (mut last, mut t, mut gone) = (first, delay, None);
    while t < 20.0 {
        t += 0.005;
        match fireball(&sim, 0, t) {
            Some(b) => {
                assert!(
                    b.radius >= last.radius && b.radius <= params.radius + 1e-6,
                    "{t}: {b:?}"
                );
                assert!(
                    b.heat <= last.heat && b.opacity <= last.opacity + 1e-6,
                    "{t}: {b:?}"
                );
                last = b;
            }
            None => {
                gone = Some(t);
                break;
            }
        }
    }
    let gone = gone.expect("the fireball never went");
    assert!(
        (last.radius - params.radius).abs() < 1e-6,
        "full size before it went"
    );
    assert!(last.heat < FIREBALL_GONE + 0.01);
    // The heat falls as the source diffuses: gone within a few R²/a, not in a frame.
    let diffusion = params.radius * params.radius / params.a;
    assert!(
        gone - delay > 0.1 * diffusion && gone - delay < 5.0 * diffusion,
        "gone after {}",
        gone - delay
    );
}

#[test]
fn the_flash_decays_from_one_and_shows_at_most_three_times_a_second() {
    let params = BlastParams::default();
    let sim = sim_with(params.clone(), &[BlastSpec::at(Vec3::ZERO)]);
    let decay = flash_time(&sim.front(0));
    // The front's travel from R to 2R at the defaults: 0.2 m at 2.4 m/s.
    assert!((decay - 0.2 / 2.4 * 2.0 / 3.0).abs() < 1e-4, "{decay}");
    assert_eq!(flash(&sim, -0.01, 1.0 / 3.0).intensity, 0.0);
    assert_eq!(flash(&sim, 0.0, 1.0 / 3.0).intensity, 1.0);
    let e = flash(&sim, decay, 1.0 / 3.0).intensity;
    assert!((e - (-1.0f32).exp()).abs() < 1e-5, "{e}");
    assert_eq!(
        flash(&sim, 1.0, 1.0 / 3.0).intensity,
        0.0,
        "gone a second later"
    );

    // Six charges 0.1 s apart: the ones within a third of a second of a flash shown add none.
    let blasts: Vec<_> = (0..6)
        .map(|i| BlastSpec {
            point: Vec3::new(i as f32 * 0.1, 0.0, 0.0),
            delay: i as f32 * 0.1,
        })
        .collect();
    let many = sim_with(params, &blasts);
    let onsets = (0..2000)
        .map(|k| k as f32 * 0.0005)
        .filter(|&t| {
            let (a, b) = (
                flash(&many, t - 0.0005, 1.0 / 3.0),
                flash(&many, t, 1.0 / 3.0),
            );
            b.intensity > a.intensity + 0.1
        })
        .count();
    assert_eq!(onsets, 2, "flashes in a second of six charges 0.1 s apart");
    let at = flash(&many, 0.4, 1.0 / 3.0);
    assert_eq!(
        at.point, blasts[4].point,
        "the second flash is the charge at 0.4 s"
    );
    // With no gap each charge flashes.
    let all = (1..6)
        .filter(|&i| {
            flash(&many, i as f32 * 0.1, 0.0).intensity
                > flash(&many, i as f32 * 0.1 - 0.001, 0.0).intensity
        })
        .count();
    assert_eq!(all, 5);
}

#[test]
fn a_model_400_times_larger_has_a_fireball_400_times_larger_lasting_20_times_longer() {
    // The scale rule's effective parameters (relative mode): lengths × k, times × √k.
    let (k, s) = (400.0f32, 20.0f32);
    let at = |k: f32| {
        let scale = ModelScale {
            diagonal: REFERENCE_SIZE * k,
            floor: 0.0,
        };
        let params = scale.effective(&BlastParams::default(), ScaleMode::Relative);
        let shapes = [
            plate(Vec3::new(0.3, 0.0, 0.0) * k),
            plate(Vec3::new(-0.2, 0.1, 0.0) * k),
        ];
        Simulation::with_scale(params, &shapes, &[BlastSpec::at(Vec3::ZERO)], scale).unwrap()
    };
    let (small, large) = (at(1.0), at(k));
    let mut seen = 0;
    for t in [0.0f32, 0.01, 0.05, 0.1, 0.2, 0.4, 0.8] {
        match (fireball(&small, 0, t), fireball(&large, 0, t * s)) {
            (Some(a), Some(b)) => {
                seen += 1;
                assert!(
                    (b.radius / a.radius - k).abs() < 1e-3 * k,
                    "{t}: {a:?} {b:?}"
                );
                assert!((a.heat - b.heat).abs() < 0.01, "{t}: {a:?} {b:?}");
            }
            (None, None) => {}
            other => panic!("{t}: {other:?}"),
        }
        let (fa, fb) = (flash(&small, t, 0.3), flash(&large, t * s, 0.3 * s));
        assert!(
            (fa.intensity - fb.intensity).abs() < 1e-3,
            "{t}: {fa:?} {fb:?}"
        );
    }
    assert!(seen >= 4, "the fireball was seen at {seen} of the times");
}

#[test]
fn random_and_hostile_parameters_give_finite_effects() {
    let mut u = blastfield::math::Uniform::new(0x2545_f491_4f6c_dd1d);
    let mut next = move || u.next_f32();
    let mut built = 0;
    for _ in 0..400 {
        let mut p = BlastParams::default();
        for info in PARAMS {
            let pick = next();
            // In the slider's range, at its ends, or far outside.
            let v = match (next() * 4.0) as u32 {
                0 => info.min,
                1 => info.max,
                2 => info.min + pick * (info.max - info.min),
                _ => (pick - 0.5) * 1e6,
            };
            let _ = p.set(info.name, v); // a value refused leaves the default
        }
        p.grid_nodes = 5;
        let Ok(sim) = Simulation::new(
            p,
            &[plate(Vec3::new(0.3, 0.0, 0.0))],
            &[BlastSpec::at(Vec3::ZERO)],
        ) else {
            continue;
        };
        built += 1;
        for t in [0.0f32, 1e-6, 0.01, 0.3, 10.0, 1e6] {
            if let Some(b) = fireball(&sim, 0, t) {
                assert!(b.radius.is_finite() && b.radius > 0.0, "{b:?}");
                assert!(
                    (0.0..=1.0).contains(&b.heat) && (0.0..=1.0).contains(&b.opacity),
                    "{b:?}"
                );
            }
            let f = flash(&sim, t, 0.3);
            assert!(
                f.point.is_finite() && (0.0..=1.0).contains(&f.intensity),
                "{f:?}"
            );
        }
    }
    assert!(built > 40, "only {built} random sets built a simulation");
}

#[test]
fn a_source_that_never_cools_still_has_its_fireball_go() {
    // a = 0 and c = 0: the field at the blast point stays u for ever.
    let params = BlastParams {
        a: 0.0,
        c: 0.0,
        ..BlastParams::default()
    };
    let sim = sim_with(params, &[BlastSpec::at(Vec3::ZERO)]);
    assert!(fireball(&sim, 0, 0.5).is_some_and(|b| b.heat == 1.0));
    assert_eq!(fireball(&sim, 0, 10.0), None, "still burning 10 s on");
}
