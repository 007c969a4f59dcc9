//! User actions as data: a script of what the page can do to a session, decoded from any
//! bytes, performed in order, with the invariants every state must keep. The fuzz target
//! (`fuzz/fuzz_targets/session_actions.rs`) and the property test (`tests/session_actions.rs`)
//! drive sessions with these: no action, with any argument in any order, may panic, and every
//! refusal is an `Err` with a message.
//!
//! Sizes that would only make a run slow (grids above [`MAX_SCRIPT_GRID`] nodes, cuts above
//! [`MAX_SCRIPT_PIECES`] pieces, long bakes, more than [`MAX_SCRIPT_CUTS`] cuts in one script)
//! are skipped rather than run: the session accepts them, and they are tested elsewhere at full
//! size. A script then takes a fraction of a millisecond, so that a fuzz run reaches millions.

use glam::Vec3;

use super::{run_cut, CutResult, Model, Session, SessionError, Source};
use crate::bake::BakeOptions;
use crate::model::{self, NoResources};
use crate::sim::{ScaleMode, Units, PARAMS};
use crate::view::Toggle;

/// The largest grid (nodes per axis) a script runs.
pub const MAX_SCRIPT_GRID: f32 = 17.0;
/// The most steps per frame (`max_steps_per_advance`) a script runs.
pub const MAX_SCRIPT_STEPS: f32 = 16.0;
/// The longest bake a script runs (simulated seconds).
pub const MAX_SCRIPT_BAKE_SECONDS: f32 = 0.125;
/// The largest cut a script runs.
pub const MAX_SCRIPT_PIECES: u32 = 8;
/// The most actions that cut the model (loads, re-cuts, unit changes, a new shell thickness,
/// bakes) one script runs: the cut is what costs, and a grown corpus repeats loads (a script
/// of forty loads took 150 ms).
pub const MAX_SCRIPT_CUTS: usize = 2;
/// The most actions decoded from one input.
pub const MAX_SCRIPT_ACTIONS: usize = 64;

/// Numbers a script likes to try.
const HOSTILE: [f32; 12] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    1e30,
    -1e30,
    1e-30,
    f32::MAX,
    f32::MIN_POSITIVE,
];

/// One thing a user can do.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Load a small teapot with this many segments per patch (1–2).
    LoadSmallTeapot(u32),
    /// Load these bytes as a glTF file.
    LoadBytes(Vec<u8>),
    /// Set the cut (pieces, seed, use parts, re-cut now).
    SetCut(u32, u32, bool, bool),
    /// Set parameter `PARAMS[i]` to a value.
    SetParam(usize, f32),
    /// Relative or absolute values.
    SetMode(ScaleMode),
    /// The file's unit.
    SetUnits(Units),
    /// Place the blast.
    SetBlast(Vec3),
    /// Pick at (x, y) on a w × h canvas.
    Pick(f32, f32, f32, f32),
    /// Detonate.
    Detonate,
    /// Reset.
    Reset,
    /// Pause or resume.
    SetPaused(bool),
    /// One step.
    Step,
    /// Playback rate (`None`: follow the model).
    TimeScale(Option<f32>),
    /// A frame at this time (ms).
    Tick(f64),
    /// Camera moves: orbit (dx, dy), zoom, pan, frame, aspect.
    Orbit(f32, f32),
    /// Zoom by a factor.
    Zoom(f32),
    /// Pan by fractions of the view.
    Pan(f32, f32),
    /// Back to the start view.
    Frame,
    /// The drawing's aspect ratio.
    Aspect(f32),
    /// A display option.
    Toggle(Toggle, bool),
    /// Read everything the page reads.
    Read(u32),
    /// Bake (seconds, fps).
    Bake(f32, f32),
    /// Re-cut as a worker would (pieces, seed, use parts): request, cut, pack, unpack,
    /// install; a non-zero last value flips a bit of the packed form on the way.
    CutElsewhere(u32, u32, bool, u32),
}

impl Action {
    /// Whether the action cuts the model (or, for a bake, simulates a run).
    pub fn cuts(&self) -> bool {
        match *self {
            Self::LoadSmallTeapot(_)
            | Self::LoadBytes(_)
            | Self::SetUnits(_)
            | Self::Bake(..)
            | Self::CutElsewhere(..) => true,
            Self::SetCut(_, _, _, recut) => recut,
            Self::SetParam(i, _) => PARAMS[i % PARAMS.len()].name == "thickness",
            _ => false,
        }
    }
}

/// Reads actions from bytes; any bytes give a script (at most [`MAX_SCRIPT_ACTIONS`]).
pub fn decode(bytes: &[u8]) -> Vec<Action> {
    let mut r = Reader { bytes, at: 0 };
    let mut out = Vec::new();
    while r.at < bytes.len() && out.len() < MAX_SCRIPT_ACTIONS {
        out.push(r.action());
    }
    out
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn byte(&mut self) -> u8 {
        let b = self.bytes.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }

    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.byte(), self.byte(), self.byte(), self.byte()])
    }

    /// A hostile number, a raw bit pattern, or a small ordinary value, by the next byte.
    fn f32(&mut self) -> f32 {
        match self.byte() % 4 {
            0 => HOSTILE[self.byte() as usize % HOSTILE.len()],
            1 => f32::from_bits(self.u32()),
            _ => f32::from(self.byte() as i8) / 16.0,
        }
    }

    fn flag(&mut self) -> bool {
        self.byte() & 1 == 1
    }

    fn action(&mut self) -> Action {
        match self.byte() % 23 {
            0 => Action::LoadSmallTeapot(1 + u32::from(self.byte()) % 3),
            1 => {
                let n = usize::from(self.byte());
                let end = (self.at + n).min(self.bytes.len());
                let taken = self.bytes.get(self.at..end).unwrap_or_default().to_vec();
                self.at = end;
                Action::LoadBytes(taken)
            }
            2 => Action::SetCut(self.u32() % 80, self.u32(), self.flag(), self.flag()),
            3 | 4 => Action::SetParam(usize::from(self.byte()) % PARAMS.len(), self.f32()),
            5 => Action::SetMode(if self.flag() {
                ScaleMode::Absolute
            } else {
                ScaleMode::Relative
            }),
            6 => Action::SetUnits(Units::ALL[usize::from(self.byte()) % Units::ALL.len()]),
            7 => Action::SetBlast(Vec3::new(self.f32(), self.f32(), self.f32())),
            8 => Action::Pick(
                self.f32() * 64.0,
                self.f32() * 64.0,
                self.f32() * 64.0,
                480.0,
            ),
            9 => Action::Detonate,
            10 => Action::Reset,
            11 => Action::SetPaused(self.flag()),
            12 => Action::Step,
            13 => Action::TimeScale(self.flag().then(|| self.f32())),
            14 | 15 => Action::Tick(f64::from(self.f32()) * 100.0),
            16 => Action::Orbit(self.f32() * 100.0, self.f32() * 100.0),
            17 => Action::Zoom(self.f32()),
            18 => Action::Pan(self.f32(), self.f32()),
            19 => {
                if self.flag() {
                    Action::Frame
                } else {
                    Action::Aspect(self.f32())
                }
            }
            20 => Action::Toggle(Toggle::ALL[usize::from(self.byte()) % 5], self.flag()),
            21 => Action::CutElsewhere(self.u32() % 80, self.u32(), self.flag(), self.u32()),
            _ => {
                if self.byte().is_multiple_of(8) {
                    Action::Bake(self.f32(), self.f32())
                } else {
                    Action::Read(self.u32())
                }
            }
        }
    }
}

/// Performs `action` on `s`. Returns whether it ran (false: skipped as too large for a
/// script) or the session's refusal.
///
/// # Errors
/// Whatever the session refuses, with its message.
pub fn perform(s: &mut Session, action: &Action) -> Result<bool, SessionError> {
    match *action {
        Action::LoadSmallTeapot(segments) => {
            let mesh = model::teapot(segments.clamp(1, 2));
            s.load(Model::new(mesh, "small teapot", Vec::new()))?;
        }
        Action::LoadBytes(ref bytes) => {
            s.load_gltf("input.glb", bytes, &NoResources)?;
        }
        Action::SetCut(pieces, seed, parts, recut) => {
            if pieces > MAX_SCRIPT_PIECES {
                return Ok(false);
            }
            s.set_cut(pieces, seed, parts, recut)?;
        }
        Action::SetParam(i, value) => {
            let name = PARAMS[i % PARAMS.len()].name;
            let too_slow = match name {
                "grid_nodes" => value > MAX_SCRIPT_GRID,
                "max_steps_per_advance" => value > MAX_SCRIPT_STEPS,
                _ => false,
            };
            if too_slow {
                return Ok(false);
            }
            s.set_param(name, value)?;
        }
        Action::SetMode(mode) => s.set_mode(mode)?,
        Action::SetUnits(units) => s.set_units(units)?,
        Action::SetBlast(p) => s.set_blast(p)?,
        Action::Pick(x, y, w, h) => {
            s.pick(x, y, w, h);
        }
        Action::Bake(seconds, fps) => {
            if seconds > MAX_SCRIPT_BAKE_SECONDS || seconds * fps > 60.0 {
                return Ok(false);
            }
            s.bake(&BakeOptions {
                seconds,
                fps,
                ..Default::default()
            })?;
        }
        Action::CutElsewhere(pieces, seed, parts, flip) => {
            if pieces > MAX_SCRIPT_PIECES {
                return Ok(false);
            }
            cut_elsewhere(s, pieces, seed, parts, flip)?;
        }
        ref other => perform_view(s, other),
    }
    Ok(true)
}

/// What the page and its worker do for a re-cut, with bit `flip` of the packed result flipped
/// when it is not zero.
fn cut_elsewhere(
    s: &mut Session,
    pieces: u32,
    seed: u32,
    parts: bool,
    flip: u32,
) -> Result<(), SessionError> {
    let request = s.request_cut(pieces, seed, parts)?;
    let result = run_cut(
        &request,
        Source::Model(Box::new(s.model().clone())),
        s.clock,
        &mut |_| {},
    )?;
    let mut packed = result.pack();
    let bits = packed.meta.len() * 8;
    if flip != 0 && bits > 0 {
        let bit = flip as usize % bits;
        packed.meta[bit / 8] ^= 1 << (bit % 8);
    }
    let result = CutResult::unpack(packed).map_err(SessionError::Malformed)?;
    s.install_cut(&request, result)?;
    Ok(())
}

/// The actions that cannot be refused.
fn perform_view(s: &mut Session, action: &Action) {
    match *action {
        Action::Detonate => s.detonate(),
        Action::Reset => s.reset(),
        Action::SetPaused(p) => s.set_paused(p),
        Action::Step => s.step_once(),
        Action::TimeScale(Some(r)) => {
            // A refused rate is an Err like any other; nothing to check here.
            let _ = s.set_time_scale(r);
        }
        Action::TimeScale(None) => s.follow_model_time(),
        Action::Tick(now) => {
            s.tick(now);
        }
        Action::Orbit(dx, dy) => s.orbit(dx, dy),
        Action::Zoom(f) => s.zoom(f),
        Action::Pan(dx, dy) => s.pan(dx, dy),
        Action::Frame => s.frame_model(),
        Action::Aspect(a) => s.set_aspect(a),
        Action::Toggle(t, on) => s.set_toggle(t, on),
        Action::Read(n) => {
            let _ = (s.stats(), s.model_info(), s.settled());
            let _ = s.speed_profile(n % 2048);
        }
        _ => {}
    }
}

/// What must hold after any action: the simulation's state, the blast point, the camera and
/// the statistics are finite; the run's clock never goes back.
///
/// # Errors
/// The first broken invariant, in words.
pub fn check(s: &Session) -> Result<(), String> {
    let sim = &s.scene().sim;
    let f = sim.fragments();
    for i in 0..f.len() {
        let (t, q) = f.transform(i);
        if !(t.is_finite() && q.is_finite() && f.velocity[i].is_finite()) {
            return Err(format!(
                "fragment {i} is not finite: {t} {q} {}",
                f.velocity[i]
            ));
        }
    }
    if !s.blast_point().is_finite() {
        return Err(format!("blast point {}", s.blast_point()));
    }
    let cam = &s.view().camera;
    if !(cam.eye().is_finite() && cam.target.is_finite() && cam.distance.is_finite()) {
        return Err(format!("camera {cam:?}"));
    }
    let st = s.stats();
    let numbers = [st.fps, st.step_ms, st.frame_ms, st.cut_ms];
    if !numbers.iter().all(|x| x.is_finite()) || !st.time.is_finite() || st.time < 0.0 {
        return Err(format!("stats {st:?}"));
    }
    if !(s.time_scale() > 0.0 && s.time_scale().is_finite()) {
        return Err(format!("time scale {}", s.time_scale()));
    }
    Ok(())
}

/// The sessions scripts start from: the smallest teapot (64 triangles in 12 pieces) on a
/// 9-node grid, so that a script takes well under a millisecond (actions may raise both), and
/// the same teapot shown whole, not cut yet, as a view starts ([`Session::open_whole`]).
///
/// # Errors
/// Not expected (the model and settings are valid).
pub fn script_sessions(clock: super::Clock) -> Result<[Session; 2], SessionError> {
    let model = Model::new(model::teapot(1), "small teapot", Vec::new());
    let cut = crate::fracture::FractureParams {
        pieces: 6,
        ..Default::default()
    };
    let mut settings = crate::scene::Settings::default();
    settings.params.grid_nodes = 9;
    Ok([
        Session::open(model.clone(), cut.clone(), settings.clone(), clock)?,
        Session::open_whole(model, cut, settings, clock)?,
    ])
}

/// Which of [`script_sessions`] `bytes` runs on: the whole one when the high bit of its first
/// byte is set (the byte is still read as the script's first).
pub fn start_of(bytes: &[u8]) -> usize {
    usize::from(bytes.first().is_some_and(|b| b & 0x80 != 0))
}

/// Runs `bytes` as a script on a copy of `start` (one of [`script_sessions`], by
/// [`start_of`]); the number of actions run.
///
/// # Errors
/// A broken invariant or a refusal without a message, with the action.
pub fn run_script_on(start: &Session, bytes: &[u8]) -> Result<usize, String> {
    let mut s = start.clone();
    let actions = decode(bytes);
    let (mut cuts, mut run) = (0, 0);
    for (k, a) in actions.iter().enumerate() {
        if a.cuts() {
            if cuts == MAX_SCRIPT_CUTS {
                continue;
            }
            cuts += 1;
        }
        run += 1;
        if let Err(e) = perform(&mut s, a) {
            if e.to_string().trim().is_empty() {
                return Err(format!("action {k} {a:?} was refused without a message"));
            }
        }
        check(&s).map_err(|e| format!("after action {k} {a:?}: {e}"))?;
    }
    Ok(run)
}

/// [`run_script_on`] its start of fresh [`script_sessions`].
///
/// # Errors
/// As [`run_script_on`].
pub fn run_script(bytes: &[u8], clock: super::Clock) -> Result<usize, String> {
    let starts = script_sessions(clock).map_err(|e| e.to_string())?;
    run_script_on(&starts[start_of(bytes)], bytes)
}
