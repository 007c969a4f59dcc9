//! The regular cubic grid the speed field lives on (docs/method.md §3).
//!
//! ```text
//!   node (i, j, k)  at  origin + h·(i, j, k),      0 ≤ i, j, k < n,   n odd
//!   centre node     ((n−1)/2, (n−1)/2, (n−1)/2)  =  the blast point
//!   linear index    i + n·(j + n·k)               (x fastest)
//! ```

use glam::Vec3;

/// A cubic grid of `n³` nodes with spacing `h`, centred on a world point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// Nodes per axis (odd, ≥ 3).
    pub n: usize,
    /// Node spacing (m).
    pub h: f32,
    /// World position of node (0, 0, 0).
    pub origin: Vec3,
}

impl Grid {
    /// A grid of `n` nodes per axis spanning `centre ± half_extent` on every axis.
    ///
    /// # Panics
    /// If `n` is even or below 3, or `half_extent` is not positive and finite (callers
    /// validate user input first).
    pub fn centred(centre: Vec3, half_extent: f32, n: usize) -> Self {
        assert!(
            n >= 3 && n % 2 == 1,
            "grid needs an odd node count ≥ 3, got {n}"
        );
        assert!(
            half_extent.is_finite() && half_extent > 0.0,
            "grid half extent must be positive, got {half_extent}"
        );
        let h = 2.0 * half_extent / (n - 1) as f32;
        Self {
            n,
            h,
            origin: centre - Vec3::splat(half_extent),
        }
    }

    /// Total number of nodes, `n³`.
    #[inline]
    pub fn len(&self) -> usize {
        self.n * self.n * self.n
    }

    /// Always false: a grid has at least 27 nodes.
    #[inline]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Linear index of node (i, j, k).
    #[inline]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.n * (j + self.n * k)
    }

    /// World position of node (i, j, k).
    #[inline]
    pub fn node_position(&self, i: usize, j: usize, k: usize) -> Vec3 {
        self.origin + self.h * Vec3::new(i as f32, j as f32, k as f32)
    }

    /// World position of the centre node (the blast point).
    pub fn centre(&self) -> Vec3 {
        let c = (self.n - 1) / 2;
        self.node_position(c, c, c)
    }

    /// Half the edge length.
    pub fn half_extent(&self) -> f32 {
        0.5 * self.h * (self.n - 1) as f32
    }

    /// Continuous grid coordinates of a world point (node units).
    #[inline]
    pub fn to_grid(&self, p: Vec3) -> Vec3 {
        (p - self.origin) / self.h
    }
}

impl Grid {
    /// The default half extent of a blast's grid: 3 × the radius of the fragments' bounding
    /// sphere, and at least 1.5 × the farthest fragment vertex from the blast along any axis, so
    /// that a blast placed off the model still covers it; `size` without fragments.
    pub fn default_extent(points: &[Vec3], blast: Vec3, size: f32) -> f32 {
        let Some(&first) = points.first() else {
            return size;
        };
        let (lo, hi) = points
            .iter()
            .fold((first, first), |(l, h), &p| (l.min(p), h.max(p)));
        let centre = 0.5 * (lo + hi);
        // One square root for the farthest point (the same value: the root is monotonic and
        // correctly rounded), not one per point.
        let r = points
            .iter()
            .fold(0.0f32, |m, p| m.max((*p - centre).length_squared()))
            .sqrt();
        let reach = (lo - blast).abs().max((hi - blast).abs()).max_element();
        let e = (3.0 * r).max(1.5 * reach);
        if e > 0.0 && e.is_finite() {
            e
        } else {
            size
        }
    }
}
