//! The Douglas step's work on one z-plane (docs/method.md §3): the right-hand side, the
//! x-lines and the y-lines' forward elimination, a group of rows at a time while the group is
//! in L1, in 4 × 4 tiles.
//!
//! ```text
//!   for each group of 4G rows (G groups of four):
//!     pass 1, row by row:    S = r (δx² + δy² + δz²) vⁿ + τ c                  → rhs scratch
//!     pass 2, i ascending:   a tile of four rows turned on its side (a lane per row)
//!                            x forward:  d'ᵢ = (Sᵢ + (r/2) d'ᵢ₋₁) wᵢ             → turned scratch
//!     pass 3, i descending:  x backward: xᵢ = d'ᵢ + (r/2) wᵢ xᵢ₊₁                ← turned scratch
//!                            turned back (a lane per node of a row)
//!                            y forward:  Δ*ⱼ = (xⱼ + (r/2) Δ*ⱼ₋₁) wⱼ              → plane
//! ```
//!
//! Before this module the same arithmetic made four passes over the whole plane (S into the
//! plane, the x recurrences in 4 × 4 tiles in place, forward and back, the y elimination over
//! it), turned each tile four times and left the rows that did not fill a group of four to a
//! strided scalar loop. Here the forward x results stay turned in the scratch, so each tile
//! turns twice, and the y elimination starts from the rows still in registers. Every node gets the operations of
//! the one-after-another form in the same order, so the results are bit-identical (`Field`'s
//! unit test compares them).
//!
//! S goes through a scratch of its own, rows `pitch` apart, rather than straight from vⁿ into
//! the tiles: the tiles would read 26 rows of vⁿ at once, which at n = 129 (rows 516 bytes
//! apart, all on the same few L1 sets) measured 15 % slower than the separate passes.
//!
//! Rows go in groups of `4 G`; a plane whose row count is not a multiple takes its last group
//! overlapping the one before, and a line whose count of interior nodes is not a multiple of
//! four ends with a tile overlapping the last full one. Both overlaps are harmless because
//! each pass recomputes a node from inputs it does not overwrite: S from vⁿ, the x recurrence
//! from S or the turned scratch, and the y elimination from the finished row before the
//! group.

use super::lanes::F4;
use super::tridiag::ThomasFactors;

/// Lanes of [`F4`]: rows in one chain of the x recurrence, nodes in one row of a tile.
const LANES: usize = 4;
/// The most groups of four rows [`groups`] takes (the scratch is sized for it).
const MAX_GROUPS: usize = 4;

/// The groups of four rows whose x recurrences run side by side, to cover the
/// add-then-multiply latency, for `rows` interior rows: four where they cover the rows in no
/// more rows than two would (the last group overlaps the one before), otherwise two, or one in
/// small planes.
fn groups(rows: usize) -> usize {
    let covered = |span: usize| rows.div_ceil(span) * span;
    if rows >= 4 * LANES && covered(4 * LANES) <= covered(2 * LANES) {
        4
    } else if rows >= 2 * LANES {
        2
    } else {
        1
    }
}

/// Whether the tiles apply: at least four interior nodes per line (n ≥ 6).
pub fn fits(n: usize) -> bool {
    n >= LANES + 2
}

/// Scratch [`sweep`] needs for planes of `n × n` nodes.
pub fn scratch(n: usize) -> Vec<f32> {
    vec![0.0; MAX_GROUPS * LANES * (n + pitch(n))]
}

/// Row pitch of the right-hand side's rows in the scratch: n rounded up to four, plus four,
/// so that rows do not fall on the same L1 sets when n − 1 is a power of two.
fn pitch(n: usize) -> usize {
    n.div_ceil(LANES) * LANES + LANES
}

/// The three planes of vⁿ around the one being solved (k − 1, k, k + 1), n² nodes each.
pub struct Around<'a> {
    pub below: &'a [f32],
    pub centre: &'a [f32],
    pub above: &'a [f32],
}

/// Writes into `plane` (n² nodes, zero on its faces, which it leaves alone), for the interior
/// of one z-plane, the x-lines' solution Δ* = (1 − r/2 δx²)⁻¹ S, S = r Δ_h vⁿ + `tc`, taken
/// through the y-lines' forward elimination (their back-substitution is the caller's).
/// `scratch` comes from [`scratch`].
///
/// # Panics
/// If `n` does not [`fit`](fits), the factors are not for n − 2 unknowns, or a slice is short.
pub fn sweep(
    f: &ThomasFactors,
    (r, tc): (f32, f32),
    v: &Around<'_>,
    n: usize,
    plane: &mut [f32],
    scratch: &mut [f32],
) {
    let nn = n * n;
    // The unchecked loads and stores below are at nodes (j, i), 0 ≤ j < n, 0 ≤ i ≤ n − 4, of
    // an n²-node plane; at column i < n of a group g < G of the turned scratch (its
    // first 4 G n floats); or at node i ≤ n − 3 of row m < 4 G of the rhs scratch (the rest,
    // rows `pitch` ≥ n apart). These sizes are what makes them safe.
    assert!(
        fits(n)
            && f.len() == n - 2
            && plane.len() >= nn
            && scratch.len() >= MAX_GROUPS * LANES * (n + pitch(n))
            && [v.below, v.centre, v.above].iter().all(|p| p.len() >= nn),
        "plane sweep sizes"
    );
    let k = Kernel {
        v,
        f,
        r: F4::splat(r),
        tc: F4::splat(tc),
        hr: F4::splat(f.half_r),
        n,
    };
    match groups(n - 2) {
        4 => k.rows::<4>(plane, scratch),
        2 => k.rows::<2>(plane, scratch),
        _ => k.rows::<1>(plane, scratch),
    }
}

struct Kernel<'a> {
    v: &'a Around<'a>,
    f: &'a ThomasFactors,
    r: F4,
    tc: F4,
    hr: F4,
    n: usize,
}

impl Kernel<'_> {
    /// Every interior row, `4 G` at a time; the last group overlaps the one before.
    #[inline(always)]
    fn rows<const G: usize>(&self, plane: &mut [f32], scratch: &mut [f32]) {
        let n = self.n;
        let span = G * LANES;
        let mut j0 = 1;
        let (turned, rhs) = scratch.split_at_mut(G * LANES * n);
        loop {
            let start = j0.min(n - 1 - span);
            self.rhs_rows::<G>(start, rhs);
            self.forward::<G>(rhs, turned);
            self.backward::<G>(start, turned, plane);
            if start + span >= n - 1 {
                break;
            }
            j0 += span;
        }
    }

    /// Pass 1: S on the interior of rows j0 … j0 + 4G − 1, row by row into `rhs` (row m at m·pitch,
    /// node i at i − 1), four nodes at a time; a row whose interior is not a multiple of four
    /// ends with four nodes overlapping the ones before.
    #[inline(always)]
    fn rhs_rows<const G: usize>(&self, j0: usize, rhs: &mut [f32]) {
        let (n, len, p) = (self.n, self.n - 2, pitch(self.n));
        for m in 0..G * LANES {
            let (at, out) = ((j0 + m) * n + 1, m * p);
            // SAFETY (both stores): row j0 + m ≤ n − 2 at nodes 1 + q … q + 4 ≤ n − 2 and
            // their neighbours, in the planes `sweep` asserts n² long; row m < 4G of the rhs
            // scratch at q + 4 ≤ n − 2 < pitch.
            let mut q = 0;
            while q + LANES <= len {
                unsafe { self.rhs_four(at + q).store_at(rhs, out + q) };
                q += LANES;
            }
            if q < len {
                let q = len - LANES;
                unsafe { self.rhs_four(at + q).store_at(rhs, out + q) };
            }
        }
    }

    /// S at the four nodes from plane index `at`.
    ///
    /// # Safety
    /// `at − n ≥ 0` and `at + n + 4 ≤ n²`, which the planes' lengths `sweep` asserts cover.
    #[inline(always)]
    unsafe fn rhs_four(&self, at: usize) -> F4 {
        let (v, n) = (self.v, self.n);
        // SAFETY: the caller's contract; every load is within at − n … at + n + 3.
        unsafe {
            let lap = F4::load_at(v.centre, at - 1)
                .add(F4::load_at(v.centre, at + 1))
                .add(F4::load_at(v.centre, at - n))
                .add(F4::load_at(v.centre, at + n))
                .add(F4::load_at(v.below, at))
                .add(F4::load_at(v.above, at))
                .sub(F4::splat(6.0).mul(F4::load_at(v.centre, at)));
            self.r.mul(lap).add(self.tc)
        }
    }

    /// Pass 2 for the group's rows: S from `rhs`, turned, through the x forward elimination
    /// into `turned` (column i of group g at `4 (g n + i)`). The lines' face node i = 0 is
    /// zero.
    #[inline(always)]
    fn forward<const G: usize>(&self, rhs: &[f32], turned: &mut [f32]) {
        let n = self.n;
        let mut carry = [F4::splat(0.0); G];
        let mut i0 = 1;
        while i0 + LANES < n {
            self.forward_tile(i0, 0, rhs, turned, &mut carry);
            i0 += LANES;
        }
        if i0 < n - 1 {
            // The last n − 1 − i0 columns, in a tile that overlaps the last full one.
            let from = LANES - (n - 1 - i0);
            self.forward_tile(n - 1 - LANES, from, rhs, turned, &mut carry);
        }
    }

    /// Lanes `from …` of the tile at `i0`, for every group.
    #[inline(always)]
    fn forward_tile<const G: usize>(
        &self,
        i0: usize,
        from: usize,
        rhs: &[f32],
        turned: &mut [f32],
        carry: &mut [F4; G],
    ) {
        let (n, p) = (self.n, pitch(self.n));
        let w = splat4(&self.f.inv_pivot[i0 - 1..i0 - 1 + LANES]);
        for (g, carry) in carry.iter_mut().enumerate() {
            let at = LANES * g * p + i0 - 1;
            // SAFETY: rows 4g … 4g + 3 < 4G at nodes i0 − 1 … i0 + 2 ≤ n − 3 < pitch, within
            // the scratch `sweep` asserts.
            let mut cols = unsafe {
                F4::transpose([
                    F4::load_at(rhs, at),
                    F4::load_at(rhs, at + p),
                    F4::load_at(rhs, at + 2 * p),
                    F4::load_at(rhs, at + 3 * p),
                ])
            };
            for c in from..LANES {
                cols[c] = cols[c].add(self.hr.mul(*carry)).mul(w[c]);
                *carry = cols[c];
                // SAFETY: g < G and i0 + c < n, within the scratch `sweep` asserts.
                unsafe { cols[c].store_at(turned, LANES * (g * n + i0 + c)) };
            }
        }
    }

    /// Pass 3 for rows `j0 … j0 + 4G − 1`: the x back-substitution from `turned`, turned
    /// back into rows, and the y forward elimination down the rows, starting from the
    /// finished row j0 − 1.
    #[inline(always)]
    fn backward<const G: usize>(&self, j0: usize, turned: &[f32], plane: &mut [f32]) {
        let n = self.n;
        // The last unknown (i = n − 2) keeps its forward value.
        let mut carry: [F4; G] =
            // SAFETY: g < G and n − 2 < n, within the scratch `sweep` asserts.
            std::array::from_fn(|g| unsafe { F4::load_at(turned, LANES * (g * n + n - 2)) });
        // The tile holding the last unknown first (its last lane is that unknown), then the
        // full tiles down to i = 1. Where that first tile overlaps the last full one, its
        // columns left of the live ones are stored unfinished and overwritten afterwards.
        let full = (n - 2) / LANES;
        let live = (n - 2) % LANES;
        let lo = if live > 0 { LANES - live } else { 0 };
        let last = n - 1 - LANES;
        self.backward_tile(j0, last, (lo, LANES - 1), turned, plane, &mut carry);
        let mut t = if live > 0 { full } else { full - 1 };
        while t > 0 {
            t -= 1;
            self.backward_tile(j0, 1 + LANES * t, (0, LANES), turned, plane, &mut carry);
        }
    }

    /// Lanes `lo … hi − 1` of the tile at `i0`, highest first, for every group; then the
    /// tile's rows through the y elimination.
    #[inline(always)]
    fn backward_tile<const G: usize>(
        &self,
        j0: usize,
        i0: usize,
        (lo, hi): (usize, usize),
        turned: &[f32],
        plane: &mut [f32],
        carry: &mut [F4; G],
    ) {
        let (n, f) = (self.n, self.f);
        let b = splat4(&f.back[i0 - 1..i0 - 1 + LANES]);
        // SAFETY (every access below): rows j0 − 1 … j0 + 4G − 1 ≤ n − 2 at columns
        // i0 … i0 + 3 ≤ n − 2 of the plane; columns i0 … i0 + 3 < n of groups g < G of the
        // scratch; both within the sizes `sweep` asserts.
        let mut prev = unsafe { F4::load_at(plane, (j0 - 1) * n + i0) };
        for (g, carry) in carry.iter_mut().enumerate() {
            let at = LANES * (g * n + i0);
            let mut cols = unsafe {
                [
                    F4::load_at(turned, at),
                    F4::load_at(turned, at + LANES),
                    F4::load_at(turned, at + 2 * LANES),
                    F4::load_at(turned, at + 3 * LANES),
                ]
            };
            for c in (lo..hi).rev() {
                cols[c] = cols[c].add(b[c].mul(*carry));
                *carry = cols[c];
            }
            let j = j0 + LANES * g;
            let w = splat4(&f.inv_pivot[j - 1..j - 1 + LANES]);
            for (m, x) in F4::transpose(cols).into_iter().enumerate() {
                prev = x.add(self.hr.mul(prev)).mul(w[m]);
                unsafe { prev.store_at(plane, (j + m) * n + i0) };
            }
        }
    }
}

/// Four factors, each in every lane.
#[inline(always)]
fn splat4(x: &[f32]) -> [F4; LANES] {
    let x = &x[..LANES];
    [
        F4::splat(x[0]),
        F4::splat(x[1]),
        F4::splat(x[2]),
        F4::splat(x[3]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `sweep` against the passes one after another (S node by node,
    /// `ThomasFactors::solve_rows`, the y elimination row by row), bit for bit, for every n from
    /// 6 to 40: even n too, which no `Grid` has, so that every remainder of the interior by
    /// four (the columns' last tile) and by eight or sixteen (the rows' last group) runs.
    #[test]
    fn sweep_is_bit_identical_to_the_passes_one_after_another_for_every_n() {
        let mut uniform = crate::sim::uniform(0x2545_f491_4f6c_dd1d);
        let mut next = move || uniform() * 90.0 - 10.0;
        for n in 6..=40 {
            for r in [0.0f32, 0.3, 7.0, 5e4] {
                let f = ThomasFactors::new(r, n - 2);
                let tc = -0.03;
                let v: Vec<Vec<f32>> = (0..3)
                    .map(|_| (0..n * n).map(|_| next()).collect())
                    .collect();
                let around = Around {
                    below: &v[0],
                    centre: &v[1],
                    above: &v[2],
                };
                let mut tiled = vec![0.0; n * n];
                sweep(&f, (r, tc), &around, n, &mut tiled, &mut scratch(n));

                let mut plain = vec![0.0; n * n];
                for j in 1..n - 1 {
                    for i in 1..n - 1 {
                        let (at, c) = (j * n + i, &v[1]);
                        let lap =
                            c[at - 1] + c[at + 1] + c[at - n] + c[at + n] + v[0][at] + v[2][at]
                                - 6.0 * c[at];
                        plain[at] = r * lap + tc;
                    }
                }
                f.solve_rows(&mut plain, n);
                for j in 1..n - 1 {
                    let w = f.inv_pivot[j - 1];
                    for i in 0..n {
                        plain[j * n + i] =
                            (plain[j * n + i] + f.half_r * plain[(j - 1) * n + i]) * w;
                    }
                }
                let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&tiled), bits(&plain), "n = {n}, r = {r}");
            }
        }
    }
}
