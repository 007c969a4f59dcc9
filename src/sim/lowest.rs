//! The lowest point of a fragment in any pose, for ground contact, without turning every
//! vertex (docs/method.md §4, ground contact).
//!
//! ```text
//!   lowest(i, q) = min over the fragment's rest points x of  (q (x − c)).y      c: rest centre
//!   points split at the middle of their box's longest side until a cluster holds ≤ s of them,
//!   s ≈ √(2 m / 3) for m points (m ≤ 32: no clusters, every point), at the first call
//!   cluster bound:  (q (m_k − c)).y − ρ_k  ≤  every point's value,   ρ_k ≥ max |x − m_k| grown
//!   by the rounding of the values (below)
//!   the cluster with the lowest bound first, in full; then every cluster whose bound is not
//!   above the minimum so far
//! ```
//!
//! The result is the same number as the fold over every point: a cluster is skipped only when
//! each of its values, as computed, is above a value already found. With glam's formula a
//! computed value differs from the exact one by about 25 units in the last place of
//! |x − c| ≤ R; with the bound's centre up to √3 R from c, its subtraction, the radius's own
//! rounding and |q|² − 1 (a few ulps after `unit_quat`) the worst case is about 80 ulps of R,
//! 5·10⁻⁶ R. Growing each radius by 10⁻⁴ R, twenty times that, keeps the bound below every
//! computed value. This needs |q| ≈ 1, which every pose the simulation makes has (it renormalises a
//! rotation each time it turns one; a piece that never turns keeps the identity). The minimum of a set does not depend on the order it
//! is taken in (but for ±0, which give the same contact), and a NaN value, which the fold skips,
//! gives a NaN bound, which never skips a cluster.

use glam::{Quat, Vec3};

use crate::math::{greater, lesser};

/// Fragments with at most this many points are not clustered: all are taken.
const WHOLE: usize = 32;
/// Relative growth of the cluster radii: far above the few ulps a value's rounding takes.
const SLACK: f32 = 1e-4;

/// Fragments' rest points in clusters, and each cluster's bounding sphere. A fragment's are
/// made the first time its lowest point is asked for (most fragments touch the ground late,
/// some never): nothing is spent on them while a model loads.
#[derive(Clone, Debug, Default)]
pub struct Clusters {
    /// The rest points of the fragments clustered so far, each fragment's reordered so that a
    /// cluster's are contiguous.
    points: Vec<Vec3>,
    /// Each of `points`' index in its fragment's own order.
    index: Vec<u32>,
    /// Per cluster: the centre of its bounding box (m).
    centre: Vec<Vec3>,
    /// Per cluster: its bounding sphere's radius about `centre`, grown by the slack (m).
    radius: Vec<f32>,
    /// Per cluster: the end of its run in `points` (its start is the previous cluster's end).
    end: Vec<u32>,
    /// Per fragment: its clusters, `first .. end`; [`UNMADE`] until then.
    of: Vec<(u32, u32)>,
}

/// The clusters of a fragment not clustered yet.
const UNMADE: (u32, u32) = (u32::MAX, u32::MAX);

impl Clusters {
    /// Room for `fragments` fragments, none clustered yet.
    pub fn new(fragments: usize) -> Self {
        Self {
            of: vec![UNMADE; fragments],
            ..Self::default()
        }
    }

    /// One fragment's points: copied, then reordered in place by splits at the middle.
    fn add(&mut self, pts: &[Vec3], c: Vec3) -> (u32, u32) {
        let farthest = |run: &[Vec3], m: Vec3| {
            // One square root for the farthest point, not one per point.
            run.iter()
                .fold(0.0f32, |r, &x| r.max((x - m).length_squared()))
                .sqrt()
        };
        let slack = SLACK * farthest(pts, c);
        let size = (((2 * pts.len()) as f64 / 3.0).sqrt() as usize).max(2);
        let base = self.points.len();
        self.points.extend_from_slice(pts);
        self.index.extend(0..pts.len() as u32);
        let first = self.centre.len() as u32;
        let whole = pts.iter().fold(Bounds::EMPTY, |b, &x| b.with(x));
        let mut stack = vec![(base, self.points.len(), whole)];
        // Lower halves first, so that the clusters come out in the order of their points.
        while let Some((lo, hi, bounds)) = stack.pop() {
            let run = &mut self.points[lo..hi];
            let (min, max) = (bounds.min, bounds.max);
            let axis = (max - min).max_position();
            let split = 0.5 * (min[axis] + max[axis]);
            // Points below the middle of the longest side first, each half's box taken on the
            // way: one pass, no sort.
            let (mut below, mut above) = (Bounds::EMPTY, Bounds::EMPTY);
            let mid = if pts.len() <= WHOLE || run.len() <= size {
                0
            } else {
                let (mut i, mut j) = (0, run.len());
                while i < j {
                    let x = run[i];
                    if x[axis] < split {
                        below = below.with(x);
                        i += 1;
                    } else {
                        above = above.with(x);
                        j -= 1;
                        run.swap(i, j);
                        self.index.swap(lo + i, lo + j);
                    }
                }
                i
            };
            // A leaf when small enough, or when nothing splits (equal or NaN coordinates).
            if mid == 0 || mid == run.len() {
                let m = 0.5 * (min + max);
                self.radius.push(farthest(run, m) * (1.0 + SLACK) + slack);
                self.centre.push(m);
                self.end.push(hi as u32);
                continue;
            }
            stack.push((lo + mid, hi, above));
            stack.push((lo, lo + mid, below));
        }
        (first, self.centre.len() as u32)
    }

    /// The lowest of fragment `i`'s rest points `pts` turned by `q` about its rest centre
    /// `c`: min (q (x − c)).y, the same number as the fold over every point. The first call
    /// for a fragment of more than a few points clusters them.
    pub fn lowest(&mut self, i: usize, pts: &[Vec3], c: Vec3, q: Quat) -> f32 {
        let height = |x: Vec3| (q * (x - c)).y;
        let fold = |lo: f32, pts: &[Vec3]| pts.iter().fold(lo, |lo, &x| lesser(lo, height(x)));
        if pts.len() <= WHOLE {
            return fold(f32::INFINITY, pts);
        }
        if self.of[i] == UNMADE {
            self.of[i] = self.add(pts, c);
        }
        let points = |k: usize| {
            let start = if k == 0 { 0 } else { self.end[k - 1] as usize };
            &self.points[start..self.end[k] as usize]
        };
        let clusters = self.of[i].0 as usize..self.of[i].1 as usize;
        let bound = |k: usize| height(self.centre[k]) - self.radius[k];
        let (mut first, mut low) = (clusters.start, f32::INFINITY);
        for k in clusters.clone() {
            let b = bound(k);
            if b < low {
                (first, low) = (k, b);
            }
        }
        let mut lo = fold(f32::INFINITY, points(first));
        for k in clusters {
            // A NaN bound fails the comparison and takes the cluster.
            if k == first || bound(k) > lo {
                continue;
            }
            lo = fold(lo, points(k));
        }
        lo
    }

    /// Fragment `i`'s rest points `pts` turned by `q` about `c`, those whose height is at
    /// most `limit`, appended to `out` in the fragment's own order (those of a cluster wholly
    /// above it skipped: the same points, in the same order, as a filter over every point,
    /// which the GPU's twin runs). Clusters the fragment first.
    pub fn turned_below(
        &mut self,
        (i, pts, c, q): (usize, &[Vec3], Vec3, Quat),
        limit: f32,
        out: &mut Vec<Vec3>,
    ) {
        let turned = |x: Vec3| q * (x - c);
        if pts.len() <= WHOLE {
            out.extend(pts.iter().map(|&x| turned(x)).filter(|t| t.y <= limit));
            return;
        }
        if self.of[i] == UNMADE {
            self.of[i] = self.add(pts, c);
        }
        let mut found: Vec<(u32, Vec3)> = Vec::new();
        for k in self.of[i].0 as usize..self.of[i].1 as usize {
            // A NaN bound fails the comparison and takes the cluster.
            if turned(self.centre[k]).y - self.radius[k] > limit {
                continue;
            }
            let start = if k == 0 { 0 } else { self.end[k - 1] as usize };
            let end = self.end[k] as usize;
            let run = self.points[start..end].iter().zip(&self.index[start..end]);
            found.extend(
                run.map(|(&x, &n)| (n, turned(x)))
                    .filter(|(_, t)| t.y <= limit),
            );
        }
        found.sort_unstable_by_key(|p| p.0);
        out.extend(found.into_iter().map(|p| p.1));
    }

    /// The least of atan2(y, u) over fragment `i`'s rest points turned by `q` about `c`,
    /// with r = q (x − c) − `pivot`, u = r·`fall`, y = r.y, for y > `tol` (infinite when no
    /// point qualifies): `Support::landing`'s number. For y > 0 the least angle is the point
    /// with the greatest u / y, whose atan2 is returned. A cluster is skipped when the greatest
    /// u / y its bounding sphere allows, u_hi / max(y_lo, tol) (0 when u_hi ≤ 0), is below the
    /// greatest found; the radii's slack covers the rounding.
    pub fn landing(
        &mut self,
        (i, pts, c, q): (usize, &[Vec3], Vec3, Quat),
        pivot: Vec3,
        fall: Vec3,
        tol: f32,
    ) -> f32 {
        // (u / y, y, u) of the best point so far.
        let mut best = (f32::NEG_INFINITY, 0.0f32, 0.0f32);
        let take = |best: &mut (f32, f32, f32), run: &[Vec3]| {
            for &x in run {
                let r = q * (x - c) - pivot;
                if r.y > tol {
                    let u = r.dot(fall);
                    let cot = u / r.y;
                    if cot > best.0 {
                        *best = (cot, r.y, u);
                    }
                }
            }
        };
        if pts.len() <= WHOLE {
            take(&mut best, pts);
        } else {
            if self.of[i] == UNMADE {
                self.of[i] = self.add(pts, c);
            }
            let clusters = self.of[i].0 as usize..self.of[i].1 as usize;
            let bound = |k: usize| {
                let m = q * (self.centre[k] - c) - pivot;
                let rho = self.radius[k];
                let u_hi = m.dot(fall) + rho;
                if u_hi > 0.0 {
                    u_hi / (m.y - rho).max(tol)
                } else {
                    0.0
                }
            };
            let run = |k: usize| {
                let start = if k == 0 { 0 } else { self.end[k - 1] as usize };
                &self.points[start..self.end[k] as usize]
            };
            let first = clusters
                .clone()
                .max_by(|&a, &b| bound(a).total_cmp(&bound(b)))
                .unwrap_or(clusters.start);
            take(&mut best, run(first));
            for k in clusters {
                // A NaN bound fails the comparison and takes the cluster.
                if k == first || bound(k) < best.0 {
                    continue;
                }
                take(&mut best, run(k));
            }
        }
        if best.0 == f32::NEG_INFINITY {
            f32::INFINITY
        } else {
            libm::atan2f(best.1, best.2)
        }
    }

    /// Number of clusters over every fragment.
    pub fn len(&self) -> usize {
        self.centre.len()
    }

    /// True when there are no clusters.
    pub fn is_empty(&self) -> bool {
        self.centre.is_empty()
    }
}

/// A box, grown by compares and selects (`f32::min` and `max` take several instructions
/// each; a NaN coordinate is skipped either way).
#[derive(Clone, Copy)]
struct Bounds {
    min: Vec3,
    max: Vec3,
}

impl Bounds {
    const EMPTY: Self = Self {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    #[inline(always)]
    fn with(self, x: Vec3) -> Self {
        let (a, b) = (self.min, self.max);
        Self {
            min: Vec3::new(lesser(a.x, x.x), lesser(a.y, x.y), lesser(a.z, x.z)),
            max: Vec3::new(greater(b.x, x.x), greater(b.y, x.y), greater(b.z, x.z)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fold over every point, which `lowest` must equal.
    fn every_point(pts: &[Vec3], c: Vec3, q: Quat) -> f32 {
        pts.iter()
            .fold(f32::INFINITY, |lo, &x| lesser(lo, (q * (x - c)).y))
    }

    /// Random point sets (a blob, a flat plate, a thin rod, points on a sphere, duplicates,
    /// sizes from 1 to 3000 points and from 10⁻³ to 10³ m, far from the origin too) in random
    /// poses: `lowest` gives the fold's bits.
    #[test]
    fn lowest_is_the_fold_over_every_point() {
        let mut u = crate::sim::uniform(0x0bad_5eed_1234_5678);
        let mut fragments = Vec::new();
        for (count, shape) in [1, 2, 31, 33, 200, 3000]
            .iter()
            .flat_map(|&m| (0..5).map(move |s| (m, s)))
        {
            let scale = 10f32.powi((u() * 6.0) as i32 - 3);
            let offset = Vec3::new(u(), u(), u()) * 1e3 * u();
            let pts: Vec<Vec3> = (0..count)
                .map(|_| {
                    let p = Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5);
                    let p = match shape {
                        0 => p,
                        1 => p * Vec3::new(1.0, 1e-3, 1.0),
                        2 => p * Vec3::new(1.0, 1e-4, 1e-4),
                        3 => p.normalize_or_zero(),
                        _ => (p * 4.0).round() / 4.0,
                    };
                    p * scale + offset
                })
                .collect();
            let c = pts.iter().copied().sum::<Vec3>() / pts.len() as f32;
            fragments.push((pts, c));
        }
        let mut clusters = Clusters::new(fragments.len());
        // Clustered in an order of their own (last first), as fragments meet the ground.
        for (i, (pts, c)) in fragments.iter().enumerate().rev() {
            let want = every_point(pts, *c, Quat::IDENTITY).to_bits();
            assert_eq!(clusters.lowest(i, pts, *c, Quat::IDENTITY).to_bits(), want);
        }
        for _ in 0..200 {
            let axis = Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5).normalize_or(Vec3::X);
            let q = Quat::from_axis_angle(axis, u() * 7.0);
            for (i, (pts, c)) in fragments.iter().enumerate() {
                let want = every_point(pts, *c, q);
                let got = clusters.lowest(i, pts, *c, q);
                assert_eq!(got.to_bits(), want.to_bits(), "fragment {i}, {q:?}");
            }
        }
        // A NaN pose skips nothing and gives what the fold gives.
        let nan = Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0);
        for (i, (pts, c)) in fragments.iter().enumerate() {
            let want = every_point(pts, *c, nan).to_bits();
            assert_eq!(clusters.lowest(i, pts, *c, nan).to_bits(), want);
        }
        let large = fragments.iter().filter(|f| f.0.len() > WHOLE).count();
        assert!(clusters.len() > 2 * large, "the large fragments are split");
    }
}
