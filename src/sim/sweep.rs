//! The Douglas step's passes over the z-planes (see `field.rs` for the scheme and the order
//! of work): the order of the planes, the forward work on one plane (S, the x-lines and the
//! y-lines, the z elimination against the plane before), and the backward pass that finishes
//! the z solve and updates v.

use super::lanes::{zip_update, F4};
use super::plane;
use super::tridiag::ThomasFactors;
use crate::math::non_negative;

/// An order of the interior z-planes for the z-lines' Thomas recurrence: up (k = 1 … n − 2)
/// or down (k = n − 2 … 1). Position m of either order takes the factors' m-th pivot, so the
/// two solve the same system and differ only in rounding.
#[derive(Clone, Copy, Debug)]
pub(super) struct Order {
    pub(super) n: usize,
    pub(super) up: bool,
}

impl Order {
    /// Interior planes (positions).
    pub(super) fn len(self) -> usize {
        self.n - 2
    }

    /// The plane at position `m`.
    pub(super) fn plane(self, m: usize) -> usize {
        if self.up {
            1 + m
        } else {
            self.n - 2 - m
        }
    }

    pub(super) fn reversed(self) -> Self {
        Self {
            up: !self.up,
            ..self
        }
    }
}

/// What the forward work on a plane reads besides vⁿ and Δ.
pub(super) struct Forward<'a> {
    pub(super) factors: &'a ThomasFactors,
    pub(super) r: f32,
    pub(super) tc: f32,
    pub(super) n: usize,
    /// `plane::sweep`'s tiles, or the same arithmetic one pass after another.
    pub(super) tiles: bool,
}

impl Forward<'_> {
    /// The forward work on the plane at position `m` of `order`, written into its Δ plane:
    /// S = r (δx² + δy² + δz²) vⁿ + τ c, the x-lines, the y-lines (both directions), then
    /// the z elimination against the plane before it in `order`, finished by this work
    /// already.
    pub(super) fn plane(
        &self,
        v: &[f32],
        d: &mut [f32],
        scratch: &mut [f32],
        order: Order,
        m: usize,
    ) {
        let (n, f) = (self.n, self.factors);
        let nn = n * n;
        // The plane before in `order`: a face plane (Δ = 0) for m = 0.
        let k = order.plane(m);
        let before = if order.up { k - 1 } else { k + 1 };
        let (plane, prev) = if before < k {
            let (lo, hi) = d.split_at_mut(k * nn);
            (&mut hi[..nn], &lo[before * nn..(before + 1) * nn])
        } else {
            let (lo, hi) = d.split_at_mut(before * nn);
            (&mut lo[k * nn..(k + 1) * nn], &hi[..nn])
        };
        let vb = &v[(k - 1) * nn..k * nn];
        let vc = &v[k * nn..(k + 1) * nn];
        let va = &v[(k + 1) * nn..(k + 2) * nn];
        let (r, tc, hr) = (self.r, self.tc, f.half_r);

        if self.tiles {
            // S, the x-lines and the y elimination, three passes per group of rows.
            let around = plane::Around {
                below: vb,
                centre: vc,
                above: va,
            };
            plane::sweep(f, (r, tc), &around, n, plane, scratch);
        } else {
            // The same, one after another: S on the interior of the plane, the x-lines along
            // i, the y elimination over whole rows.
            for j in 1..n - 1 {
                let row = j * n;
                stencil_row(
                    vb,
                    vc,
                    va,
                    row,
                    n,
                    &mut plane[row + 1..row + n - 1],
                    |_, lap| r * lap + tc,
                );
            }
            f.solve_rows(plane, n);
            for j in 1..n - 1 {
                let (prev, cur) = plane.split_at_mut(j * n);
                eliminate(&mut cur[..n], &prev[(j - 1) * n..], hr, f.inv_pivot[j - 1]);
            }
        }

        // y back-substitution: whole rows at once.
        for j in (1..n - 2).rev() {
            let (cur, next) = plane.split_at_mut((j + 1) * n);
            substitute(&mut cur[j * n..], &next[..n], f.back[j - 1]);
        }

        // z forward elimination against the plane before.
        eliminate(plane, prev, hr, f.inv_pivot[m]);
    }
}

/// The 7-point Laplacian (unscaled, δx² + δy² + δz²) along the interior of grid row `row`
/// (= j·n) of plane `vc`, with `vb`/`va` the planes below and above; writes
/// `f(centre value, laplacian)` into `out` (the row's n − 2 interior nodes). Contiguous slices
/// only, so the loop vectorises.
#[inline(always)]
pub(super) fn stencil_row(
    vb: &[f32],
    vc: &[f32],
    va: &[f32],
    row: usize,
    n: usize,
    out: &mut [f32],
    f: impl Fn(f32, f32) -> f32,
) {
    let (at, len) = (row + 1, n - 2);
    let out = &mut out[..len];
    let c0 = &vc[at..at + len];
    let xm = &vc[at - 1..at - 1 + len];
    let xp = &vc[at + 1..at + 1 + len];
    let ym = &vc[at - n..at - n + len];
    let yp = &vc[at + n..at + n + len];
    let zm = &vb[at..at + len];
    let zp = &va[at..at + len];
    for q in 0..len {
        let lap = xm[q] + xp[q] + ym[q] + yp[q] + zm[q] + zp[q] - 6.0 * c0[q];
        out[q] = f(c0[q], lap);
    }
}

/// The elimination step of the Thomas recurrence across whole lines at once:
/// `cur = (cur + (r/2)·prev)·w`.
#[inline(always)]
pub(super) fn eliminate(cur: &mut [f32], prev: &[f32], hr: f32, w: f32) {
    let (hr4, w4) = (F4::splat(hr), F4::splat(w));
    zip_update(
        cur,
        prev,
        |c, p| c.add(hr4.mul(p)).mul(w4),
        |c, p| (c + hr * p) * w,
    );
}

/// The back-substitution step across whole lines at once: `cur += b·next`.
#[inline(always)]
pub(super) fn substitute(cur: &mut [f32], next: &[f32], b: f32) {
    let b4 = F4::splat(b);
    zip_update(cur, next, |c, q| c.add(b4.mul(q)), |c, q| c + b * q);
}

/// The last pass on one z-plane: vⁿ⁺¹ = vⁿ + Δ (clamped at 0 when `CLAMP`), Δ = `cur`, or,
/// with the plane finished before it (`next`, above or below), `out` = Δ = `cur` + b · `next`.
#[inline(always)]
pub(super) fn finish_plane<const CLAMP: bool>(
    vk: &mut [f32],
    cur: &[f32],
    beyond: Option<(f32, &[f32], &mut [f32])>,
) {
    let add = |x: f32, dx: f32| {
        if CLAMP {
            non_negative(x + dx)
        } else {
            x + dx
        }
    };
    match beyond {
        None => {
            for (x, &dx) in vk.iter_mut().zip(cur) {
                *x = add(*x, dx);
            }
        }
        Some((b, next, out)) => {
            for (((o, &c), &q), x) in out.iter_mut().zip(cur).zip(next).zip(vk) {
                let dx = c + b * q;
                *o = dx;
                *x = add(*x, dx);
            }
        }
    }
}
