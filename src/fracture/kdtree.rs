//! A static 3-d tree over the seeds: nearest-seed and fixed-radius queries.
//!
//! Implicit layout: the points of a node's range `[lo, hi)` are reordered so that the median
//! along the node's split axis sits at `mid = (lo + hi) / 2`, lower coordinates before it,
//! higher after. Building is O(n log n), a query O(log n) expected.

use glam::Vec3;

/// Ranges at most this long are scanned linearly.
const LEAF: usize = 8;

pub struct KdTree {
    /// Points in tree order.
    pts: Vec<Vec3>,
    /// `ids[k]`: the caller's index of `pts[k]`.
    ids: Vec<u32>,
    /// Split axis of the node whose median is at `k` (unused for leaves).
    axis: Vec<u8>,
}

impl KdTree {
    pub fn new(points: &[Vec3]) -> Self {
        let mut ids: Vec<u32> = (0..points.len() as u32).collect();
        let mut axis = vec![0u8; points.len()];
        build(points, &mut ids, &mut axis, 0);
        let pts = ids.iter().map(|&i| points[i as usize]).collect();
        Self { pts, ids, axis }
    }

    /// Index and squared distance of the point nearest to `p` (ties: the lower index),
    /// starting from a known candidate (index, squared distance): the answer of a
    /// neighbouring query makes the search much shorter.
    ///
    /// # Panics
    /// On an empty tree.
    pub fn nearest_from(&self, p: Vec3, start: (u32, f32)) -> (u32, f32) {
        assert!(!self.pts.is_empty(), "nearest query on an empty tree");
        let mut best = start;
        self.nearest_in(0, self.pts.len(), p, &mut best);
        best
    }

    fn nearest_in(&self, lo: usize, hi: usize, p: Vec3, best: &mut (u32, f32)) {
        if hi - lo <= LEAF {
            for k in lo..hi {
                let d = self.pts[k].distance_squared(p);
                if d < best.1 || (d == best.1 && self.ids[k] < best.0) {
                    *best = (self.ids[k], d);
                }
            }
            return;
        }
        let mid = (lo + hi) / 2;
        let ax = usize::from(self.axis[mid]);
        let q = self.pts[mid];
        let delta = p[ax] - q[ax];
        let d = q.distance_squared(p);
        if d < best.1 || (d == best.1 && self.ids[mid] < best.0) {
            *best = (self.ids[mid], d);
        }
        let (near, far) = if delta < 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.nearest_in(near.0, near.1, p, best);
        if delta * delta <= best.1 {
            self.nearest_in(far.0, far.1, p, best);
        }
    }

    /// Appends to `out` the indices of all points within distance `r` of `p` (inclusive).
    pub fn within(&self, p: Vec3, r: f32, out: &mut Vec<u32>) {
        self.within_in(0, self.pts.len(), p, r * r, r, out);
    }

    fn within_in(&self, lo: usize, hi: usize, p: Vec3, r2: f32, r: f32, out: &mut Vec<u32>) {
        if hi - lo <= LEAF {
            for k in lo..hi {
                if self.pts[k].distance_squared(p) <= r2 {
                    out.push(self.ids[k]);
                }
            }
            return;
        }
        let mid = (lo + hi) / 2;
        let ax = usize::from(self.axis[mid]);
        let q = self.pts[mid];
        let delta = p[ax] - q[ax];
        if q.distance_squared(p) <= r2 {
            out.push(self.ids[mid]);
        }
        if delta - r <= 0.0 {
            self.within_in(lo, mid, p, r2, r, out);
        }
        if delta + r >= 0.0 {
            self.within_in(mid + 1, hi, p, r2, r, out);
        }
    }
}

fn build(points: &[Vec3], ids: &mut [u32], axis: &mut [u8], offset: usize) {
    let n = ids.len();
    if n <= LEAF {
        return;
    }
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for &i in ids.iter() {
        lo = lo.min(points[i as usize]);
        hi = hi.max(points[i as usize]);
    }
    let ext = hi - lo;
    let ax = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mid = n / 2;
    ids.select_nth_unstable_by(mid, |&a, &b| {
        points[a as usize][ax]
            .total_cmp(&points[b as usize][ax])
            .then(a.cmp(&b))
    });
    axis[offset + mid] = ax as u8;
    let (left, rest) = ids.split_at_mut(mid);
    build(points, left, axis, offset);
    build(points, &mut rest[1..], axis, offset + mid + 1);
}
