//! The blast stepped in a worker (`session::Relay` on the page, `session::StepServer` in the
//! worker), with the messages handed over in place: the page's session steps nothing itself
//! and shows the same blast, bit for bit, as a session stepping in place; replies made for an
//! older copy are dropped; a worker lost mid-blast is replaced by a replay that goes on as it
//! would have; damaged messages are refused, never a panic.

use std::ops::Range;

use blastfield::view::Toggle;

use blastfield::session::wire::Packed;
use blastfield::session::{
    monotonic_ms, Relay, Session, Solver, StepServer, MAX_IN_FLIGHT, WHOLE_FRAMES,
};

fn teapot() -> Session {
    Session::new(monotonic_ms).expect("the teapot session")
}

/// The `requestAnimationFrame` time of frame `f` at 60 frames per second (ms).
fn at(f: u32) -> f64 {
    f64::from(f) * 1000.0 / 60.0
}

/// A page session stepping in a worker, the worker, with replies held back `lag` frames (as
/// a busy worker would), and a reference session that steps the same blast in place.
struct Pair {
    page: Session,
    relay: Relay,
    server: StepServer,
    reference: Session,
    /// Replies on their way, with the frame they arrive in.
    on_the_way: Vec<(u32, Packed)>,
    frame: u32,
    lag: u32,
    /// The last frame time played (ms).
    now: f64,
    /// Replies that carried the fields (a whole state).
    whole_replies: u32,
}

impl Pair {
    fn new(lag: u32) -> Self {
        let reference = teapot();
        let mut page = reference.clone();
        page.set_solver(Solver::Worker);
        Self {
            page,
            relay: Relay::new(),
            server: StepServer::new(),
            reference,
            on_the_way: Vec::new(),
            frame: 0,
            lag,
            now: 0.0,
            whole_replies: 0,
        }
    }

    /// The same action on the page and on the reference.
    fn both(&mut self, action: impl Fn(&mut Session)) {
        action(&mut self.page);
        action(&mut self.reference);
    }

    /// One animation frame of the page at `now` ms: replies due now are installed, the clock
    /// ticks, the requests go to the worker.
    fn page_frame(&mut self, now: f64) {
        self.frame += 1;
        self.now = now;
        let (due, later): (Vec<_>, Vec<_>) = std::mem::take(&mut self.on_the_way)
            .into_iter()
            .partition(|(at, _)| *at <= self.frame);
        self.on_the_way = later;
        for (_, reply) in due {
            self.relay.receive(&mut self.page, reply).unwrap();
        }
        self.page.tick(now);
        self.relay.frame(&mut self.page, now);
        for m in self.relay.take_outbox() {
            if let Some(reply) = self.server.handle(m, monotonic_ms).unwrap() {
                // A whole state carries the field's nodes besides the fragments' motion (the
                // last section is the smoke and dust).
                let state = &reply.sections[..reply.sections.len() - 1];
                let words: usize = state.iter().map(Vec::len).sum();
                let nodes = self.page.scene().sim.field(0).grid().len();
                self.whole_replies += u32::from(words >= nodes);
                self.on_the_way.push((self.frame + self.lag, reply));
            }
        }
    }

    /// Frames `frames` on the page and on the reference.
    fn play(&mut self, frames: Range<u32>) {
        for f in frames {
            self.page_frame(at(f));
            self.reference.tick(at(f));
        }
    }

    /// Frames until every reply is in, the clock stopped where it stood.
    fn drain(&mut self) {
        for _ in 0..(self.lag + 3) * 2 {
            self.page_frame(self.now);
        }
    }

    /// Pauses both, lets every reply in (the last is whole), and checks that the page shows
    /// the reference's blast, fields and all, bit for bit.
    fn settle_and_compare(&mut self, what: &str) {
        self.both(|s| s.set_paused(true));
        self.drain();
        self.assert_same(what);
    }

    fn assert_same(&self, what: &str) {
        let (page, reference) = (&self.page.scene().sim, &self.reference.scene().sim);
        assert_eq!(page.steps(), reference.steps(), "{what}");
        assert_eq!(page.state_hash(), reference.state_hash(), "{what}");
    }
}

#[test]
fn the_page_steps_nothing_and_shows_the_blast_a_session_steps_in_place() {
    for lag in [0, 1, 3] {
        let mut pair = Pair::new(lag);
        pair.both(Session::detonate);
        pair.play(0..40);
        pair.settle_and_compare(&format!("lag {lag}"));
        let stats = pair.page.stats();
        assert_eq!(stats.steps_here, 0, "lag {lag}: the page stepped");
        assert_eq!(stats.solver_thread, "worker");
        assert_eq!(stats.solver, "cpu");
        assert!(pair.page.scene().sim.steps() > 20, "lag {lag}");
        assert_eq!(stats.moving, pair.reference.stats().moving);
        assert!(stats.moving > 0);
        assert_eq!(stats.time, pair.reference.stats().time);
        assert_eq!(stats.state_time, stats.time);
        // A step asked for shows in the time at once; the state follows with the reply.
        pair.page.step_once();
        let asked = pair.page.stats();
        assert!(asked.time > stats.time, "lag {lag}");
        assert_eq!(asked.state_time, stats.time);
        pair.drain();
        assert_eq!(pair.page.stats().state_time, asked.time);
    }
}

#[test]
fn at_most_a_few_requests_are_out_and_the_steps_of_a_slow_worker_wait_in_the_session() {
    let mut pair = Pair::new(20);
    pair.both(Session::detonate);
    for f in 0..10 {
        pair.play(f..f + 1);
        assert!(pair.on_the_way.len() <= MAX_IN_FLIGHT as usize);
    }
    pair.settle_and_compare("a worker 20 frames late");
}

#[test]
fn a_reset_or_a_new_blast_point_mid_blast_drops_the_replies_on_their_way() {
    let mut pair = Pair::new(2);
    pair.both(Session::detonate);
    pair.play(0..20);
    // The user resets while replies are on their way, moves the blast, and sets it off again.
    let p = pair.page.blast_point() + glam::Vec3::new(0.05, 0.0, 0.0);
    pair.both(|s| {
        s.reset();
        s.set_blast(p).unwrap();
        s.detonate();
    });
    pair.play(20..50);
    pair.settle_and_compare("after a reset and a new blast point");
    assert_eq!(pair.page.stats().steps_here, 0);
}

#[test]
fn a_new_cut_and_new_settings_reach_the_worker() {
    let mut pair = Pair::new(1);
    pair.both(|s| {
        s.set_cut(40, 7, false, true).unwrap();
        s.set_param("u", 150.0).unwrap();
        s.detonate();
    });
    pair.play(0..30);
    pair.settle_and_compare("a new cut and u");
    let n = pair.page.scene().sim.fragments().len();
    assert!(n >= 40, "{n} fragments");
    assert_eq!(n, pair.reference.scene().sim.fragments().len());
}

#[test]
fn a_slow_frame_rate_gets_the_fields_every_few_frames_unless_the_slice_is_shown() {
    // Frames 400 ms apart (a software renderer drawing a large model): the fields come back
    // every WHOLE_FRAMES frames, not with every reply, and the page still ends on the
    // reference's blast, fields and all.
    let slow = |f: u32| f64::from(f) * 400.0;
    for slice in [false, true] {
        let mut pair = Pair::new(1);
        pair.both(|s| s.set_toggle(Toggle::Slice, slice));
        pair.both(Session::detonate);
        for f in 0..40 {
            pair.page_frame(slow(f));
            pair.reference.tick(slow(f));
        }
        let during = pair.whole_replies;
        if slice {
            assert!(
                during >= 30,
                "{during} whole states in 40 frames with the slice shown"
            );
        } else {
            assert!(
                (3..=40 / WHOLE_FRAMES + 2).contains(&during),
                "{during} whole states in 40 frames (one every {WHOLE_FRAMES} frames expected)"
            );
        }
        pair.settle_and_compare(&format!("slice {slice}"));
    }
}

#[test]
fn a_worker_lost_mid_blast_is_replaced_by_a_replay_that_goes_on_as_it_would_have() {
    let mut pair = Pair::new(1);
    pair.both(Session::detonate);
    // Mid-blast, between whole states: the page holds motion only, its fields lag.
    pair.play(0..25);
    // The worker goes away with replies on their way; the page takes the blast back.
    pair.on_the_way.clear();
    pair.relay.hand_back(&mut pair.page);
    pair.page.set_solver(Solver::Cpu);
    // The page replays from the last whole state through the steps of the lost replies: the
    // same blast, fields and all; then it plays on in place.
    pair.assert_same("replayed after the loss");
    for f in 25..40 {
        pair.both(|s| {
            s.tick(at(f));
        });
    }
    pair.assert_same("played on in place");
    assert!(pair.page.stats().steps_here > 0);
    assert_eq!(pair.page.stats().solver_thread, "page");
}

#[test]
fn damaged_messages_are_refused_without_a_panic() {
    let mut pair = Pair::new(0);
    pair.page.detonate();
    for f in 0..5 {
        pair.page_frame(at(f));
    }
    // Every request of one frame, and its reply, cut short or with a word flipped.
    pair.page.tick(at(6));
    pair.relay.frame(&mut pair.page, 100.0);
    let requests = pair.relay.take_outbox();
    assert!(!requests.is_empty());
    let reply = pair
        .server
        .handle(requests[0].clone(), monotonic_ms)
        .unwrap()
        .unwrap();
    let mut fresh = teapot();
    fresh.set_solver(Solver::Worker);
    let mut seed = 0x9e37_79b9_u32;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        seed
    };
    for trial in 0..300 {
        let mut m = if trial % 2 == 0 {
            requests[0].clone()
        } else {
            reply.clone()
        };
        match next() % 3 {
            0 => m.meta.truncate(next() as usize % m.meta.len().max(1)),
            1 if !m.meta.is_empty() => {
                let i = next() as usize % m.meta.len();
                m.meta[i] ^= 1 << (next() % 8);
            }
            _ => {
                if let Some(s) = m.sections.iter_mut().find(|s| !s.is_empty()) {
                    s.pop();
                } else {
                    m.sections.clear();
                }
            }
        }
        let mut server = StepServer::new();
        let _ = server.handle(m.clone(), monotonic_ms);
        let mut page = fresh.clone();
        let mut relay = Relay::new();
        relay.frame(&mut page, 0.0);
        let _ = relay.receive(&mut page, m);
    }
    // Steps for a copy the server does not hold are dropped; steps before any copy, and an
    // unknown kind, are errors.
    let mut server = StepServer::new();
    assert!(server
        .handle(requests[0].clone(), monotonic_ms)
        .unwrap()
        .is_none());
    let mut step_first = requests[0].clone();
    step_first.meta[4..8].copy_from_slice(&0u32.to_le_bytes());
    assert!(server.handle(step_first, monotonic_ms).is_err());
    let mut unknown = requests[0].clone();
    unknown.meta[0..4].copy_from_slice(&9u32.to_le_bytes());
    assert!(server.handle(unknown, monotonic_ms).is_err());
}

#[test]
fn handing_back_a_blast_the_worker_does_not_step_leaves_the_other_solver_s_steps() {
    // A view that once had a worker and now runs the GPU solver: dropping the worker must not
    // run the GPU's steps on this thread (nor forget what the GPU reported).
    let mut pair = Pair::new(1);
    pair.page.detonate();
    for f in 0..5 {
        pair.page_frame(at(f));
    }
    // The switch as the view makes it: the worker hands the blast back, the GPU takes it.
    pair.relay.hand_back(&mut pair.page);
    pair.page.set_solver(Solver::Gpu);
    let here = pair.page.stats().steps_here;
    pair.page.set_paused(true);
    pair.page.step_once();
    pair.page.step_once();
    let before = pair.page.scene().sim.state_hash();
    pair.relay.hand_back(&mut pair.page);
    assert_eq!(pair.page.scene().sim.state_hash(), before);
    assert_eq!(pair.page.take_remote_steps(), 2);
    assert_eq!(pair.page.stats().steps_here, here);
}

#[test]
fn the_smoke_and_dust_come_from_the_worker_as_a_session_steps_them_in_place() {
    let rows = |s: &mut Session| s.particles().0.to_vec();
    for lag in [0, 2] {
        let mut pair = Pair::new(lag);
        pair.both(Session::detonate);
        pair.play(0..40);
        pair.settle_and_compare(&format!("lag {lag}"));
        let (page, reference) = (rows(&mut pair.page), rows(&mut pair.reference));
        assert!(reference.len() > 100, "{} particles", reference.len());
        assert!(
            page == reference,
            "lag {lag}: the worker's particles differ"
        );
        assert_eq!(pair.page.stats().particles as usize, page.len());
        assert_eq!(pair.page.stats().steps_here, 0);
        // Hidden, none are stepped or shown; shown again, both start from where the blast
        // stands and agree again.
        pair.both(|s| s.set_toggle(Toggle::Smoke, false));
        pair.both(|s| s.set_paused(false));
        pair.play(40..50);
        pair.settle_and_compare("smoke hidden");
        assert!(rows(&mut pair.page).is_empty() && rows(&mut pair.reference).is_empty());
        assert_eq!(pair.page.stats().particles, 0);
        pair.both(|s| s.set_toggle(Toggle::Smoke, true));
        pair.both(|s| s.set_paused(false));
        pair.play(50..80);
        pair.settle_and_compare("smoke shown again");
        assert!(rows(&mut pair.page) == rows(&mut pair.reference));
        // A reset drops them at once, before any reply.
        pair.both(Session::reset);
        assert!(rows(&mut pair.page).is_empty() && rows(&mut pair.reference).is_empty());
    }
}
