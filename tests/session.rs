//! A `Session` driven through what the page does: load, re-cut, set parameters, place,
//! detonate, play, reset, bake — natively, with no GPU and no browser.

use blastfield::bake::BakeOptions;
use blastfield::model::NoResources;
use blastfield::scene::Scene;
use blastfield::session::{monotonic_ms, Model, Playback, Session, SessionError};
use blastfield::sim::{ScaleMode, Units};
use blastfield::view::Toggle;
use glam::Vec3;

fn teapot() -> Session {
    Session::new(monotonic_ms).expect("the teapot session")
}

/// Plays `seconds` of real time at 60 frames per second, as requestAnimationFrame would.
fn play(s: &mut Session, seconds: f64) {
    let frames = (seconds * 60.0).round() as u32;
    for i in 0..=frames {
        s.tick(f64::from(i) * 1000.0 / 60.0);
    }
}

#[test]
fn a_new_session_is_the_teapot_waiting_for_its_blast() {
    let s = teapot();
    let info = s.model_info();
    assert_eq!(info.name, "Utah teapot (built in)");
    assert_eq!(info.requested, 86);
    assert!(info.fragments >= 86, "{info:?}");
    assert!(!info.texture);
    let st = s.stats();
    assert!(!st.detonated && !st.settled);
    assert_eq!(st.fragments, info.fragments);
    assert_eq!(st.time, 0.0);
    assert_eq!(st.mode, "relative");
    assert_eq!(st.units, "m");
    // The default blast point is inside the model's bounds.
    let b = s.scene().bounds;
    let p = s.blast_point();
    assert!(
        p.cmpge(b.min).all() && p.cmple(b.max).all(),
        "{p} not in {b:?}"
    );
}

#[test]
fn the_session_runs_the_same_blast_as_the_scene_the_command_line_builds() {
    let mut s = teapot();
    let mut scene = Scene::with_defaults(&blastfield::model::teapot_default()).unwrap();
    s.detonate();
    for _ in 0..40 {
        s.step_once();
        scene.sim.step();
    }
    assert_eq!(s.scene().sim.state_hash(), scene.sim.state_hash());
}

#[test]
fn detonate_play_pause_and_reset() {
    let mut s = teapot();
    play(&mut s, 0.2);
    assert_eq!(
        s.scene().sim.time(),
        0.0,
        "nothing moves before the detonation"
    );
    s.detonate();
    play(&mut s, 0.5);
    let t = s.scene().sim.time();
    let expected = 0.5 * s.time_scale();
    assert!(
        (t - expected).abs() <= 2.0 * s.scene().sim.params().tau,
        "{t} vs {expected}"
    );
    assert!(s.stats().moving > 0);
    s.set_paused(true);
    play(&mut s, 0.3);
    assert_eq!(s.scene().sim.time(), t, "paused");
    s.step_once();
    assert!(s.scene().sim.time() > t, "a step while paused");
    s.reset();
    assert_eq!(s.scene().sim.time(), 0.0);
    assert!(!s.run().detonated);
    // Detonating again starts from the beginning.
    s.detonate();
    s.step_once();
    let once = s.scene().sim.state_hash();
    s.detonate();
    s.step_once();
    assert_eq!(s.scene().sim.state_hash(), once);
}

#[test]
fn playback_follows_the_model_until_a_rate_is_set() {
    let mut s = teapot();
    assert_eq!(s.run().playback, Playback::ModelTime);
    assert_eq!(s.time_scale(), s.scene().scale.time_scale());
    s.set_time_scale(0.25).unwrap();
    assert_eq!(s.time_scale(), 0.25);
    for bad in [0.0, -1.0, f32::NAN, f32::INFINITY, 1e5] {
        assert!(
            matches!(s.set_time_scale(bad), Err(SessionError::TimeScale(_))),
            "{bad}"
        );
        assert_eq!(s.time_scale(), 0.25, "a refused rate changes nothing");
    }
    s.follow_model_time();
    assert_eq!(s.run().playback, Playback::ModelTime);
}

#[test]
fn a_long_frame_does_not_jump_the_blast_ahead() {
    let mut s = teapot();
    s.set_time_scale(1.0).unwrap();
    s.detonate();
    s.tick(0.0);
    s.tick(5000.0); // five seconds in the background
    assert!(
        s.scene().sim.time() <= 0.1 + 1e-4,
        "{}",
        s.scene().sim.time()
    );
}

#[test]
fn a_blast_comes_to_rest() {
    let mut s = teapot();
    s.set_time_scale(1.0).unwrap();
    s.detonate();
    let mut now = 0.0;
    while !s.settled() && s.scene().sim.time() < 30.0 {
        now += 100.0;
        s.tick(now);
    }
    assert!(s.settled(), "still moving at {} s", s.scene().sim.time());
    assert!(s.stats().settled);
}

#[test]
fn recut_now_or_for_the_next_model() {
    let mut s = teapot();
    let before = s.revision();
    s.set_cut(40, 7, false, true).unwrap();
    assert_eq!(s.model_info().requested, 40);
    assert_eq!(s.revision().model, before.model);
    assert!(s.revision().cut > before.cut);

    // Refused counts change nothing.
    let rev = s.revision();
    for (pieces, recut) in [(0, true), (0, false), (200_000, false), (200_000, true)] {
        assert!(s.set_cut(pieces, 1, false, recut).is_err(), "{pieces}");
        assert_eq!(s.revision(), rev);
        assert_eq!(s.model_info().requested, 40);
    }

    // Without re-cutting, the next model gets the cut.
    s.set_cut(20, 1, false, false).unwrap();
    assert_eq!(s.model_info().requested, 40);
    s.load_teapot().unwrap();
    assert_eq!(s.model_info().requested, 20);
    assert!(s.revision().model > rev.model);
}

#[test]
fn a_bad_file_leaves_the_loaded_model_running() {
    let mut s = teapot();
    s.detonate();
    s.step_once();
    let (info, rev, hash) = (s.model_info(), s.revision(), s.scene().sim.state_hash());
    for bytes in [
        &b""[..],
        b"glTF\x02\0\0\0",
        b"{\"asset\":{\"version\":\"2.0\"}}",
        b"\xff\xfe",
    ] {
        let e = s.load_gltf("broken.glb", bytes, &NoResources).unwrap_err();
        assert!(e.to_string().starts_with("broken.glb: "), "{e}");
        assert_eq!(s.model_info(), info);
        assert_eq!(s.revision(), rev);
        assert_eq!(s.scene().sim.state_hash(), hash);
        assert!(s.run().detonated);
    }
}

#[test]
fn parameters_reset_the_blast_and_a_refused_one_changes_nothing() {
    let mut s = teapot();
    let rev = s.revision();
    s.detonate();
    s.set_param("u", 150.0).unwrap();
    assert_eq!(s.param("u"), Some(150.0));
    assert!(!s.run().detonated, "a new parameter resets the blast");
    assert_eq!(s.revision(), rev, "u does not need a new cut");

    let e = s.set_param("u", -5.0).unwrap_err();
    assert!(e.to_string().contains("`u`"), "{e}");
    assert_eq!(s.param("u"), Some(150.0));
    assert!(s.set_param("no_such_parameter", 1.0).is_err());

    // The shell thickness is the cut's: it re-cuts.
    s.set_param("thickness", 0.008).unwrap();
    assert!(s.revision().cut > rev.cut);
    assert_eq!(s.effective_param("thickness"), Some(0.008));
}

#[test]
fn switching_mode_keeps_the_blast() {
    let mut s = teapot();
    s.set_units(Units::Centimetre).unwrap(); // a 4 mm teapot: relative values scale
    let effective = s.scene().sim.params().clone();
    let u_rel = s.param("u").unwrap();
    s.set_mode(ScaleMode::Absolute).unwrap();
    assert_eq!(s.settings().mode, ScaleMode::Absolute);
    assert_ne!(s.param("u").unwrap(), u_rel, "the value is converted");
    let after = s.scene().sim.params();
    for name in ["u", "radius", "tau", "drag_k", "thickness"] {
        let (a, b) = (effective.get(name).unwrap(), after.get(name).unwrap());
        assert!(
            (a - b).abs() <= 1e-5 * a.abs().max(1e-12),
            "{name}: {a} vs {b}"
        );
    }
}

#[test]
fn units_rescale_the_model_and_its_blast() {
    let mut s = teapot();
    let d = s.scene().scale.diagonal;
    s.set_toggle(Toggle::Cracks, false);
    s.set_units(Units::Centimetre).unwrap();
    assert!((s.scene().scale.diagonal - 0.01 * d).abs() < 1e-6 * d);
    assert!((s.scene().scale.time_scale() - 0.1).abs() < 1e-3);
    let b = s.scene().bounds;
    let p = s.blast_point();
    assert!(
        p.cmpge(b.min).all() && p.cmple(b.max).all(),
        "the blast moves with the model"
    );
    assert!(
        !s.view().is_on(Toggle::Cracks),
        "a switched-off option stays off"
    );
    assert_eq!(s.stats().units, "cm");
}

#[test]
fn picking_places_the_blast_inside_the_model() {
    let mut s = teapot();
    s.set_aspect(16.0 / 9.0);
    s.frame_model();
    let (w, h) = (1600.0, 900.0);
    let target = s.view().camera.target;
    // The start view centres on the model: a ray through the middle hits it.
    let mut hit = None;
    for dy in [0.0, 40.0, -40.0, 80.0] {
        hit = hit.or_else(|| s.pick(w / 2.0, h / 2.0 + dy, w, h));
    }
    let p = hit.expect("a ray near the middle hits the teapot");
    assert_eq!(s.blast_point(), p);
    let b = s.scene().bounds;
    let slack = Vec3::splat(0.05 * b.radius());
    assert!(
        p.cmpge(b.min - slack).all() && p.cmple(b.max + slack).all(),
        "{p}"
    );
    // A corner sees only the background: no hit, the blast stays.
    assert_eq!(s.pick(1.0, 1.0, w, h), None);
    assert_eq!(s.pick(5.0, 5.0, 0.0, h), None);
    assert_eq!(s.blast_point(), p);
    assert_eq!(s.view().camera.target, target);
}

#[test]
fn blast_points_must_be_finite() {
    let mut s = teapot();
    let p = s.blast_point();
    for bad in [Vec3::NAN, Vec3::new(0.0, f32::INFINITY, 0.0)] {
        assert_eq!(s.set_blast(bad), Err(SessionError::BlastPoint));
    }
    assert_eq!(s.blast_point(), p);
    s.set_blast(p + Vec3::X * 0.01).unwrap();
    assert_eq!(s.blast_point(), p + Vec3::X * 0.01);
}

#[test]
fn baking_gives_a_glb_and_resets_the_view() {
    let mut s = teapot();
    s.set_cut(20, 1, false, true).unwrap();
    s.detonate();
    s.step_once();
    let opts = BakeOptions {
        seconds: 0.5,
        fps: 10.0,
        ..Default::default()
    };
    let (bytes, stats) = s.bake(&opts).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    assert_eq!(stats.nodes, s.fractured().fragments.len());
    assert!(!s.run().detonated);
    assert_eq!(s.scene().sim.time(), 0.0);
    let bad = BakeOptions {
        seconds: -1.0,
        ..Default::default()
    };
    assert!(matches!(s.bake(&bad), Err(SessionError::Bake(_))));
}

#[test]
fn the_speed_profile_spans_the_grid() {
    let mut s = teapot();
    let v = s.speed_profile(64);
    assert_eq!(v.len(), 64);
    assert!(v[0] > 0.0, "the initial sphere at the blast point");
    assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0));
    assert_eq!(s.speed_profile(0).len(), 2);
    assert_eq!(s.speed_profile(100_000).len(), 1024);
    assert!(s.grid_extent() > 0.0);
    s.detonate();
    s.step_once();
    assert!(s.speed_profile(8).iter().all(|x| x.is_finite()));
}

#[test]
fn a_model_loaded_from_bytes_keeps_its_name_and_warnings() {
    let mut s = teapot();
    let glb = blastfield::bake::bake_glb(
        &mut Scene::with_defaults(&blastfield::model::teapot_default()).unwrap(),
        &BakeOptions {
            seconds: 0.2,
            fps: 10.0,
            ..Default::default()
        },
    )
    .unwrap();
    let info = s.load_gltf("baked.glb", &glb, &NoResources).unwrap();
    assert_eq!(info.name, "baked.glb");
    assert!(info.triangles > 0);
    assert_eq!(s.model().name, "baked.glb");
    let m = Model::from_gltf("x.glb", &glb, &NoResources).unwrap();
    assert_eq!(m.mesh.triangles.len() as u32, info.triangles);
}

#[test]
fn a_paused_clock_resumes_where_it_stood() {
    let mut s = teapot();
    s.set_time_scale(1.0).unwrap();
    s.detonate();
    play(&mut s, 0.25);
    let t = s.scene().sim.time();
    s.pause_clock();
    s.tick(60_000.0); // the first frame after a minute without drawing
    assert_eq!(s.scene().sim.time(), t);
    s.tick(60_000.0 + 1000.0 / 60.0);
    assert!(s.scene().sim.time() > t);
}

#[test]
fn with_the_gpu_solver_the_clock_asks_the_view_for_steps_and_checkpoints_come_back() {
    use blastfield::session::Solver;
    // The "GPU" here is a copy of the simulation stepped on the CPU: what the session does
    // with the steps and the checkpoints is the point, not where they run.
    let mut s = teapot();
    let mut reference = teapot();
    s.set_solver(Solver::Gpu);
    assert_eq!(s.solver(), Solver::Gpu);
    s.detonate();
    reference.detonate();
    let mut copy = s.scene().sim.clone();
    let base = copy.generation();
    let mut asked = 0;
    for frame in 0..=30 {
        let now = f64::from(frame) * 1000.0 / 60.0;
        let steps = s.tick(now);
        reference.tick(now);
        assert_eq!(s.take_remote_steps(), steps);
        assert_eq!(s.take_remote_steps(), 0, "steps are handed over once");
        for _ in 0..steps {
            copy.step();
        }
        asked += u64::from(steps);
        s.remote_stepped_to(base, copy.steps());
    }
    assert!(asked > 10, "the clock asked for {asked} steps");
    // The session's own simulation has not moved; the time shown is the copy's.
    assert_eq!(s.scene().sim.steps(), 0);
    assert_eq!(s.shown_steps(), asked);
    assert_eq!(s.stats().time, reference.stats().time);
    assert_eq!(s.stats().solver, "gpu");
    // A checkpoint puts the copy's state into the session.
    s.install_checkpoint(&copy.checkpoint()).unwrap();
    assert_eq!(s.scene().sim.state_hash(), copy.state_hash());
    assert_eq!(
        s.scene().sim.state_hash(),
        reference.scene().sim.state_hash()
    );
    // The copy runs on; then the device is lost: the CPU replays to the copy's step.
    let base = s.scene().sim.generation();
    for _ in 0..7 {
        copy.step();
    }
    s.remote_stepped_to(base, copy.steps());
    s.catch_up();
    assert_eq!(s.scene().sim.state_hash(), copy.state_hash());
    // A checkpoint of another simulation is refused and changes nothing.
    let other = Session::new(monotonic_ms).unwrap();
    let mut wrong = other.scene().sim.checkpoint();
    wrong.speeds.clear();
    let before = s.scene().sim.state_hash();
    let e = s.install_checkpoint(&wrong).unwrap_err();
    assert!(e.to_string().contains("state handed back"), "{e}");
    assert_eq!(s.scene().sim.state_hash(), before);
    // After a reset the copy no longer follows: its steps are not the time shown, and
    // handing the blast to the CPU replays nothing.
    let stale = s.scene().sim.generation();
    s.reset();
    s.remote_stepped_to(stale, 500);
    assert_eq!(s.shown_steps(), 0);
    s.set_solver(Solver::Cpu);
    assert_eq!(s.scene().sim.steps(), 0);
    // Back on the CPU, the clock steps the session's own simulation again.
    s.detonate();
    s.tick(1000.0);
    s.tick(1100.0);
    assert!(s.scene().sim.steps() > 0);
    assert_eq!(s.take_remote_steps(), 0);
    assert_eq!(s.stats().solver, "cpu");
}

#[test]
fn gpu_steps_asked_for_are_dropped_by_a_reset_and_kept_by_a_switch_to_the_cpu() {
    use blastfield::session::Solver;
    let mut s = teapot();
    s.set_solver(Solver::Gpu);
    s.detonate();
    s.set_paused(true);
    // Asked for, then the blast reset before the view took them: nothing is run.
    s.step_once();
    s.step_once();
    s.reset();
    assert_eq!(
        s.take_remote_steps(),
        0,
        "steps of the blast before the reset"
    );
    // Asked for and not run yet when the blast goes to the CPU: the CPU runs them, after
    // replaying what the GPU had run (here 3 steps, reported by the view).
    let mut copy = s.scene().sim.clone();
    let base = copy.generation();
    for _ in 0..3 {
        s.step_once();
    }
    assert_eq!(s.take_remote_steps(), 3);
    for _ in 0..3 {
        copy.step();
    }
    s.remote_stepped_to(base, copy.steps());
    s.step_once();
    s.step_once();
    s.set_solver(Solver::Cpu);
    assert_eq!(s.scene().sim.steps(), 5);
    copy.step();
    copy.step();
    assert_eq!(s.scene().sim.state_hash(), copy.state_hash());
    // A checkpoint keeps the steps asked for: they are still this blast's.
    s.set_solver(Solver::Gpu);
    s.step_once();
    let checkpoint = s.scene().sim.checkpoint();
    s.install_checkpoint(&checkpoint).unwrap();
    assert_eq!(s.take_remote_steps(), 1);
}
