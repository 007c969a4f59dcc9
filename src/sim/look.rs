//! What a viewer sees of the blast as scale-free shares, computed from the simulation's state
//! and what it tracks every step (the report's keys; docs/method.md §4, "the look").
//!
//! ```text
//!   L = the model's diagonal;  y_g = the ground (the lowest rest point without one)
//!   airborne = share of fragments MOVING, touching nothing, centre > 0.1 L above y_g
//!   rise     = share of fragments whose centre has been ≥ 0.25 L above its start
//!   top      = p90 over fragments of (highest centre so far − y_g) / (intact top − y_g)
//!   radial   = median over launched fragments of cos(c_rest − B, v_launch), B: the nearest
//!              blast point, v_launch: the velocity LAUNCH_AFTER (scaled) after waking
//!   turned   = median over fragments of ∫|ω| dt since waking (degrees)
//!   stable   = share of the RESTING fragments whose toppling angle ≥ 10° (support.rs);
//!              1 while none rests
//! ```

use glam::Vec3;

use super::fragment::FragmentState;
use super::simulation::Simulation;
use super::support::support;
use crate::math::Length;

/// Centres this many diagonals above the ground are in the air (when touching nothing).
pub const AIRBORNE_HEIGHT: f32 = 0.1;
/// A fragment has risen once its centre was this many diagonals above its start.
pub const RISE_HEIGHT: f32 = 0.25;

/// The shares of [`Simulation::look`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Look {
    /// Share of fragments in the air.
    pub airborne: f32,
    /// Share of fragments that have risen a quarter diagonal above their start.
    pub rise: f32,
    /// The 90th percentile of the highest centres so far over the intact model's height.
    pub top: f32,
    /// Median cosine between a fragment's launch and the blast's radial direction.
    pub radial: f32,
    /// Median rotation since waking (degrees).
    pub turned: f32,
    /// Share of the resting fragments in poses that stand.
    pub stable: f32,
}

/// The `q`-quantile of `xs` (nearest rank; NaN sorts last); 0 when empty. A selection, not a
/// sort (linear: the view following the debris takes one a frame); `xs` is reordered.
pub fn quantile(xs: &mut [f32], q: f32) -> f32 {
    if xs.is_empty() {
        return 0.0;
    }
    let i = ((q * xs.len() as f32).ceil() as usize).clamp(1, xs.len()) - 1;
    *xs.select_nth_unstable_by(i, f32::total_cmp).1
}

impl Simulation {
    /// The ground plane's height, or the model's lowest rest point without one (m).
    pub fn floor(&self) -> f32 {
        self.params().ground_height().unwrap_or_else(|| {
            let f = self.fragments();
            f.points.iter().map(|p| p.y).fold(f32::INFINITY, f32::min)
        })
    }

    /// The shares a viewer sees now (see the module doc).
    pub fn look(&self) -> Look {
        let f = self.fragments();
        let n = f.len();
        if n == 0 {
            return Look {
                stable: 1.0,
                ..Look::default()
            };
        }
        let l = self.scale().diagonal;
        let floor = self.floor();
        let top_rest = f
            .points
            .iter()
            .map(|p| p.y)
            .fold(f32::NEG_INFINITY, f32::max);
        let share = |count: usize| count as f32 / n as f32;
        let airborne = (0..n)
            .filter(|&i| {
                f.state[i] == FragmentState::Moving
                    && !f.grounded[i]
                    && f.position[i].y - floor > AIRBORNE_HEIGHT * l
            })
            .count();
        let rise = (0..n)
            .filter(|&i| f.peak_y[i] - f.rest_centre[i].y >= RISE_HEIGHT * l)
            .count();
        let mut heights: Vec<f32> = f.peak_y.iter().map(|y| y - floor).collect();
        let top = quantile(&mut heights, 0.9) / (top_rest - floor).max(1e-12);
        let mut cosines: Vec<f32> = (0..n)
            .filter(|&i| f.launch[i].is_finite())
            .map(|i| {
                let out = f.rest_centre[i] - self.nearest_blast(f.rest_centre[i]);
                let v = f.launch[i];
                let d = out.norm() * v.norm();
                if d > 0.0 {
                    out.dot(v) / d
                } else {
                    0.0
                }
            })
            .collect();
        let mut turned: Vec<f32> = f.turned.iter().map(|t| t.to_degrees()).collect();
        let resting: Vec<usize> = (0..n)
            .filter(|&i| f.state[i] == FragmentState::Resting)
            .collect();
        let standing = resting
            .iter()
            .filter(|&&i| {
                support(
                    f.points_of(i),
                    f.rest_centre[i],
                    f.rotation[i],
                    f.bound_radius[i],
                )
                .is_none_or(|s| s.stands())
            })
            .count();
        Look {
            airborne: share(airborne),
            rise: share(rise),
            top,
            radial: quantile(&mut cosines, 0.5),
            turned: quantile(&mut turned, 0.5),
            stable: if resting.is_empty() {
                1.0
            } else {
                standing as f32 / resting.len() as f32
            },
        }
    }

    /// How far the debris has spread: the 90th percentile over fragments of the farthest
    /// each has been from its rest position, in model diagonals (never decreases while the
    /// simulation runs on).
    pub fn spread(&self) -> f32 {
        let f = self.fragments();
        let mut reach = f.reach.clone();
        quantile(&mut reach, 0.9) / self.scale().diagonal
    }

    /// The blast point nearest `p`.
    fn nearest_blast(&self, p: Vec3) -> Vec3 {
        (0..self.blast_count())
            .map(|b| self.blast(b).point)
            .min_by(|a, b| {
                (*a - p)
                    .length_squared()
                    .total_cmp(&(*b - p).length_squared())
            })
            .unwrap_or(p)
    }
}

#[cfg(test)]
mod tests {
    use super::quantile;

    #[test]
    fn the_quantile_is_the_sorted_rank() {
        let mut u = crate::sim::uniform(7);
        for n in [1, 2, 3, 10, 99, 1000] {
            let mut xs: Vec<f32> = (0..n).map(|_| (u() * 20.0).floor()).collect();
            if n > 3 {
                xs[1] = f32::NAN;
            }
            let mut sorted = xs.clone();
            sorted.sort_by(f32::total_cmp);
            for q in [0.0, 0.1, 0.5, 0.9, 1.0] {
                let i = ((q * n as f32).ceil() as usize).clamp(1, n) - 1;
                let got = quantile(&mut xs, q);
                assert_eq!(got.to_bits(), sorted[i].to_bits(), "n {n}, q {q}");
            }
        }
        assert_eq!(quantile(&mut [], 0.5), 0.0);
    }
}
