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
//! one-line reference, and `field` and `plane` apply the same recurrences to many lines at
//! once.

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
    /// node i = 0 enters the first step as the elimination's predecessor. The recurrences run
    /// along i, one node of every row after another (strided, scalar): the reference the
    /// Douglas step's tiles (`plane::sweep`) are tested against bit for bit, and what planes
    /// too small for them use.
    ///
    /// # Panics
    /// If `n − 2` differs from the factored size or `plane` is shorter than n².
    pub fn solve_rows(&self, plane: &mut [f32], n: usize) {
        assert!(
            n >= 3 && self.len() == n - 2 && plane.len() >= n * n,
            "plane size"
        );
        let hr = self.half_r;
        for i in 1..n - 1 {
            let w = self.inv_pivot[i - 1];
            for j in 1..n - 1 {
                let p = j * n + i;
                plane[p] = (plane[p] + hr * plane[p - 1]) * w;
            }
        }
        for i in (1..n - 2).rev() {
            let b = self.back[i - 1];
            for j in 1..n - 1 {
                let p = j * n + i;
                plane[p] += b * plane[p + 1];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
