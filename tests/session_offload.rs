//! Loading and cutting elsewhere (the browser's worker) gives the page's session exactly what
//! the same action done in place gives; the packed form survives the trip unchanged and a
//! damaged one is refused with a message, never a panic.

#[path = "common/gltf.rs"]
mod model_support;
#[path = "common/rng.rs"]
mod rng;

use blastfield::bake::BakeOptions;
use blastfield::fracture::{FractureParams, Fractured, SurfaceKind};
use blastfield::model::NoResources;
use blastfield::session::wire::{Packed, WireError};
use blastfield::session::{
    monotonic_ms, run_bake, run_cut, BakeRequest, CutError, CutRequest, CutResult, Cutter, Job,
    Model, Session, Source,
};
use blastfield::sim::Units;
use rng::Rng;

fn teapot() -> Session {
    Session::new(monotonic_ms).expect("the teapot session")
}

/// What the worker does (`Cutter`, as src/web/worker.rs calls it): unpack the request, load
/// and cut, pack the result.
fn worker(request: Packed, file: Option<(&str, &[u8])>) -> Result<Packed, CutError> {
    let (_, model) = CutRequest::unpack(request.clone()).expect("a well-formed request");
    let job = match (file, model) {
        (Some((name, bytes)), _) => Job::Load(Source::Gltf {
            name,
            bytes,
            resources: &NoResources,
        }),
        (None, Some(_)) => Job::Recut,
        (None, None) => Job::Load(Source::Teapot),
    };
    let mut last = -1.0f32;
    let mut progress = |f: f32| {
        assert!(
            (0.0..=1.0).contains(&f) && f >= last,
            "progress {last} → {f}"
        );
        last = f;
    };
    let packed = Cutter::default().cut(0, request, job, monotonic_ms, &mut progress)?;
    assert_eq!(last, 1.0, "progress ends at 1");
    Ok(packed)
}

#[test]
fn the_worker_keeps_each_views_model_for_its_recuts() {
    let s = teapot();
    let mut cutter = Cutter::default();
    let request = s.request_cut(8, 2, false).unwrap();
    let glb = small_box_glb();
    let job = Job::Load(Source::Gltf {
        name: "box.glb",
        bytes: &glb,
        resources: &NoResources,
    });
    cutter
        .cut(3, s.request_load().pack(), job, monotonic_ms, &mut |_| {})
        .unwrap();
    assert!(cutter.has_model(3) && !cutter.has_model(4));
    // A re-cut sent without a model cuts the one kept for its view.
    let packed = cutter
        .cut(3, request.pack(), Job::Recut, monotonic_ms, &mut |_| {})
        .unwrap();
    let cut = CutResult::unpack(packed).unwrap();
    assert!(cut.model.is_none());
    let b = cut.cut_model.bounds;
    assert!(
        b.max.y - b.min.y < 1e-6 && b.max.x - b.min.x > 0.99,
        "the flat grid: {b:?}"
    );
    assert!(cutter.has_model(3));
    // Another view's, or a forgotten one, is an error the page can read.
    let none = cutter.cut(4, request.pack(), Job::Recut, monotonic_ms, &mut |_| {});
    assert!(matches!(none, Err(CutError::NoModel)), "{:?}", none.err());
    cutter.forget(3);
    let gone = cutter.cut(3, request.pack(), Job::Recut, monotonic_ms, &mut |_| {});
    assert!(gone.unwrap_err().to_string().contains("holds no model"));
}

fn same_blast(a: &mut Session, b: &mut Session) {
    assert_eq!(a.fractured(), b.fractured());
    assert_eq!(a.model_info(), b.model_info());
    assert_eq!(a.blast_point(), b.blast_point());
    assert_eq!(a.view().camera, b.view().camera);
    a.detonate();
    b.detonate();
    for _ in 0..30 {
        a.step_once();
        b.step_once();
    }
    assert_eq!(a.scene().sim.state_hash(), b.scene().sim.state_hash());
}

/// A 1 × 1 grid of 1800 triangles: 1 cm across in the centimetres the tests declare.
fn small_box_glb() -> Vec<u8> {
    model_support::grid_glb(30)
}

#[test]
fn a_load_done_elsewhere_equals_the_load_done_in_place() {
    let glb = small_box_glb();
    let mut here = teapot();
    here.set_units(Units::Centimetre).unwrap();
    here.load_gltf("box.glb", &glb, &NoResources).unwrap();

    let mut there = teapot();
    there.set_units(Units::Centimetre).unwrap();
    let request = there.request_load();
    let packed = worker(request.pack(), Some(("box.glb", &glb))).unwrap();
    let result = CutResult::unpack(packed).unwrap();
    let revision = there.revision();
    there.install_cut(&request, result).unwrap();
    assert_eq!(there.revision().model, revision.model + 1);
    assert_eq!(there.revision().cut, revision.cut + 1);
    same_blast(&mut here, &mut there);
}

#[test]
fn a_recut_and_a_unit_change_done_elsewhere_equal_them_done_in_place() {
    let mut here = teapot();
    let mut there = teapot();
    here.set_blast(glam::Vec3::new(0.05, 0.1, 0.0)).unwrap();
    there.set_blast(glam::Vec3::new(0.05, 0.1, 0.0)).unwrap();

    here.set_cut(40, 9, false, true).unwrap();
    let request = there.request_cut(40, 9, false).unwrap();
    let packed = worker(request.pack_with_model(there.model()), None).unwrap();
    there
        .install_cut(&request, CutResult::unpack(packed).unwrap())
        .unwrap();
    assert_eq!(there.revision().model, 0, "a re-cut keeps the model");
    same_blast(&mut here, &mut there);

    here.set_units(Units::Millimetre).unwrap();
    let request = there.request_units(Units::Millimetre);
    let packed = worker(request.pack_with_model(there.model()), None).unwrap();
    there
        .install_cut(&request, CutResult::unpack(packed).unwrap())
        .unwrap();
    assert_eq!(there.settings().units, Units::Millimetre);
    same_blast(&mut here, &mut there);
}

#[test]
fn a_teapot_shown_whole_then_cut_elsewhere_equals_the_teapot_cut_at_once() {
    let mut cut = teapot();
    let mut whole = Session::new_whole(monotonic_ms).unwrap();
    let d = FractureParams::default();
    let seed = u32::try_from(d.seed).unwrap();
    assert!(whole.is_whole() && !cut.is_whole());
    assert!(cut.is_cut_as(d.pieces, seed, false));
    assert!(
        !whole.is_cut_as(d.pieces, seed, false),
        "a whole model asks to be cut"
    );

    // Whole: the outer surface only, in one piece, framed as the cut one will be, so nothing
    // jumps when the cut comes.
    let (w, c) = (whole.fractured(), cut.fractured());
    assert!(w.render.kind.iter().all(|k| *k == SurfaceKind::Outer));
    // Every input triangle is drawn (the cut drops only degenerate ones).
    let outer = |f: &Fractured| {
        let r = &f.render;
        let mut sources: Vec<u32> = (0..r.triangle_source.len())
            .filter(|&t| r.kind[r.indices[3 * t] as usize] == SurfaceKind::Outer)
            .map(|t| r.triangle_source[t])
            .collect();
        sources.sort_unstable();
        sources.dedup();
        sources
    };
    let every: Vec<u32> = (0..whole.model().mesh.triangles.len() as u32).collect();
    assert_eq!(outer(w), every);
    let (kept, dropped) = (outer(c), c.report.degenerate_dropped as usize);
    assert_eq!(kept.len() + dropped, every.len());
    assert_eq!(w.fragments.len(), 1);
    let (a, b) = (whole.view().camera, cut.view().camera);
    assert!((a.target - b.target).length() <= 0.01 * b.distance);
    assert!((a.distance / b.distance - 1.0).abs() <= 0.01);
    assert_eq!(whole.blast_point(), cut.blast_point());
    assert_eq!(whole.model_info().name, cut.model_info().name);

    // It simulates like any scene and stays finite. Its one piece had not moved after 0.3 s
    // (measured), so a detonate() before the cut is in shows nothing.
    whole.detonate();
    while whole.scene().sim.time() < 0.3 {
        whole.step_once();
    }
    let f = whole.scene().sim.fragments();
    assert!(f.position[0].is_finite() && f.velocity[0].is_finite());
    whole.reset();

    // A parameter that needs no new cut keeps it whole; the cut from elsewhere breaks it.
    whole.set_param("u", 90.0).unwrap();
    cut.set_param("u", 90.0).unwrap();
    assert!(whole.is_whole());
    let request = whole.request_load();
    let packed = worker(request.pack(), None).unwrap();
    whole
        .install_cut(&request, CutResult::unpack(packed).unwrap())
        .unwrap();
    assert!(!whole.is_whole() && whole.is_cut_as(d.pieces, seed, false));
    same_blast(&mut cut, &mut whole);

    // In place: a re-cut or the teapot loaded again breaks it too.
    let mut whole = Session::new_whole(monotonic_ms).unwrap();
    whole.set_cut(12, 3, false, true).unwrap();
    assert!(!whole.is_whole() && whole.is_cut_as(12, 3, false));
    let mut whole = Session::new_whole(monotonic_ms).unwrap();
    whole.load_teapot().unwrap();
    assert!(!whole.is_whole());

    // A new unit or thickness before the cut keep it whole (the cut takes them from the
    // settings), and the cut made then equals one made with them from the start.
    let mut whole = Session::new_whole(monotonic_ms).unwrap();
    whole.set_param("thickness", 0.01).unwrap();
    whole.set_units(Units::Centimetre).unwrap();
    assert!(whole.is_whole());
    assert!(whole
        .fractured()
        .render
        .kind
        .iter()
        .all(|k| *k == SurfaceKind::Outer));
    let request = whole.request_load();
    let packed = worker(request.pack(), None).unwrap();
    whole
        .install_cut(&request, CutResult::unpack(packed).unwrap())
        .unwrap();
    let mut cut = teapot();
    cut.set_param("thickness", 0.01).unwrap();
    cut.set_units(Units::Centimetre).unwrap();
    same_blast(&mut cut, &mut whole);
}

#[test]
fn a_new_shell_thickness_cut_elsewhere_equals_it_set_in_place_and_keeps_what_was_set_meanwhile() {
    let mut here = teapot();
    let mut there = teapot();
    // Not a cut parameter: no request, set in place.
    assert_eq!(there.request_param("u", 90.0).unwrap(), None);
    assert!(there.request_param("thickness", -1.0).is_err());
    assert!(there.request_param("no such", 1.0).is_err());

    here.set_param("thickness", 0.012).unwrap();
    let request = there
        .request_param("thickness", 0.012)
        .unwrap()
        .expect("a re-cut");
    let packed = worker(request.pack_with_model(there.model()), None).unwrap();
    there
        .install_cut(&request, CutResult::unpack(packed).unwrap())
        .unwrap();
    assert_eq!(there.param("thickness"), Some(0.012));
    same_blast(&mut here, &mut there);

    // A parameter set while the worker cuts survives the cut's arrival.
    let request = there
        .request_param("thickness", 0.02)
        .unwrap()
        .expect("a re-cut");
    let packed = worker(request.pack_with_model(there.model()), None).unwrap();
    there.set_param("u", 90.0).unwrap();
    there
        .install_cut(&request, CutResult::unpack(packed).unwrap())
        .unwrap();
    here.set_param("thickness", 0.02).unwrap();
    here.set_param("u", 90.0).unwrap();
    assert_eq!(there.param("u"), Some(90.0));
    assert_eq!(there.param("thickness"), Some(0.02));
    same_blast(&mut here, &mut there);
}

#[test]
fn the_packed_forms_round_trip_unchanged() {
    let s = teapot();
    let request = s.request_cut(12, 3, false).unwrap();
    let (back, model) = CutRequest::unpack(request.pack_with_model(s.model())).unwrap();
    assert_eq!(back, request);
    assert_eq!(model.as_ref(), Some(s.model()));
    assert_eq!(CutRequest::unpack(request.pack()).unwrap(), (request, None));

    let request = s.request_load();
    let result = run_cut(&request, Source::Teapot, monotonic_ms, &mut |_| {}).unwrap();
    assert_eq!(CutResult::unpack(result.clone().pack()).unwrap(), result);
    assert_eq!(result.model, Some(Model::teapot()));
}

#[test]
fn a_bad_request_or_file_is_refused_and_the_request_is_checked_before_cutting() {
    let s = teapot();
    assert!(s.request_cut(0, 1, false).is_err());
    assert!(s.request_cut(u32::MAX, 1, false).is_err());
    let request = s.request_load();
    let err = run_cut(
        &request,
        Source::Gltf {
            name: "junk.glb",
            bytes: b"not a model",
            resources: &NoResources,
        },
        monotonic_ms,
        &mut |_| {},
    )
    .unwrap_err();
    assert!(err.to_string().starts_with("junk.glb"), "{err}");
}

fn damage(mut p: Packed, rng: &mut Rng) -> Packed {
    match rng.below(5) {
        0 if !p.meta.is_empty() => {
            let at = rng.below(p.meta.len());
            p.meta[at] ^= 1 << rng.below(8);
        }
        1 => {
            let at = rng.below(p.meta.len());
            p.meta.truncate(at);
        }
        2 if !p.sections.is_empty() => {
            let s = rng.below(p.sections.len());
            let sec = &mut p.sections[s];
            if !sec.is_empty() {
                let at = rng.below(sec.len());
                sec[at] = rng.next() as u32;
            }
        }
        3 if !p.sections.is_empty() => {
            let s = rng.below(p.sections.len());
            let len = p.sections[s].len();
            p.sections[s].truncate(rng.below(len));
        }
        _ => {
            let s = rng.below(p.sections.len());
            if s < p.sections.len() {
                p.sections.remove(s);
            }
        }
    }
    p
}

#[test]
fn damaged_packs_are_refused_or_install_safely() {
    let mut s = teapot();
    s.set_cut(8, 1, false, true).unwrap();
    let request = s.request_cut(8, 2, false).unwrap();
    let good = run_cut(
        &request,
        Source::Model(Box::new(s.model().clone())),
        monotonic_ms,
        &mut |_| {},
    )
    .unwrap()
    .pack();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut refused, mut installed) = (0, 0);
    for _ in 0..600 {
        let mut bad = damage(good.clone(), &mut rng);
        if rng.below(3) == 0 {
            bad = damage(bad, &mut rng);
        }
        match CutResult::unpack(bad) {
            Err(WireError(what)) => {
                assert!(!what.is_empty());
                refused += 1;
            }
            Ok(result) => {
                // A flipped value can still be well formed: it installs (or is refused by
                // the simulation) and the session keeps working.
                let mut t = s.clone();
                if t.install_cut(&request, result).is_ok() {
                    installed += 1;
                }
                t.detonate();
                for i in 0..5 {
                    t.tick(f64::from(i) * 16.7);
                }
                let _ = t.stats();
            }
        }
    }
    assert!(refused > 300, "refused {refused}, installed {installed}");
    let bad_request = damage(request.pack_with_model(s.model()), &mut rng);
    let _ = CutRequest::unpack(bad_request);
}

/// The teapot session, an 8-piece re-cut request of it and that cut, packed.
fn small_recut() -> (Session, CutRequest, Packed) {
    let s = teapot();
    let request = s.request_cut(8, 2, false).unwrap();
    let source = Source::Model(Box::new(s.model().clone()));
    let packed = run_cut(&request, source, monotonic_ms, &mut |_| {})
        .unwrap()
        .pack();
    (s, request, packed)
}

/// The cut's time heads the packed result: a flipped bit that makes it NaN, infinite or
/// negative is refused (the fuzzer found a NaN `cut_ms` reaching the stats).
#[test]
fn a_damaged_cut_time_is_refused_not_shown() {
    let (s, request, good) = small_recut();
    for bit in 0..64 {
        let mut bad = good.clone();
        bad.meta[bit / 8] ^= 1 << (bit % 8);
        let time = f64::from_le_bytes(bad.meta[..8].try_into().unwrap());
        match CutResult::unpack(bad) {
            Ok(r) => {
                assert!(r.cut_ms.is_finite() && r.cut_ms >= 0.0, "bit {bit}: {time}");
                let mut t = s.clone();
                t.install_cut(&request, r).unwrap();
                assert!(t.stats().cut_ms.is_finite());
            }
            Err(e) => assert_eq!(e, WireError("time"), "bit {bit}: {time}"),
        }
    }
}

#[test]
fn a_damaged_start_view_is_refused_or_frames_finitely() {
    // Found by the fuzzer: a flipped bit made the packed start view's distance about 1e38,
    // finite, so it was taken; framing it for a narrow canvas overflowed to infinity.
    let (s, request, good) = small_recut();
    // The time (8 bytes), the bounds (6 × 4), then the camera: target (3 × 4), yaw, pitch,
    // distance, field of view.
    for bit in 8 * 32..8 * 60 {
        let mut bad = good.clone();
        bad.meta[bit / 8] ^= 1 << (bit % 8);
        match CutResult::unpack(bad) {
            Ok(r) => {
                let mut t = s.clone();
                if t.install_cut(&request, r).is_err() {
                    continue;
                }
                for aspect in [7e-6, 1.0, 1e6] {
                    t.set_aspect(aspect);
                    t.frame_model();
                    let cam = &t.view().camera;
                    assert!(
                        cam.eye().is_finite() && cam.distance.is_finite(),
                        "bit {bit}, aspect {aspect}: {cam:?}"
                    );
                }
            }
            Err(e) => assert_eq!(e, WireError("camera"), "bit {bit}"),
        }
    }
}

#[test]
fn a_damaged_blast_point_is_refused_or_lies_in_the_model() {
    // After the camera (28 bytes at 32), the default blast point: 3 × 4 bytes at 60.
    let (s, request, good) = small_recut();
    let bounds = s.scene().bounds;
    for bit in 8 * 60..8 * 72 {
        let mut bad = good.clone();
        bad.meta[bit / 8] ^= 1 << (bit % 8);
        match CutResult::unpack(bad) {
            Ok(r) => {
                let p = r.cut_model.blast_point;
                assert!(
                    p.is_finite() && p.cmpge(bounds.min).all() && p.cmple(bounds.max).all(),
                    "bit {bit}: {p}"
                );
                let mut t = s.clone();
                t.install_cut(&request, r).unwrap();
                // A re-cut keeps the blast the session had; the cut's point is its default.
                assert_eq!(t.scene().default_blast, p, "bit {bit}");
                assert_eq!(t.blast_point(), s.blast_point(), "bit {bit}");
            }
            Err(e) => assert_eq!(e, WireError("blast point"), "bit {bit}"),
        }
    }
}

/// A short bake: 0.4 s at 10 samples per second.
fn short_bake() -> BakeOptions {
    BakeOptions {
        seconds: 0.4,
        fps: 10.0,
        ..Default::default()
    }
}

/// What the worker does with a bake: unpack the request (packed from a borrow, as the page
/// packs it: the same words as the request packed) and bake it.
fn bake_elsewhere(s: &Session, opts: &BakeOptions) -> Vec<u8> {
    let packed = s.pack_bake();
    assert!(packed == s.request_bake().pack(), "packed from a borrow");
    let request = BakeRequest::unpack(packed).expect("a well-formed request");
    let (bytes, _) = run_bake(request, opts).expect("the bake");
    bytes
}

#[test]
fn a_bake_made_elsewhere_is_the_bake_made_in_place_byte_for_byte() {
    let opts = short_bake();
    // The teapot with a new cut, a parameter set in place, the blast moved and the blast
    // under way: the bake starts from the beginning either way.
    let mut s = teapot();
    s.set_cut(12, 3, false, true).unwrap();
    s.set_param("u", 140.0).unwrap();
    let p = s.blast_point() + glam::Vec3::new(0.01, 0.02, 0.0);
    s.set_blast(p).unwrap();
    s.detonate();
    for _ in 0..7 {
        s.step_once();
    }
    let there = bake_elsewhere(&s, &opts);
    let (here, _) = s.bake(&opts).unwrap();
    assert_eq!(there, here, "the teapot");
    assert_eq!(bake_elsewhere(&s, &opts), here, "after the bake in place");

    // A model in centimetres, in relative mode's other half (absolute values).
    let mut m = teapot();
    m.set_units(Units::Centimetre).unwrap();
    m.load_gltf("box.glb", &small_box_glb(), &NoResources)
        .unwrap();
    m.set_mode(blastfield::sim::ScaleMode::Absolute).unwrap();
    let there = bake_elsewhere(&m, &opts);
    assert_eq!(there, m.bake(&opts).unwrap().0, "the box in cm");

    // The teapot shown whole (before its cut).
    let mut w = Session::new_whole(monotonic_ms).unwrap();
    let there = bake_elsewhere(&w, &opts);
    assert_eq!(there, w.bake(&opts).unwrap().0, "the whole teapot");
}

#[test]
fn a_bake_request_out_of_range_or_damaged_is_refused_with_a_message() {
    let mut s = teapot();
    s.set_cut(8, 1, false, true).unwrap();
    for (seconds, fps) in [(0.0, 30.0), (f32::NAN, 30.0), (3.0, 0.0), (1e9, 1e9)] {
        let opts = BakeOptions {
            seconds,
            fps,
            ..Default::default()
        };
        let e = run_bake(s.request_bake(), &opts).unwrap_err().to_string();
        assert!(!e.is_empty());
    }
    let mut far = s.request_bake();
    far.blast = glam::Vec3::splat(f32::NAN);
    assert!(
        BakeRequest::unpack(far.pack()).is_err(),
        "a NaN blast point"
    );

    let good = s.request_bake().pack();
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let opts = BakeOptions {
        seconds: 0.05,
        fps: 20.0,
        ..Default::default()
    };
    let (mut refused, mut baked) = (0, 0);
    for _ in 0..400 {
        match BakeRequest::unpack(damage(good.clone(), &mut rng)) {
            Err(WireError(what)) => {
                assert!(!what.is_empty());
                refused += 1;
            }
            // A flipped value can still be well formed: it bakes or is refused, never panics.
            Ok(request) if baked < 40 => {
                baked += 1;
                let _ = run_bake(request, &opts);
            }
            Ok(_) => {}
        }
    }
    assert!(refused > 200, "refused {refused}, baked {baked}");
}
