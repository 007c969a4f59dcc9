//! The air-speed field behind the blast front and its Douglas ADI time step (docs/method.md §2–§3).
//!
//! ```text
//!   ∂v/∂t = a (∂²v/∂x² + ∂²v/∂y² + ∂²v/∂z²) + c                                   (4)
//!
//!   Douglas scheme, delta form, r = a τ / h²,  δx² v = v(i+1) − 2 v(i) + v(i−1):
//!     S          = r (δx² + δy² + δz²) vⁿ + τ c
//!     (1 − r/2 δx²) Δ*  = S
//!     (1 − r/2 δy²) Δ** = Δ*
//!     (1 − r/2 δz²) Δ   = Δ**
//!     vⁿ⁺¹ = max(vⁿ + Δ, 0)                     (speed cannot be negative; Δ = 0 on faces)
//!
//!   gradient: central differences inside, one-sided on the faces
//!   v(x, y, z, 0) = u  where |x − blast| ≤ R,  0 elsewhere (anti-aliased over one cell h);
//!   v = 0 on all six faces
//! ```
//!
//! The delta form is algebraically identical to the §3 three-line form: O(τ² + h²),
//! unconditionally stable. Each fractional step is a set of independent tridiagonal solves,
//! one per grid line, all sharing one [`ThomasFactors`].
//!
//! Memory layout and order of work: x is the fastest axis. Everything except the last
//! back-substitution happens plane by plane (a z-plane of a 65³ grid is 17 KB): S, the
//! x-lines and the y elimination for plane k go through `plane::sweep`, a group of rows at
//! a time in 4 × 4 tiles (the x recurrence runs across four rows per SIMD register); then
//! the y back-substitution runs on whole rows and the z forward elimination against the
//! plane before (k − 1 or k + 1) on the whole plane. A single backward pass over the planes
//! finishes the z solve and updates v, each finished plane kept in one of two plane buffers
//! (the next plane finished reads it) rather than written back into Δ. Behind it, one plane
//! back, the same pass does the next step's work up to the z elimination on each plane
//! whose neighbours are final, so the z recurrence runs up the planes on one step and down
//! on the next: one pass over the grid a step instead of two (v read once instead of twice,
//! Δ's plane still in cache when it is rewritten; −6 … −12 % a step at 193³ and 257³, where
//! the grid outgrows the cache, none at 129³ on a 32 MB L3).
//! Planes too small for the tiles (n < 6) take the same arithmetic one pass after another,
//! which is also what the tiles are tested against. No allocation happens per step.

use std::borrow::Cow;
use std::ops::{Add, Mul, Sub};

use glam::{Vec3, Vec4};

use super::grid::Grid;
use super::plane;
use super::sweep::{finish_plane, stencil_row, Forward, Order};
use super::tridiag::ThomasFactors;
use crate::math::{greater, non_negative};

/// The speed field on a [`Grid`] with its Douglas stepper and the sampled speed/gradient.
#[derive(Clone, Debug)]
pub struct Field {
    grid: Grid,
    /// Mesh ratio r = a τ / h².
    r: f32,
    tau: f32,
    c: f32,
    clamp: bool,
    factors: ThomasFactors,
    /// Speed vⁿ at every node (m/s).
    v: Vec<f32>,
    /// Scratch for S → Δ* → Δ** → the z elimination; zero on the faces. Between steps, while
    /// `pending`, it holds the next step's z elimination (stale otherwise); the z
    /// back-substitution's results go to `finished`, a plane at a time.
    delta: Vec<f32>,
    /// Per node `(v, ∂v/∂x, ∂v/∂y, ∂v/∂z)`, what trilinear sampling reads while `fresh`.
    sampled: Vec<Vec4>,
    /// Whether `sampled` is of the current speeds: false after anything that changed them
    /// without the gradient ([`Field::douglas`], [`Field::explicit_sweep`]), when sampling computes the corners it reads from the speeds
    /// instead.
    fresh: bool,
    /// Second speed buffer for [`Field::explicit_sweep`], allocated on first use.
    spare: Vec<f32>,
    /// Scratch for `plane::sweep`: one group of rows' S, and their x forward results by
    /// column.
    scratch: Vec<f32>,
    /// Two z-planes for the last pass: the plane it has just finished, and the one it is
    /// finishing.
    finished: Vec<f32>,
    /// Whether `delta` holds the next step's forward work (everything but the z
    /// back-substitution), done by the last step's pass for the current speeds.
    pending: bool,
    /// Steps taken; their parity is the order of the next step's z elimination (even: up
    /// the planes).
    steps: u64,
}

impl Field {
    /// Memory per grid node (bytes): speed, scratch, `(v, ∇v)` and the explicit sweep's spare
    /// (two z-planes for the last pass and a few rows for `plane::sweep` come on top).
    pub const BYTES_PER_NODE: usize = 4 + 4 + 16 + 4;

    /// A zero field on `grid` for diffusivity `a` (m²/s), source term `c` (m/s²) and step
    /// `tau` (s); speeds are clamped at 0 after each step.
    ///
    /// # Panics
    /// If `a`, `tau` or `c` is not finite, `a < 0` or `tau ≤ 0` (validate user input first).
    pub fn new(grid: Grid, a: f32, c: f32, tau: f32) -> Self {
        assert!(
            a.is_finite() && a >= 0.0,
            "diffusivity must be finite and ≥ 0, got {a}"
        );
        assert!(
            tau.is_finite() && tau > 0.0,
            "time step must be positive, got {tau}"
        );
        assert!(c.is_finite(), "source term must be finite, got {c}");
        let r = a * tau / (grid.h * grid.h);
        let len = grid.len();
        Self {
            grid,
            r,
            tau,
            c,
            clamp: true,
            factors: ThomasFactors::new(r, grid.n - 2),
            v: vec![0.0; len],
            delta: vec![0.0; len],
            sampled: vec![Vec4::ZERO; len],
            fresh: true,
            spare: Vec::new(),
            scratch: plane::scratch(grid.n),
            finished: vec![0.0; 2 * grid.n * grid.n],
            pending: false,
            steps: 0,
        }
    }

    /// Sets the paper's initial condition: speed `u` inside the sphere of `radius` around the
    /// grid centre, 0 outside and on the faces; resets the step count and the gradient.
    ///
    /// The sphere is anti-aliased over one node spacing: a node at distance d gets
    /// `u · clamp(½ + (R − d)/h, 0, 1)`, about the share of its cell inside the sphere, so the
    /// source's strength grows smoothly with R instead of jumping when R crosses a shell of
    /// nodes (a sphere many cells wide is the paper's sharp one).
    pub fn set_sphere(&mut self, u: f32, radius: f32) {
        let g = self.grid;
        let c = (g.n - 1) / 2;
        let h = f64::from(g.h);
        let r = f64::from(radius);
        for k in 0..g.n {
            for j in 0..g.n {
                for i in 0..g.n {
                    // Integer node offsets keep the sphere exactly symmetric under axis
                    // swaps and reflections.
                    let off = |q: usize| (q as f64 - c as f64).powi(2);
                    let d = h * (off(i) + off(j) + off(k)).sqrt();
                    let w = (0.5 + (r - d) / h).clamp(0.0, 1.0);
                    let face = [i, j, k].iter().any(|&q| q == 0 || q == g.n - 1);
                    self.v[g.index(i, j, k)] = if face { 0.0 } else { (f64::from(u) * w) as f32 };
                }
            }
        }
        self.steps = 0;
        self.speeds_set();
    }

    /// Puts the field back to a state it had after `steps` steps: `speed` at every node
    /// ([`Grid::index`] order, as [`Field::speed`] gives it). Refreshes the gradient.
    ///
    /// # Errors
    /// `speed` has not one value per node.
    pub fn restore(&mut self, speed: &[f32], steps: u64) -> Result<(), String> {
        if speed.len() != self.v.len() {
            return Err(format!(
                "a field of {} nodes cannot take {} values",
                self.v.len(),
                speed.len()
            ));
        }
        self.v.copy_from_slice(speed);
        self.steps = steps;
        self.speeds_set();
        Ok(())
    }

    /// Sets the speed at every node, faces included, from a function of the node position
    /// (for tests and custom sources). Face values act as fixed Dirichlet data: the Douglas
    /// step never changes them (Δ = 0 on the faces). Refreshes the gradient.
    pub fn set_with(&mut self, mut f: impl FnMut(Vec3) -> f32) {
        let g = self.grid;
        for k in 0..g.n {
            for j in 0..g.n {
                for i in 0..g.n {
                    self.v[g.index(i, j, k)] = f(g.node_position(i, j, k));
                }
            }
        }
        self.steps = 0;
        self.speeds_set();
    }

    /// After the speeds were set from outside: no forward work is pending (the z order follows
    /// the step count, so a restored field steps bit for bit as the one it was saved from),
    /// the gradient is recomputed.
    fn speeds_set(&mut self) {
        self.pending = false;
        self.spare.clear();
        self.update_gradient();
    }

    /// Whether speeds are clamped at 0 after each step (default true, docs/method.md §2).
    pub fn set_clamp(&mut self, clamp: bool) {
        self.clamp = clamp;
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Mesh ratio r = a τ / h².
    pub fn mesh_ratio(&self) -> f32 {
        self.r
    }

    /// The source term per step, τ c (m/s).
    pub fn source_per_step(&self) -> f32 {
        self.tau * self.c
    }

    /// Whether speeds are clamped at 0 after each step.
    pub fn clamps(&self) -> bool {
        self.clamp
    }

    /// The Thomas factors of the line solves, shared by every line.
    pub fn factors(&self) -> &ThomasFactors {
        &self.factors
    }

    /// Steps taken since the initial condition.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Whether the next step's z elimination runs up the planes (even step counts) or down.
    fn upward(&self) -> bool {
        self.steps.is_multiple_of(2)
    }

    /// Speed at every node, index [`Grid::index`].
    pub fn speed(&self) -> &[f32] {
        &self.v
    }

    /// Speed and gradient `(v, ∂v/∂x, ∂v/∂y, ∂v/∂z)` at every node.
    ///
    /// # Panics
    /// After [`Field::douglas`] or [`Field::explicit_sweep`] alone, until
    /// [`Field::refresh_gradient`]: the table is not of the current speeds then
    /// ([`Field::sampled_now`] computes it).
    pub fn sampled(&self) -> &[Vec4] {
        assert!(self.fresh, "the gradient was deferred: refresh it first");
        &self.sampled
    }

    /// [`Field::sampled`], computed from the speeds when a step deferred the gradient.
    pub fn sampled_now(&self) -> Cow<'_, [Vec4]> {
        if self.fresh {
            Cow::Borrowed(&self.sampled)
        } else {
            Cow::Owned((0..self.v.len()).map(|idx| self.node(idx)).collect())
        }
    }

    /// Whether [`Field::sampled`] is of the current speeds (for the tests: `sample` and
    /// `sampled_now` look themselves).
    #[cfg(test)]
    fn gradient_is_fresh(&self) -> bool {
        self.fresh
    }

    /// Largest speed on the grid.
    pub fn max_speed(&self) -> f32 {
        self.v.iter().fold(0.0f32, |m, &v| greater(m, v))
    }

    /// Advances one Douglas step of τ, clamps, and recomputes the gradient.
    pub fn step(&mut self) {
        self.douglas();
        self.update_gradient();
    }

    /// Recomputes the gradient table if a step deferred it.
    pub fn refresh_gradient(&mut self) {
        if !self.fresh {
            self.update_gradient();
        }
    }

    /// The Douglas ADI update vⁿ → vⁿ⁺¹; counts a step. It defers the gradient table: until
    /// [`Field::refresh_gradient`], sampling computes the eight corners it reads from the
    /// speeds, the same numbers as the table (fewer operations while few points are sampled a
    /// step: a few hundred fragments on a 21³ grid).
    pub fn douglas(&mut self) {
        self.douglas_with(plane::fits(self.grid.n));
    }

    /// [`Field::douglas`] with each plane's right-hand side, x-lines and y elimination in
    /// tiles (`plane::sweep`) or one pass after another, which gives the same bits and is
    /// what the tiles are tested against.
    ///
    /// The z-lines' Thomas recurrence alternates direction from step to step: a step whose
    /// forward elimination runs up the planes finishes them from the top down, and the next
    /// step eliminates from the top down, each plane as soon as the planes around it are
    /// final. So one pass over the grid finishes a step and does the next one's forward
    /// work (`pending`), where the same order every step would need two.
    fn douglas_with(&mut self, tiles: bool) {
        self.fresh = false;
        let ctx = Forward {
            factors: &self.factors,
            r: self.r,
            tc: self.tau * self.c,
            n: self.grid.n,
            tiles,
        };
        let order = Order {
            n: self.grid.n,
            up: self.upward(),
        };
        let v = &mut self.v;
        let d = &mut self.delta;
        let scratch = &mut self.scratch;
        if !self.pending {
            for m in 0..order.len() {
                ctx.plane(v, d, scratch, order, m);
            }
        }

        // The z back-substitution, last position first, and the update vⁿ⁺¹ = vⁿ + Δ in the
        // same pass (the last position has nothing beyond it to substitute). Each finished
        // plane goes to one of two plane buffers, which stay in cache, rather than back into
        // Δ: only the next plane finished reads it. Behind it, as soon as a plane's
        // neighbours are final, the next step's forward work on it, in the opposite order.
        let nn = ctx.n * ctx.n;
        let (back, clamp, last) = (&self.factors.back, self.clamp, order.len() - 1);
        let next_order = order.reversed();
        let (odd, even) = self.finished.split_at_mut(nn);
        let mut bufs = [even, odd];
        for m in (0..=last).rev() {
            let k = order.plane(m);
            let vk = &mut v[k * nn..(k + 1) * nn];
            let cur = &d[k * nn..(k + 1) * nn];
            let beyond = if m == last {
                None
            } else {
                bufs.swap(0, 1);
                let [out, from] = &mut bufs;
                let next: &[f32] = if m + 1 == last {
                    let q = order.plane(last);
                    &d[q * nn..(q + 1) * nn]
                } else {
                    from
                };
                Some((back[m], next, &mut **out))
            };
            if clamp {
                finish_plane::<true>(vk, cur, beyond);
            } else {
                finish_plane::<false>(vk, cur, beyond);
            }
            // Plane `order.plane(m + 1)` now has its neighbours final: the next step's
            // position last − m − 1.
            if m < last {
                ctx.plane(v, d, scratch, next_order, last - m - 1);
            }
        }
        ctx.plane(v, d, scratch, next_order, last);
        self.pending = true;
        self.steps += 1;
        // Face nodes of the interior planes were updated with Δ = 0 and keep their values.
    }

    /// One explicit (FTCS) 7-point update vⁿ⁺¹ = vⁿ + r Δ_h vⁿ + τ c, clamped like
    /// [`Field::douglas`]. Stable only for r ≤ 1/6; kept as the memory-bound reference the
    /// Douglas step is measured against, and as a cross-check in tests.
    pub fn explicit_sweep(&mut self) {
        self.fresh = false;
        self.pending = false;
        let n = self.grid.n;
        let nn = n * n;
        let (r, tc) = (self.r, self.tau * self.c);
        if self.spare.len() != self.v.len() {
            self.spare.clone_from(&self.v); // same face values; the interior is overwritten
        }
        let v = &self.v;
        let out = &mut self.spare;
        for k in 1..n - 1 {
            let (vb, vc, va) = (
                &v[(k - 1) * nn..k * nn],
                &v[k * nn..(k + 1) * nn],
                &v[(k + 1) * nn..(k + 2) * nn],
            );
            for j in 1..n - 1 {
                let row = j * n;
                let at = k * nn + row;
                stencil_row(
                    vb,
                    vc,
                    va,
                    row,
                    n,
                    &mut out[at + 1..at + n - 1],
                    |c, lap| non_negative(c + r * lap + tc),
                );
            }
        }
        std::mem::swap(&mut self.v, &mut self.spare);
        self.steps += 1;
    }

    /// Recomputes `(v, ∇v)` at every node: central differences inside, one-sided on faces
    /// ([`gradient_at`] node by node, the interior rows in contiguous slices).
    pub fn update_gradient(&mut self) {
        let n = self.grid.n;
        let nn = n * n;
        let half = 0.5 * (1.0 / self.grid.h);
        let v = &self.v;
        let out = &mut self.sampled;
        let grid = &self.grid;
        let general =
            |i: usize, j: usize, k: usize| gradient_at(v, grid, grid.index(i, j, k), [i, j, k]);
        for k in 0..n {
            for j in 0..n {
                let row = k * nn + j * n;
                out[row] = general(0, j, k);
                out[row + n - 1] = general(n - 1, j, k);
                if j == 0 || j == n - 1 || k == 0 || k == n - 1 {
                    for i in 1..n - 1 {
                        out[row + i] = general(i, j, k);
                    }
                    continue;
                }
                // Interior row: every neighbour exists, no branches, contiguous slices (the
                // same arithmetic as `gradient_at`'s central differences).
                let c = &v[row + 1..row + n - 1];
                let (xm, xp) = (&v[row..row + n - 2], &v[row + 2..row + n]);
                let (ym, yp) = (&v[row - n + 1..row - 1], &v[row + n + 1..row + 2 * n - 1]);
                let (zm, zp) = (
                    &v[row - nn + 1..row - nn + n - 1],
                    &v[row + nn + 1..row + nn + n - 1],
                );
                let o = &mut out[row + 1..row + n - 1];
                for q in 0..n - 2 {
                    o[q] = Vec4::new(
                        c[q],
                        (xp[q] - xm[q]) * half,
                        (yp[q] - ym[q]) * half,
                        (zp[q] - zm[q]) * half,
                    );
                }
            }
        }
        self.fresh = true;
    }

    /// `(v, ∇v)` at node `idx`, as [`Field::update_gradient`] puts it in the table.
    #[inline]
    fn node(&self, idx: usize) -> Vec4 {
        let n = self.grid.n;
        let ijk = [idx % n, (idx / n) % n, idx / (n * n)];
        gradient_at(&self.v, &self.grid, idx, ijk)
    }

    /// Trilinear interpolation of `(v, ∂v/∂x, ∂v/∂y, ∂v/∂z)` at world point `p`;
    /// zero outside the grid (and for non-finite `p`).
    #[inline]
    pub fn sample(&self, p: Vec3) -> Vec4 {
        if self.fresh {
            sample_trilinear(&self.grid, &self.sampled, p)
        } else {
            trilinear(&self.grid, p, |idx, ijk| {
                gradient_at(&self.v, &self.grid, idx, ijk)
            })
        }
    }

    /// The speed alone at world point `p`: `sample(p).x`, bit for bit, at an eighth of the
    /// work where the gradient is deferred (smoke and dust read only the speed).
    pub fn speed_at(&self, p: Vec3) -> f32 {
        trilinear(&self.grid, p, |idx, _| self.v[idx])
    }
}

/// `(v, ∂v/∂x, ∂v/∂y, ∂v/∂z)` at node `idx` = (i, j, k) of speeds `v` on `grid`: central
/// differences inside, one-sided on the faces.
#[inline]
fn gradient_at(v: &[f32], grid: &Grid, idx: usize, [i, j, k]: [usize; 3]) -> Vec4 {
    let n = grid.n;
    let inv_h = 1.0 / grid.h;
    let half = 0.5 * inv_h;
    // One-sided at the ends, central inside, along a line with stride `s`.
    let diff = |q: usize, s: usize| -> f32 {
        if q == 0 {
            (v[idx + s] - v[idx]) * inv_h
        } else if q == n - 1 {
            (v[idx] - v[idx - s]) * inv_h
        } else {
            (v[idx + s] - v[idx - s]) * half
        }
    };
    Vec4::new(v[idx], diff(i, 1), diff(j, n), diff(k, n * n))
}

/// Trilinear interpolation of per-node values on `grid`; zero outside it.
#[inline]
pub fn sample_trilinear(grid: &Grid, values: &[Vec4], p: Vec3) -> Vec4 {
    trilinear(grid, p, |idx, _| values[idx])
}

/// Trilinear interpolation at `p` of the per-node values `at(index, [i, j, k])`; zero outside
/// the grid.
#[inline(always)]
fn trilinear<T>(grid: &Grid, p: Vec3, at: impl Fn(usize, [usize; 3]) -> T) -> T
where
    T: Copy + Default + Add<Output = T> + Sub<Output = T> + Mul<f32, Output = T>,
{
    let n = grid.n;
    // × 1/h rather than ÷ h: the reciprocal does not wait for the point.
    let g = (p - grid.origin) * (1.0 / grid.h);
    let top = (n - 1) as f32;
    // Written so that NaN fails every comparison and lands outside.
    if !(g.x >= 0.0 && g.y >= 0.0 && g.z >= 0.0 && g.x <= top && g.y <= top && g.z <= top) {
        return T::default();
    }
    let i = (g.x as usize).min(n - 2);
    let j = (g.y as usize).min(n - 2);
    let k = (g.z as usize).min(n - 2);
    let f = g - Vec3::new(i as f32, j as f32, k as f32);
    let base = i + n * (j + n * k);
    let nn = n * n;
    let lerp = |a: T, b: T, t: f32| a + (b - a) * t;
    let corner = |di: usize, dj: usize, dk: usize| {
        at(base + di + n * dj + nn * dk, [i + di, j + dj, k + dk])
    };
    let c00 = lerp(corner(0, 0, 0), corner(1, 0, 0), f.x);
    let c10 = lerp(corner(0, 1, 0), corner(1, 1, 0), f.x);
    let c01 = lerp(corner(0, 0, 1), corner(1, 0, 1), f.x);
    let c11 = lerp(corner(0, 1, 1), corner(1, 1, 1), f.x);
    lerp(lerp(c00, c10, f.y), lerp(c01, c11, f.y), f.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A Douglas step written the plain way on a copy: S node by node, then each line's
    /// Thomas recurrence along x, then y, then z (up the planes or down, as the field's next
    /// step), then vⁿ + Δ on the interior planes.
    fn reference_step(f: &Field) -> Vec<f32> {
        let (n, v) = (f.grid.n, &f.v);
        let nn = n * n;
        let (r, tc, hr) = (f.r, f.tau * f.c, f.factors.half_r);
        let (w, b) = (&f.factors.inv_pivot, &f.factors.back);
        let mut d = vec![0.0f32; v.len()];
        for k in 1..n - 1 {
            for j in 1..n - 1 {
                for i in 1..n - 1 {
                    let p = k * nn + j * n + i;
                    let lap = v[p - 1] + v[p + 1] + v[p - n] + v[p + n] + v[p - nn] + v[p + nn]
                        - 6.0 * v[p];
                    d[p] = r * lap + tc;
                }
            }
        }
        // The line through `base` with stride `s`, its nodes 0 … n − 1 in the recurrence's
        // order (reversed or not), unknowns 1 … n − 2.
        let solve = |d: &mut [f32], base: usize, s: usize, reversed: bool| {
            let at = |q: usize| base + s * if reversed { n - 1 - q } else { q };
            for q in 1..n - 1 {
                d[at(q)] = (d[at(q)] + hr * d[at(q - 1)]) * w[q - 1];
            }
            for q in (1..n - 2).rev() {
                d[at(q)] += b[q - 1] * d[at(q + 1)];
            }
        };
        for a in 1..n - 1 {
            for c in 1..n - 1 {
                solve(&mut d, a * nn + c * n, 1, false);
            }
        }
        for a in 1..n - 1 {
            for c in 1..n - 1 {
                solve(&mut d, a * nn + c, n, false);
            }
        }
        for a in 1..n - 1 {
            for c in 1..n - 1 {
                solve(&mut d, a * n + c, nn, !f.upward());
            }
        }
        let mut out = v.clone();
        for p in nn..(n - 1) * nn {
            let x = v[p] + d[p];
            out[p] = if f.clamp { non_negative(x) } else { x };
        }
        out
    }

    /// `douglas` against [`reference_step`], bit for bit: the last pass's plane buffers, the
    /// clamped and unclamped update, the tiles and the passes one after another (n < 6).
    #[test]
    fn douglas_is_bit_identical_to_the_line_by_line_step() {
        let mut next = crate::sim::uniform(0x5851_f42d_4c95_7f2d);
        for n in [3, 5, 7, 9, 11, 21, 33, 65] {
            for (a, clamp) in [(0.004, true), (0.2, false), (50.0, true), (400.0, false)] {
                let grid = Grid::centred(Vec3::ZERO, 0.5, n);
                let mut f = Field::new(grid, a, -3.0, 0.01);
                f.set_clamp(clamp);
                f.set_with(|_| next() * 90.0 - 10.0);
                for step in 0..4 {
                    let want = reference_step(&f);
                    f.douglas();
                    assert_eq!(bits(&f.v), bits(&want), "n = {n}, a = {a}, step {step}");
                }
            }
        }
    }

    /// The same over random grids and hostile parameters: n odd from 3 to 41, the mesh ratio
    /// from 10⁻⁴ to 10⁴, sources of either sign, clamped or not, speeds from 0 to 10⁶ with
    /// some negative and some exactly 0, the face values nonzero; five steps each, so both z
    /// orders and the pending work run several times.
    #[test]
    fn douglas_matches_the_reference_over_random_grids_and_parameters() {
        let mut next = crate::sim::uniform(0x9e37_79b9_7f4a_7c15);
        for case in 0..60 {
            let n = 3 + 2 * (next() * 19.0) as usize;
            let grid = Grid::centred(Vec3::ZERO, 0.5, n);
            let r = 10f32.powf(next() * 8.0 - 4.0);
            let tau = 10f32.powf(next() * 4.0 - 5.0);
            let a = r * grid.h * grid.h / tau;
            let c = (next() - 0.5) * 10f32.powf(next() * 6.0);
            let mut f = Field::new(grid, a, c, tau);
            f.set_clamp(next() < 0.5);
            let scale = 10f32.powf(next() * 6.0);
            f.set_with(|_| {
                let x = next();
                if x < 0.1 {
                    0.0
                } else {
                    (x - 0.2) * scale
                }
            });
            for step in 0..5 {
                let want = reference_step(&f);
                f.douglas();
                assert_eq!(
                    bits(&f.v),
                    bits(&want),
                    "case {case}: n = {n}, r = {r}, τ c = {}, clamp {}, step {step}",
                    tau * c,
                    f.clamp
                );
            }
        }
    }

    fn bits(v: &[f32]) -> Vec<u32> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// A field restored from another's speeds and step count, with none of its pending
    /// forward work, takes the same steps bit for bit, whether the other was advanced by
    /// `step` or by `douglas` alone; so does one whose speeds were set again between steps.
    #[test]
    fn a_restored_field_steps_as_the_one_it_was_saved_from() {
        for n in [3, 5, 9, 33] {
            let grid = Grid::centred(Vec3::ZERO, 0.5, n);
            let mut f = Field::new(grid, 0.3, -3.0, 0.01);
            f.set_sphere(50.0, 0.2);
            let mut g = f.clone();
            for step in 0..5 {
                let mut restored = Field::new(grid, 0.3, -3.0, 0.01);
                restored.restore(f.speed(), f.steps()).unwrap();
                if step % 2 == 0 {
                    f.step();
                    g.step();
                } else {
                    f.douglas();
                    g.douglas();
                }
                restored.step();
                assert_eq!(bits(&restored.v), bits(&f.v), "n = {n}, step {step}");
                assert_eq!(bits(&g.v), bits(&f.v), "n = {n}, step {step}, clone");
            }
            // Speeds set anew drop the pending work made for the old ones.
            let mut fresh = Field::new(grid, 0.3, -3.0, 0.01);
            g.set_sphere(20.0, 0.1);
            fresh.set_sphere(20.0, 0.1);
            g.step();
            fresh.step();
            assert_eq!(bits(&g.v), bits(&fresh.v), "n = {n}, set anew");
        }
    }

    /// Sampling after a step that deferred the gradient gives the table's bits: points inside,
    /// on the faces, edges and corners (one-sided differences), and outside; `sampled_now`
    /// gives the table.
    #[test]
    fn deferred_gradient_samples_are_the_tables() {
        let mut next = crate::sim::uniform(0x1234_5678_9abc_def1);
        for n in [3, 5, 21, 33] {
            let grid = Grid::centred(Vec3::new(0.3, -2.0, 7.0), 0.5, n);
            let mut table = Field::new(grid, 0.2, -3.0, 0.01);
            table.set_with(|_| next() * 90.0);
            let mut deferred = table.clone();
            for _ in 0..3 {
                table.step();
                deferred.douglas();
                assert!(!deferred.gradient_is_fresh());
                let (lo, size) = (grid.origin, grid.h * (n - 1) as f32);
                for m in 0..2000 {
                    let t = Vec3::new(next(), next(), next()) * 1.2 - Vec3::splat(0.1);
                    // Every tenth point snapped onto a face, edge or corner of the grid.
                    let t = if m % 10 == 0 {
                        t.round().clamp(Vec3::ZERO, Vec3::ONE)
                    } else {
                        t
                    };
                    let p = lo + t * size;
                    let (a, b) = (table.sample(p), deferred.sample(p));
                    assert_eq!(
                        a.to_array().map(f32::to_bits),
                        b.to_array().map(f32::to_bits)
                    );
                }
                let bits = |s: &[Vec4]| -> Vec<u32> {
                    s.iter()
                        .flat_map(|q| q.to_array())
                        .map(f32::to_bits)
                        .collect()
                };
                assert_eq!(bits(table.sampled()), bits(&deferred.sampled_now()));
            }
            deferred.refresh_gradient();
            assert!(deferred.gradient_is_fresh());
            assert_eq!(table.sampled(), deferred.sampled());
        }
    }

    /// The tiled passes against the one-after-another ones, bit for bit: every odd n from 3
    /// to 41 and the bench sizes (the row groups' overlaps; `plane`'s own test takes even n
    /// too), ratios from 0 to about 7·10⁴, random speeds (the faces too), clamped and not.
    #[test]
    fn tiled_passes_are_bit_identical_to_the_passes_one_after_another() {
        let mut next = crate::sim::uniform(0x9e37_79b9_7f4a_7c15);
        for n in (3..=41).step_by(2).chain([65, 129]) {
            for (a, clamp) in [
                (0.0, true),
                (0.004, true),
                (0.2, false),
                (50.0, true),
                (400.0, false),
            ] {
                let grid = Grid::centred(Vec3::ZERO, 0.5, n);
                let mut tiled = Field::new(grid, a, -3.0, 0.01);
                tiled.set_clamp(clamp);
                tiled.set_with(|_| next() * 90.0 - 10.0);
                let mut plain = tiled.clone();
                for step in 0..2 {
                    tiled.douglas_with(plane::fits(n));
                    plain.douglas_with(false);
                    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(
                        bits(&tiled.v),
                        bits(&plain.v),
                        "n = {n}, r = {}, step {step}",
                        tiled.r
                    );
                    assert_eq!(bits(&tiled.delta), bits(&plain.delta), "n = {n}, Δ");
                }
            }
        }
    }
}
