//! Fragment kinematics, wake-up, tumbling and whole-simulation behaviour (docs/method.md §4).

use blastfield::sim::fragment::{tumble, MotionLaw};
use blastfield::sim::{
    BlastParams, BlastSpec, Bodies, FragmentShape, FragmentState, PushLaw, Simulation,
};
use glam::{Quat, Vec3};

/// A small square plate (two triangles) centred at `c`, facing `normal`, half size `s`.
fn plate(c: Vec3, normal: Vec3, s: f32) -> FragmentShape {
    let n = normal.normalize();
    let u = n.any_orthonormal_vector() * s;
    let v = n.cross(u);
    FragmentShape {
        vertices: vec![c - u - v, c + u - v, c + u + v, c - u + v],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

fn no_ground() -> BlastParams {
    BlastParams {
        ground_enabled: false,
        ..Default::default()
    }
}

#[test]
fn without_a_field_a_fragment_is_an_exact_projectile() {
    let g = Vec3::new(0.5, -9.81, 0.25);
    let params = BlastParams {
        push_alpha: 0.0,
        drag_k: 0.0,
        torque_b: 0.0,
        gravity: g,
        ..no_ground()
    };
    let start = Vec3::new(0.3, 1.0, 0.0);
    let mut sim = Simulation::new(
        params,
        &[plate(start, Vec3::Y, 0.01)],
        &[BlastSpec::at(Vec3::ZERO)],
    )
    .unwrap();
    let mut woke_at = None;
    for step in 1..=100u32 {
        sim.step();
        let f = sim.fragments();
        if woke_at.is_none() && f.state[0] == FragmentState::Moving {
            woke_at = Some(step);
        }
        if woke_at.is_some() {
            // Constant acceleration is integrated exactly, from the moment the front passed
            // (inside the step): p = p₀ + g t²/2.
            let t = sim.time() - f.wake_time[0];
            let expected = start + 0.5 * g * t * t;
            assert!(
                (f.position[0] - expected).length() < 2e-5,
                "step {step}: {} vs {expected}",
                f.position[0]
            );
            assert!((f.velocity[0] - g * t).length() < 1e-4);
        }
    }
    assert!(woke_at.is_some());
}

#[test]
fn push_laws_follow_their_formulas() {
    let law = MotionLaw {
        alpha: 2.0,
        push: PushLaw::Product,
        drag_k: 0.0,
        gravity: Vec3::ZERO,
    };
    // ∇v = (−3, 0, 4): g = 5, d = (0.6, 0, −0.8); s = 7; area per mass 2 m²/kg.
    let sample = glam::Vec4::new(7.0, -3.0, 0.0, 4.0);
    let a = law.push_accel(2.0, sample);
    assert!((a - Vec3::new(0.6, 0.0, -0.8) * (2.0 * 5.0 * 7.0 * 2.0)).length() < 1e-3);
    let sum = MotionLaw {
        push: PushLaw::Sum,
        ..law
    };
    let a = sum.push_accel(2.0, sample);
    assert!((a - Vec3::new(0.6, 0.0, -0.8) * ((2.0 * 5.0 + 7.0) * 2.0)).length() < 1e-3);
    // No gradient: no push, whatever the speed; a sample that is not finite pushes nothing.
    let flat = glam::Vec4::new(7.0, 0.0, 0.0, 0.0);
    assert_eq!(law.push_accel(2.0, flat), Vec3::ZERO);
    assert_eq!(sum.push_accel(2.0, flat), Vec3::ZERO);
    assert_eq!(law.push_accel(2.0, glam::Vec4::NAN), Vec3::ZERO);
}

#[test]
fn fragments_wake_in_order_of_distance_when_the_front_passes() {
    let params = BlastParams {
        front_speed: 2.0,
        ..no_ground()
    };
    let dists = [0.5f32, 0.12, 0.9, 0.3, 0.7];
    let shapes: Vec<_> = dists
        .iter()
        .enumerate()
        .map(|(i, &d)| {
            let dir = Quat::from_rotation_y(i as f32 * 1.3) * Vec3::X;
            plate(dir * d, dir, 0.01)
        })
        .collect();
    let mut sim = Simulation::new(params.clone(), &shapes, &[BlastSpec::at(Vec3::ZERO)]).unwrap();
    for _ in 0..60 {
        sim.step();
    }
    let f = sim.fragments();
    for (i, &d) in dists.iter().enumerate() {
        // Reached when R + s t ≥ d: woken at the first step whose end time satisfies it.
        let t_reach = ((d - params.radius) / params.front_speed).max(0.0);
        let woke = f.wake_time[i];
        assert!(
            woke >= t_reach - 1e-4 && woke < t_reach + 0.01 + 1e-4,
            "fragment {i}: {woke} vs {t_reach}"
        );
    }
    let mut by_dist: Vec<usize> = (0..dists.len()).collect();
    by_dist.sort_by(|&a, &b| dists[a].total_cmp(&dists[b]));
    for w in by_dist.windows(2) {
        assert!(f.wake_time[w[0]] <= f.wake_time[w[1]]);
    }
}

#[test]
fn tumbling_follows_the_torque_rule_on_a_hand_built_shape() {
    // A plate tilted in the x–y plane, blast at the origin. Its vertices' distances are known.
    let blast = Vec3::ZERO;
    let pts = vec![
        Vec3::new(1.0, 0.0, -0.1),
        Vec3::new(1.0, 0.0, 0.1),
        Vec3::new(1.4, 0.3, 0.1),
        Vec3::new(1.4, 0.3, -0.1),
    ];
    let centre = Vec3::new(1.2, 0.15, 0.0);
    let normal = Vec3::new(-0.6, 0.8, 0.0); // ⟂ to the plate's long edge (0.4, 0.3, 0)
    let b = 3.0;
    let t = tumble(&pts, centre, normal, blast, b);
    let d: Vec<f32> = pts.iter().map(|p| p.length()).collect();
    let (near, far) = (0usize, 2usize); // first minimum and first maximum
    assert!(d[near] <= d[1] && d[far] >= d[3]);
    let l = (pts[far] - pts[near]).length();
    let magnitude = b * (d[far] - d[near]) * l;
    assert!((t.torque.length() - magnitude).abs() < 1e-5 * magnitude.max(1.0));
    // Perpendicular to the line through the two vertices and to the principal normal.
    let line = pts[far] - pts[near];
    assert!(t.torque.dot(line).abs() < 1e-5 && t.torque.dot(normal).abs() < 1e-5);
    // The near vertex moves away from the blast.
    let vel = t.torque.cross(pts[near] - centre);
    assert!(vel.dot(pts[near] - blast) > 0.0);
    // Axes: n1 radial, n2 ⟂ n1 and n_d = n1 × N, rates are projections of T.
    let n1 = centre.normalize();
    let nd = n1.cross(normal).normalize();
    assert!((t.n1 - n1).length() < 1e-6);
    assert!(
        t.n2.dot(n1).abs() < 1e-6
            && t.n2.dot(nd).abs() < 1e-6
            && (t.n2.length() - 1.0).abs() < 1e-6
    );
    assert!((t.r1 - t.torque.dot(n1)).abs() < 1e-6 && (t.r2 - t.torque.dot(t.n2)).abs() < 1e-6);
    assert!((t.omega() - (t.r1 * t.n1 + t.r2 * t.n2)).length() < 1e-6);

    // Face-on fragment: normal parallel to the radial direction; still finite axes.
    let face_on = tumble(&pts, centre, n1, blast, b);
    assert!(face_on.n2.is_finite() && (face_on.n2.length() - 1.0).abs() < 1e-5);
    assert!(face_on.n2.dot(n1).abs() < 1e-5);
    // All vertices equidistant: no torque.
    let ring: Vec<Vec3> = (0..6)
        .map(|i| Quat::from_rotation_y(i as f32) * Vec3::X)
        .collect();
    let still = tumble(
        &ring,
        Vec3::new(0.0, 0.0, 0.0) + Vec3::X * 0.9,
        Vec3::X,
        blast,
        b,
    );
    assert!(still.torque.length() < 1e-5);
    assert!(tumble(&[], centre, normal, blast, b).torque == Vec3::ZERO);
}

#[test]
fn a_ring_around_a_centred_blast_flies_radially_and_nearer_is_faster() {
    // A strong, fast-spreading blast (absolute values, not the teapot's defaults), so that
    // every ring is pushed well clear of the grid's discretisation.
    let params = BlastParams {
        gravity: Vec3::ZERO,
        u: 80.0,
        radius: 0.1,
        a: 0.2,
        c: -15.0,
        front_speed: 4.0,
        push_alpha: 2.0,
        drag_k: 0.5,
        ..no_ground()
    };
    let radii = [0.15f32, 0.22, 0.3];
    let mut shapes = Vec::new();
    for (ring, &r) in radii.iter().enumerate() {
        for i in 0..12 {
            let dir =
                Quat::from_rotation_y(i as f32 * std::f32::consts::TAU / 12.0 + ring as f32 * 0.1)
                    * Vec3::new(1.0, 0.2 * (i % 3) as f32 - 0.2, 0.0).normalize();
            shapes.push(plate(dir * r, dir, 0.02));
        }
    }
    let blast = Vec3::new(0.1, 0.5, -0.2);
    let shapes: Vec<_> = shapes
        .into_iter()
        .map(|s| FragmentShape {
            vertices: s.vertices.iter().map(|v| *v + blast).collect(),
            ..s
        })
        .collect();
    let mut sim = Simulation::new(params, &shapes, &[BlastSpec::at(blast)]).unwrap();
    for _ in 0..25 {
        sim.step();
    }
    let f = sim.fragments();
    let mut mean_speed = [0.0f32; 3];
    for i in 0..f.len() {
        assert_eq!(f.state[i], FragmentState::Moving);
        let radial = (f.rest_centre[i] - blast).normalize();
        let v = f.velocity[i];
        let cos = v.normalize().dot(radial);
        assert!(cos >= 0.99, "fragment {i}: cos {cos}, v {v}");
        mean_speed[i / 12] += v.length() / 12.0;
    }
    println!("ring speeds by radius {radii:?}: {mean_speed:?}");
    assert!(
        mean_speed[0] > mean_speed[1] && mean_speed[1] > mean_speed[2],
        "{mean_speed:?}"
    );
    assert!(
        mean_speed[2] > 0.01,
        "the outer ring did not move: {mean_speed:?}"
    );
}

#[test]
fn fragments_land_bounce_and_come_to_rest_on_the_ground() {
    let shapes: Vec<_> = (0..20)
        .map(|i| {
            plate(
                Quat::from_rotation_y(i as f32) * Vec3::new(0.15, 0.1 + 0.01 * i as f32, 0.0),
                Vec3::Y,
                0.02,
            )
        })
        .collect();
    let mut sim = Simulation::new(
        BlastParams::default(),
        &shapes,
        &[BlastSpec::at(Vec3::new(0.0, 0.1, 0.0))],
    )
    .unwrap();
    for _ in 0..1500 {
        sim.step();
    }
    let f = sim.fragments();
    for i in 0..f.len() {
        let (t, q) = f.transform(i);
        let lowest = f
            .points_of(i)
            .iter()
            .map(|p| (q * *p + t).y)
            .fold(f32::INFINITY, f32::min);
        assert!(lowest > -1e-3, "fragment {i} sank to {lowest}");
        assert_eq!(
            f.state[i],
            FragmentState::Resting,
            "fragment {i} still moving: v {}",
            f.velocity[i]
        );
    }
    assert!(sim.settled(-10.0));
}

#[test]
fn same_inputs_give_bit_identical_state_after_500_steps() {
    let shapes: Vec<_> = (0..86)
        .map(|i| {
            let dir = Quat::from_euler(
                glam::EulerRot::YXZ,
                i as f32 * 0.7,
                (i % 7) as f32 * 0.3 - 0.9,
                0.0,
            ) * Vec3::X;
            plate(dir * (0.1 + 0.002 * i as f32) + Vec3::Y * 0.2, dir, 0.015)
        })
        .collect();
    let run = |params: BlastParams| {
        let mut sim =
            Simulation::new(params, &shapes, &[BlastSpec::at(Vec3::new(0.02, 0.2, 0.0))]).unwrap();
        for _ in 0..500 {
            sim.step();
        }
        sim.state_hash()
    };
    let a = run(BlastParams::default());
    let b = run(BlastParams::default());
    println!("state hash after 500 steps: {a:016x}");
    assert_eq!(a, b);
    assert_ne!(
        a,
        run(BlastParams {
            u: 61.0,
            ..Default::default()
        })
    );
}

/// What a step worker is sent: a simulation made from another's bodies steps as it does.
#[test]
fn a_simulation_made_from_another_s_bodies_steps_bit_for_bit_as_it_does() {
    let shapes = FragmentShape::plate_cloud(120);
    let blasts = [BlastSpec::at(Vec3::new(0.02, 0.0, 0.01))];
    let mut a = Simulation::new(BlastParams::default(), &shapes, &blasts).unwrap();
    let mut b =
        Simulation::from_bodies(BlastParams::default(), a.bodies(), &blasts, a.scale()).unwrap();
    assert_eq!(b.bodies(), Bodies::of_shapes(&shapes));
    for _ in 0..300 {
        a.step();
        b.step();
    }
    assert_eq!(a.state_hash(), b.state_hash());
    assert!(a.fragments().count(FragmentState::Still) < shapes.len());
}

/// Bodies that do not fit together, or hold a non-finite or negative value, are refused with
/// a message (they come from another thread's message), never a panic.
#[test]
fn malformed_bodies_are_refused_in_words() {
    let good = Bodies::of_shapes(&FragmentShape::plate_cloud(5));
    let build = |b: Bodies| {
        Simulation::from_bodies(
            BlastParams::default(),
            b,
            &[BlastSpec::at(Vec3::ZERO)],
            Default::default(),
        )
        .map(|_| ())
        .map_err(|e| e.to_string())
    };
    assert_eq!(build(good.clone()), Ok(()));
    let mut cases: Vec<(Bodies, &str)> = Vec::new();
    let mut b = good.clone();
    b.area.pop();
    cases.push((b, "malformed"));
    let mut b = good.clone();
    b.point_start[2] = 1_000;
    cases.push((b, "malformed"));
    let mut b = good.clone();
    *b.point_start.last_mut().unwrap() += 1;
    cases.push((b, "malformed"));
    let mut b = good.clone();
    b.point_start[0] = 1;
    cases.push((b, "malformed"));
    let mut b = good.clone();
    b.area[3] = -1.0;
    cases.push((b, "fragment 3"));
    let mut b = good.clone();
    b.centre[1].x = f32::NAN;
    cases.push((b, "fragment 1"));
    let mut b = good.clone();
    b.normal[4].z = f32::INFINITY;
    cases.push((b, "fragment 4"));
    let mut b = good;
    b.points[9].y = f32::NAN;
    cases.push((b, "fragment 2"));
    for (b, words) in cases {
        let e = build(b).unwrap_err();
        assert!(e.contains(words), "{e}");
    }
}

#[test]
fn advance_takes_fixed_steps_carries_the_remainder_and_caps() {
    let mut sim = Simulation::new(
        BlastParams::default(),
        &[plate(Vec3::X * 0.2, Vec3::X, 0.01)],
        &[BlastSpec::at(Vec3::ZERO)],
    )
    .unwrap();
    assert_eq!(sim.advance(0.016), 1);
    assert_eq!(sim.advance(0.016), 2); // 0.006 carried + 0.016 = 0.022
    assert_eq!(sim.advance(5.0), 8); // capped at max_steps_per_advance, the excess dropped
    assert_eq!(sim.advance(0.004), 0);
    assert_eq!(sim.advance(f32::NAN), 0);
    assert_eq!(sim.advance(-1.0), 0);
    assert_eq!(sim.steps(), 11);
    sim.reset();
    assert_eq!(sim.steps(), 0);
    assert_eq!(sim.fragments().state[0], FragmentState::Still);
}

#[test]
fn two_blasts_sum_their_pushes_and_a_delay_holds_the_second_back() {
    let shapes = vec![plate(Vec3::new(0.0, 0.5, 0.0), Vec3::X, 0.02)];
    let params = BlastParams {
        gravity: Vec3::ZERO,
        ..no_ground()
    };
    let left = BlastSpec::at(Vec3::new(-0.12, 0.5, 0.0));
    let right = BlastSpec::at(Vec3::new(0.12, 0.5, 0.0));
    let run = |blasts: &[BlastSpec]| {
        let mut sim = Simulation::new(params.clone(), &shapes, blasts).unwrap();
        for _ in 0..20 {
            sim.step();
        }
        sim.fragments().velocity[0]
    };
    let one = run(&[left]);
    assert!(one.x > 0.1, "pushed away from the left blast: {one}");
    let both = run(&[left, right]);
    // Mirror-image blasts cancel up to round-off, which the two grids do not share exactly.
    assert!(
        both.length() < 0.02 * one.x,
        "symmetric blasts cancel: {both} vs {one}"
    );
    let late = run(&[
        left,
        BlastSpec {
            delay: 10.0,
            ..right
        },
    ]);
    assert!(
        (late - one).length() < 1e-6,
        "a delayed blast does nothing yet: {late} vs {one}"
    );
}

#[test]
fn bad_input_is_an_error_with_a_message() {
    let shape = plate(Vec3::X, Vec3::X, 0.1);
    let bad_params = BlastParams {
        tau: f32::NAN,
        ..Default::default()
    };
    let e = Simulation::new(
        bad_params,
        std::slice::from_ref(&shape),
        &[BlastSpec::at(Vec3::ZERO)],
    )
    .unwrap_err();
    assert!(e.to_string().contains("tau"), "{e}");
    assert!(
        Simulation::new(BlastParams::default(), std::slice::from_ref(&shape), &[])
            .unwrap_err()
            .to_string()
            .contains("blast")
    );
    let e = Simulation::new(
        BlastParams::default(),
        std::slice::from_ref(&shape),
        &[BlastSpec::at(Vec3::NAN)],
    )
    .unwrap_err();
    assert!(e.to_string().contains("blast 0"), "{e}");
    let mut nan = shape;
    nan.vertices[2].y = f32::INFINITY;
    let e =
        Simulation::new(BlastParams::default(), &[nan], &[BlastSpec::at(Vec3::ZERO)]).unwrap_err();
    assert!(e.to_string().contains("fragment 0"), "{e}");
    // No fragments at all is fine: the field still runs.
    let mut sim =
        Simulation::new(BlastParams::default(), &[], &[BlastSpec::at(Vec3::ZERO)]).unwrap();
    sim.step();
    assert!(sim.field(0).max_speed() > 0.0);
}

#[test]
fn the_simulation_integrates_drag_exactly_at_any_step() {
    // A fragment thrown by nothing but its initial speed: v(t) = v₀ / (1 + (k/m) v₀ t) with
    // m per unit area = thickness × density. The exact drag factor has no step error at all,
    // and even a drag that would make an explicit step overshoot (k/m · v₀ · τ = 40) is
    // stable.
    for (k, tau) in [(0.5f32, 0.01f32), (0.5, 0.0025), (2000.0, 0.01)] {
        let params = BlastParams {
            u: 1e-6,
            push_alpha: 0.0,
            torque_b: 0.0,
            drag_k: k,
            gravity: Vec3::ZERO,
            front_speed: 1e4,
            tau,
            ..no_ground()
        };
        let mut sim = Simulation::new(
            params.clone(),
            &[plate(Vec3::new(0.3, 0.0, 0.0), Vec3::Y, 0.05)],
            &[BlastSpec::at(Vec3::ZERO)],
        )
        .unwrap();
        sim.step(); // wakes it
        let v0 = 20.0f32;
        let beta = k / (params.thickness * params.density);
        // Give it a speed and let it coast.
        let mut state = sim;
        state.set_velocity(0, Vec3::new(v0, 0.0, 0.0));
        let t0 = state.time();
        for _ in 0..(0.5 / tau).round() as u32 {
            state.step();
        }
        let t = state.time() - t0;
        let exact = v0 / (1.0 + beta * v0 * t);
        let got = state.fragments().velocity[0].x;
        assert!(
            ((got - exact) / exact).abs() < 2e-3,
            "k {k}, τ {tau}: {got} vs {exact}"
        );
    }
}

#[test]
fn the_launch_does_not_depend_on_the_step() {
    // Plates around a blast: their speeds 0.2 s after detonation at τ = 10 ms and 2.5 ms.
    let shapes: Vec<_> = (0..24)
        .map(|i| {
            let dir = Quat::from_rotation_y(i as f32 * 0.7) * Vec3::new(1.0, 0.3, 0.0).normalize();
            plate(dir * (0.08 + 0.01 * (i % 5) as f32), dir, 0.02)
        })
        .collect();
    let run = |tau: f32| {
        let params = BlastParams { tau, ..no_ground() };
        let mut sim = Simulation::new(params, &shapes, &[BlastSpec::at(Vec3::ZERO)]).unwrap();
        while sim.time() < 0.2 - 1e-4 {
            sim.step();
        }
        sim.fragments().velocity.clone()
    };
    let (coarse, fine) = (run(0.01), run(0.0025));
    for (i, (a, b)) in coarse.iter().zip(&fine).enumerate() {
        let rel = (*a - *b).length() / b.length().max(1e-3);
        assert!(rel < 0.05, "fragment {i}: {a} vs {b} ({rel})");
    }
}

#[test]
fn a_checkpoint_restored_steps_on_bit_for_bit_as_the_run_it_was_taken_from() {
    // Three plates, two blasts (one delayed past the checkpoint), the ground: the checkpoint
    // falls while some pieces are still, some moving, the second front not yet off.
    let shapes: Vec<_> = (0..24)
        .map(|i| {
            let dir = Quat::from_rotation_y(i as f32 * 0.9) * Vec3::X;
            plate(dir * (0.05 + 0.02 * i as f32) + Vec3::Y * 0.2, dir, 0.015)
        })
        .collect();
    let blasts = [
        BlastSpec::at(Vec3::new(0.0, 0.2, 0.0)),
        BlastSpec {
            point: Vec3::new(0.3, 0.1, 0.0),
            delay: 0.2,
        },
    ];
    let fresh = Simulation::new(BlastParams::default(), &shapes, &blasts).unwrap();
    let mut run = fresh.clone();
    for _ in 0..7 {
        run.step();
    }
    let f = run.fragments();
    assert!(f.count(FragmentState::Still) > 0 && f.count(FragmentState::Moving) > 0);
    let checkpoint = run.checkpoint();
    let mut resumed = fresh.clone();
    resumed.restore(&checkpoint).unwrap();
    assert_eq!(resumed.state_hash(), run.state_hash());
    assert_eq!(resumed.time().to_bits(), run.time().to_bits());
    for _ in 0..80 {
        run.step();
        resumed.step();
    }
    assert_eq!(resumed.state_hash(), run.state_hash(), "the runs parted");

    // A checkpoint of another simulation is refused, and changes nothing.
    let before = resumed.state_hash();
    let other = Simulation::new(BlastParams::default(), &shapes[..5], &blasts).unwrap();
    let e = resumed.restore(&other.checkpoint()).unwrap_err();
    assert!(e.contains("fragments"), "{e}");
    let mut bad = run.checkpoint();
    bad.speeds.pop();
    assert!(resumed.restore(&bad).unwrap_err().contains("fields"));
    let mut bad = run.checkpoint();
    bad.position[3].x = f32::NAN;
    assert!(resumed.restore(&bad).unwrap_err().contains("non-finite"));
    assert_eq!(resumed.state_hash(), before);
}
