//! Seed placement: area-weighted candidates, then farthest-point selection.
//!
//! ```text
//! density      ρ(x) = (1 + s) / (1 + s · |x − b| / R)     (b: blast point, s: bias strength,
//!                                                          R: bounding radius; ρ ≡ 1 without focus)
//! candidates   M = max(8 N, 1024) points, triangle chosen with probability ∝ Aᵢ ρ(gᵢ),
//!              uniform inside it
//! selection    repeat N times: take the candidate maximising d(c)² ρ(c), where d(c) is its
//!              distance to the nearest seed chosen so far
//! ```
//!
//! Maximising `d √ρ` makes the local seed spacing ∝ 1/√ρ, i.e. seeds per area ∝ ρ. Only the
//! candidates within `d_max / √ρ_min` of a new seed can get closer to it, so each update visits
//! a small neighbourhood of a uniform grid: near-linear in M overall.

use crate::math::Length;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

use glam::Vec3;

/// The SplitMix64 generator (Steele, Lea & Flood 2014): tiny, fast, good enough for sampling,
/// identical on every platform.
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// Seed density bias around a blast point.
#[derive(Clone, Copy)]
pub struct Density {
    pub focus: Vec3,
    pub strength: f32,
    pub radius: f32,
}

impl Density {
    pub fn at(&self, x: Vec3) -> f32 {
        let s = self.strength;
        (1.0 + s) / (1.0 + s * x.dist(self.focus) / self.radius)
    }
}

/// Places up to `n` seeds on the triangles `tris` (indices into `pos`). Fewer come back only
/// when the candidates run out of distinct points (a surface far too small for `n`).
pub fn place(
    pos: &[Vec3],
    tris: &[[u32; 3]],
    areas: &[f64],
    n: usize,
    seed: u64,
    density: Option<Density>,
) -> Vec<Vec3> {
    let rho = |x: Vec3| density.map_or(1.0, |d| d.at(x));
    // Cumulative sampling weights.
    let mut cdf = Vec::with_capacity(tris.len());
    let mut total = 0.0f64;
    for (t, &a) in tris.iter().zip(areas) {
        let g = (pos[t[0] as usize] + pos[t[1] as usize] + pos[t[2] as usize]) / 3.0;
        total += a * f64::from(rho(g));
        cdf.push(total);
    }
    let m = (8 * n).max(1024);
    let mut rng = SplitMix64::new(seed ^ 0x6a09_e667_f3bc_c908);
    let mut cand = Vec::with_capacity(m);
    for _ in 0..m {
        let u = rng.next_f64() * total;
        let i = cdf.partition_point(|&c| c <= u).min(tris.len() - 1);
        let [a, b, c] = tris[i].map(|k| pos[k as usize]);
        let r1 = rng.next_f64().sqrt() as f32;
        let r2 = rng.next_f64() as f32;
        cand.push(a * (1.0 - r1) + b * (r1 * (1.0 - r2)) + c * (r1 * r2));
    }
    let weight: Vec<f32> = cand.iter().map(|&c| rho(c)).collect();
    let rho_min = weight.iter().copied().fold(f32::INFINITY, f32::min);
    farthest_points(&cand, &weight, rho_min, n)
}

/// Uniform grid over points, CSR layout.
struct Grid {
    lo: Vec3,
    inv_h: f32,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    fn new(pts: &[Vec3]) -> Self {
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for &p in pts {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let ext = (hi - lo).max(Vec3::splat((hi - lo).max_element() * 1e-3 + 1e-30));
        let h = (ext.x * ext.y * ext.z / pts.len() as f32).cbrt();
        let dims = [0, 1, 2].map(|k| ((ext[k] / h).ceil() as usize).clamp(1, 1024));
        let inv_h = 1.0 / h;
        let mut grid = Self {
            lo,
            inv_h,
            dims,
            start: Vec::new(),
            items: Vec::new(),
        };
        let ncell = dims[0] * dims[1] * dims[2];
        let cell_of: Vec<usize> = pts.iter().map(|&p| grid.flat(grid.cell(p))).collect();
        let mut start = vec![0u32; ncell + 1];
        for &c in &cell_of {
            start[c + 1] += 1;
        }
        for k in 0..ncell {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; pts.len()];
        for (i, &c) in cell_of.iter().enumerate() {
            items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        grid.start = start;
        grid.items = items;
        grid
    }

    fn cell(&self, p: Vec3) -> [usize; 3] {
        let q = (p - self.lo) * self.inv_h;
        [0, 1, 2].map(|k| (q[k].max(0.0) as usize).min(self.dims[k] - 1))
    }

    fn flat(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }
}

fn farthest_points(cand: &[Vec3], weight: &[f32], rho_min: f32, n: usize) -> Vec<Vec3> {
    let grid = Grid::new(cand);
    let mut d2 = vec![f32::INFINITY; cand.len()];
    let mut prio = vec![f32::INFINITY; cand.len()];
    let mut taken = vec![false; cand.len()];
    let mut heap: BinaryHeap<(u32, Reverse<u32>)> = BinaryHeap::with_capacity(cand.len() * 2);
    let mut seeds = Vec::with_capacity(n);
    let mut next = Some((f32::INFINITY, 0u32));
    while let Some((p2, c)) = next {
        if seeds.len() == n {
            break;
        }
        let ci = c as usize;
        taken[ci] = true;
        let s = cand[ci];
        seeds.push(s);
        // Every candidate that can move closer lies within this radius.
        let r = (p2 / rho_min).sqrt();
        let (a, b) = if r.is_finite() {
            (grid.cell(s - Vec3::splat(r)), grid.cell(s + Vec3::splat(r)))
        } else {
            ([0; 3], grid.dims.map(|d| d - 1))
        };
        for z in a[2]..=b[2] {
            for y in a[1]..=b[1] {
                let row = grid.flat([a[0], y, z]);
                let (from, to) = (grid.start[row], grid.start[row + b[0] - a[0] + 1]);
                for &j in &grid.items[from as usize..to as usize] {
                    let ju = j as usize;
                    if taken[ju] {
                        continue;
                    }
                    let d = cand[ju].distance_squared(s);
                    if d < d2[ju] {
                        d2[ju] = d;
                        prio[ju] = d * weight[ju];
                        heap.push((prio[ju].to_bits(), Reverse(j)));
                    }
                }
            }
        }
        next = None;
        while let Some((bits, Reverse(j))) = heap.pop() {
            let ju = j as usize;
            if taken[ju] || prio[ju].to_bits() != bits {
                continue; // stale entry
            }
            if bits != 0 {
                next = Some((prio[ju], j));
            }
            break;
        }
    }
    seeds
}
