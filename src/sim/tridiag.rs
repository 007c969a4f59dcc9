//! The Thomas algorithm (追赶法) for the constant-coefficient tridiagonal systems of the
//! Douglas scheme, factored once per (r, m).
//!
//! ```text
//!   (1 − r/2 δ²) x = d   on the m interior nodes of a grid line, x = 0 at both ends:
//!
//!   ⎡ 1+r   −r/2              ⎤ ⎡x₀  ⎤   ⎡d₀  ⎤
//!   ⎢ −r/2  1+r   −r/2        ⎥ ⎢x₁  ⎥ = ⎢d₁  ⎥
//!   ⎢        ⋱     ⋱     ⋱    ⎥ ⎢ ⋮  ⎥   ⎢ ⋮  ⎥
//!   ⎣              −r/2  1+r  ⎦ ⎣xₘ₋₁⎦   ⎣dₘ₋₁⎦
//!
//!   forward:  w₀ = 1/(1+r),  wᵢ = 1/((1+r) − (r/2)² wᵢ₋₁)      (pivots, inverted)
//!             d'₀ = d₀ w₀,   d'ᵢ = (dᵢ + (r/2) d'ᵢ₋₁) wᵢ
//!   backward: xₘ₋₁ = d'ₘ₋₁,  xᵢ = d'ᵢ + (r/2) wᵢ xᵢ₊₁
//! ```
//!
//! The matrix is strictly diagonally dominant for every r ≥ 0, so the pivots never vanish and
//! the elimination is stable without pivoting. The factors depend only on (r, m): the solver
//! computes them once and applies them to every line; [`ThomasFactors::solve`] is the
//! one-line reference, and `field` applies the same recurrences to many lines at once.

use super::lanes::F4;

/// Pre-computed forward-elimination factors for `(1 − r/2 δ²)` on `m` unknowns.
#[derive(Clone, Debug, PartialEq)]
pub struct ThomasFactors {
    /// `r/2`, the magnitude of the off-diagonal.
    pub half_r: f32,
    /// Inverted pivots `wᵢ`.
    pub inv_pivot: Vec<f32>,
    /// Back-substitution factors `(r/2)·wᵢ`.
    pub back: Vec<f32>,
}

impl ThomasFactors {
    /// Factors for mesh ratio `r ≥ 0` and `m ≥ 1` unknowns.
    ///
    /// # Panics
    /// If `r` is negative or not finite, or `m` is 0.
    pub fn new(r: f32, m: usize) -> Self {
        assert!(
            r.is_finite() && r >= 0.0,
            "mesh ratio must be finite and ≥ 0, got {r}"
        );
        assert!(m >= 1, "a tridiagonal system needs at least one unknown");
        let half_r = 0.5 * f64::from(r);
        let diag = 1.0 + f64::from(r);
        let mut inv_pivot = Vec::with_capacity(m);
        let mut back = Vec::with_capacity(m);
        let mut w = 1.0 / diag;
        for i in 0..m {
            if i > 0 {
                w = 1.0 / (diag - half_r * half_r * w);
            }
            inv_pivot.push(w as f32);
            back.push((half_r * w) as f32);
        }
        Self {
            half_r: half_r as f32,
            inv_pivot,
            back,
        }
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.inv_pivot.len()
    }

    /// Always false (`m ≥ 1`).
    pub fn is_empty(&self) -> bool {
        self.inv_pivot.is_empty()
    }

    /// Solves one system in place: `d` holds the right-hand side and receives `x`.
    ///
    /// # Panics
    /// If `d.len()` differs from the factored size.
    pub fn solve(&self, d: &mut [f32]) {
        assert_eq!(d.len(), self.len(), "right-hand side length");
        let m = d.len();
        d[0] *= self.inv_pivot[0];
        for i in 1..m {
            d[i] = (d[i] + self.half_r * d[i - 1]) * self.inv_pivot[i];
        }
        for i in (0..m - 1).rev() {
            d[i] += self.back[i] * d[i + 1];
        }
    }

    /// Solves the interior rows of an n × n plane in place, each row one system: row j
    /// (nodes j·n + i, j = 1 … n−2) holds its right-hand side at i = 1 … n−2, and its face
    /// node i = 0 enters the first step as the elimination's predecessor, as in
    /// [`ThomasFactors::solve_rows_scalar`], whose arithmetic this repeats operation for
    /// operation (so the results are bit-identical). Four rows go at a time through 4 × 4
    /// tiles turned on their side, so that each step of the recurrence is one four-lane
    /// multiply and add instead of four strided scalar ones. Natively (SSE) this measured
    /// about 12 % off the 65³ Douglas step; in Chromium (simd128) about 10 %, now that the
    /// tiles' loads and stores carry no bounds checks (see `group_lines`; before, the scalar
    /// form was the faster there).
    ///
    /// # Panics
    /// If `n − 2` differs from the factored size or `plane` is shorter than n².
    pub fn solve_rows(&self, plane: &mut [f32], n: usize) {
        assert!(
            n >= 3 && self.len() == n - 2 && plane.len() >= n * n,
            "plane size"
        );
        let mut j0 = 1;
        while j0 + GROUP * LANES < n {
            let rows = &mut plane[j0 * n..(j0 + GROUP * LANES) * n];
            self.forward::<GROUP>(rows, n);
            self.backward::<GROUP>(rows, n);
            j0 += GROUP * LANES;
        }
        while j0 + LANES < n {
            let rows = &mut plane[j0 * n..(j0 + LANES) * n];
            self.forward::<1>(rows, n);
            self.backward::<1>(rows, n);
            j0 += LANES;
        }
        self.rows_scalar(plane, n, j0..n - 1);
    }

    /// The reference for [`ThomasFactors::solve_rows`]: the recurrences along i, one node of
    /// every row after another.
    ///
    /// # Panics
    /// As [`ThomasFactors::solve_rows`].
    pub fn solve_rows_scalar(&self, plane: &mut [f32], n: usize) {
        assert!(
            n >= 3 && self.len() == n - 2 && plane.len() >= n * n,
            "plane size"
        );
        self.rows_scalar(plane, n, 1..n - 1);
    }

    fn rows_scalar(&self, plane: &mut [f32], n: usize, rows: std::ops::Range<usize>) {
        let hr = self.half_r;
        for i in 1..n - 1 {
            let w = self.inv_pivot[i - 1];
            for j in rows.clone() {
                let p = j * n + i;
                plane[p] = (plane[p] + hr * plane[p - 1]) * w;
            }
        }
        for i in (1..n - 2).rev() {
            let b = self.back[i - 1];
            for j in rows.clone() {
                let p = j * n + i;
                plane[p] += b * plane[p + 1];
            }
        }
    }

    /// Forward elimination of `G` groups of four rows (`rows` holds 4G lines of n nodes):
    /// the groups' chains are independent, so one group's multiply runs while another's
    /// waits.
    #[inline(always)]
    fn forward<const G: usize>(&self, rows: &mut [f32], n: usize) {
        let hr = F4::splat(self.half_r);
        let mut lines = group_lines::<G>(rows, n);
        let mut carry: [F4; G] = std::array::from_fn(|g| column(&lines[g], 0));
        let mut i0 = 1;
        while i0 + LANES < n {
            let w = &self.inv_pivot[i0 - 1..i0 - 1 + LANES];
            for (four, carry) in lines.iter_mut().zip(&mut carry) {
                let mut cols = F4::transpose(load_tile(four, i0));
                for (col, &w) in cols.iter_mut().zip(w) {
                    *col = col.add(hr.mul(*carry)).mul(F4::splat(w));
                    *carry = *col;
                }
                store_tile(four, i0, F4::transpose(cols));
            }
            i0 += LANES;
        }
        let hr = self.half_r;
        for i in i0..n - 1 {
            let w = self.inv_pivot[i - 1];
            for line in lines.iter_mut().flatten() {
                line[i] = (line[i] + hr * line[i - 1]) * w;
            }
        }
    }

    /// Back-substitution of `G` groups of four rows, from the last unknown (which it keeps)
    /// down.
    #[inline(always)]
    fn backward<const G: usize>(&self, rows: &mut [f32], n: usize) {
        let mut lines = group_lines::<G>(rows, n);
        let mut carry: [F4; G] = std::array::from_fn(|g| column(&lines[g], n - 2));
        // Nodes i < end are still to do; i = n−2 is the last unknown.
        let mut end = n - 2;
        while end > LANES {
            let i0 = end - LANES;
            let b = &self.back[i0 - 1..i0 - 1 + LANES];
            for (four, carry) in lines.iter_mut().zip(&mut carry) {
                let mut cols = F4::transpose(load_tile(four, i0));
                for (col, &b) in cols.iter_mut().zip(b).rev() {
                    *col = col.add(F4::splat(b).mul(*carry));
                    *carry = *col;
                }
                store_tile(four, i0, F4::transpose(cols));
            }
            end = i0;
        }
        for i in (1..end).rev() {
            let b = self.back[i - 1];
            for line in lines.iter_mut().flatten() {
                line[i] += b * line[i + 1];
            }
        }
    }
}

/// Rows in one chain of the recurrence: the width of SSE and of wasm's simd128.
const LANES: usize = 4;
/// Chains run side by side, enough to cover the add-then-multiply latency.
const GROUP: usize = 2;

/// `rows` (4G lines of `n` nodes) as G groups of four lines. Every line is exactly `n` long,
/// so the tiles' loads and stores below need no bounds checks of their own inside the loops
/// (`i0 + 4 < n` there): a third of the x-lines' instructions were those checks.
#[inline(always)]
fn group_lines<const G: usize>(rows: &mut [f32], n: usize) -> [[&mut [f32]; LANES]; G] {
    let mut lines = rows.chunks_exact_mut(n);
    std::array::from_fn(|_| std::array::from_fn(|_| lines.next().expect("4G lines of n nodes")))
}

/// Node `i` of four lines as lanes.
#[inline(always)]
fn column(four: &[&mut [f32]; LANES], i: usize) -> F4 {
    F4::load(&std::array::from_fn::<f32, LANES, _>(|m| four[m][i]))
}

/// Nodes `i0 … i0+3` of four lines, a line per entry.
#[inline(always)]
fn load_tile(four: &[&mut [f32]; LANES], i0: usize) -> [F4; LANES] {
    std::array::from_fn(|m| F4::load(&four[m][i0..i0 + LANES]))
}

#[inline(always)]
fn store_tile(four: &mut [&mut [f32]; LANES], i0: usize, tile: [F4; LANES]) {
    for (line, row) in four.iter_mut().zip(tile) {
        row.store(&mut line[i0..i0 + LANES]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tiled row solver against the scalar one, bit for bit, on every plane size from 3
    /// to 40 and the bench sizes, for small and large ratios.
    #[test]
    fn rows_in_tiles_are_bit_identical_to_the_scalar_reference() {
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 40) as f32 / (1u64 << 23) as f32 - 1.0
        };
        for n in (3..=40).chain([65, 129]) {
            for r in [0.0f32, 0.37, 6.0, 1e4] {
                let f = ThomasFactors::new(r, n - 2);
                let plane: Vec<f32> = (0..n * n).map(|_| next() * 100.0).collect();
                let (mut a, mut b) = (plane.clone(), plane);
                f.solve_rows(&mut a, n);
                f.solve_rows_scalar(&mut b, n);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a), bits(&b), "n = {n}, r = {r}");
            }
        }
    }

    /// Multiplies by (1 − r/2 δ²) with zero ends, for residual checks.
    fn apply(r: f32, x: &[f32]) -> Vec<f32> {
        let m = x.len();
        (0..m)
            .map(|i| {
                let l = if i > 0 { x[i - 1] } else { 0.0 };
                let rr = if i + 1 < m { x[i + 1] } else { 0.0 };
                (1.0 + r) * x[i] - 0.5 * r * (l + rr)
            })
            .collect()
    }

    #[test]
    fn solves_to_round_off_for_small_and_huge_ratios() {
        for &r in &[0.0f32, 0.3, 1.0, 10.0, 1000.0] {
            for &m in &[1usize, 2, 3, 19, 127] {
                let f = ThomasFactors::new(r, m);
                let d: Vec<f32> = (0..m).map(|i| ((i * 7919) % 13) as f32 - 6.0).collect();
                let mut x = d.clone();
                f.solve(&mut x);
                let back = apply(r, &x);
                let scale = d.iter().fold(1.0f32, |a, v| a.max(v.abs()));
                for (b, e) in back.iter().zip(&d) {
                    assert!(
                        (b - e).abs() <= 1e-5 * scale * (1.0 + r),
                        "r={r} m={m}: {b} vs {e}"
                    );
                }
            }
        }
    }
}
