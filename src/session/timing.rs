//! Frame and step timing as the page shows it: exponentially smoothed, so that the numbers
//! can be read while they change.

/// A running average that follows a changing quantity: the first sample as it is, then
/// 0.9 × the average + 0.1 × each new sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Smoothed(f64);

impl Smoothed {
    /// Adds a sample.
    pub fn add(&mut self, sample: f64) {
        self.0 = if self.0 == 0.0 {
            sample
        } else {
            0.9 * self.0 + 0.1 * sample
        };
    }

    /// Replaces the average by one sample.
    pub fn set(&mut self, sample: f64) {
        self.0 = sample;
    }

    /// The average (0 before any sample).
    pub fn get(self) -> f64 {
        self.0
    }
}

/// The longest frame the simulation follows (s): after a longer pause (a tab in the
/// background, a debugger) the blast resumes instead of jumping ahead.
pub const MAX_FRAME_SECONDS: f64 = 0.1;

/// Timings of the frames, the simulation steps and the last cut.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timing {
    last_frame: Option<f64>,
    /// Frames per second.
    pub fps: Smoothed,
    /// Milliseconds per simulation step.
    pub step_ms: Smoothed,
    /// Milliseconds of CPU per frame (simulation and drawing).
    pub frame_ms: Smoothed,
    /// Milliseconds the last cut (scene build) took.
    pub cut_ms: f64,
}

impl Timing {
    /// Records a frame at `now` (ms) and returns the seconds since the previous one, at
    /// most [`MAX_FRAME_SECONDS`] (0 for the first frame).
    pub fn frame_at(&mut self, now: f64) -> f64 {
        let dt = self.last_frame.map_or(0.0, |last| {
            self.fps.add(1000.0 / (now - last).max(1e-3));
            ((now - last) / 1000.0).clamp(0.0, MAX_FRAME_SECONDS)
        });
        self.last_frame = Some(now);
        dt
    }

    /// Forgets the last frame: the next one starts the clock again (after a pause in drawing,
    /// such as a lost GPU, the blast resumes where it stood).
    pub fn forget_last_frame(&mut self) {
        self.last_frame = None;
    }

    /// Records that `steps` simulation steps took `ms` together.
    pub fn steps_took(&mut self, steps: u32, ms: f64) {
        if steps > 0 {
            self.step_ms.add(ms / f64::from(steps));
        }
    }
}
