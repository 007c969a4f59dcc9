//! Four `f32` lanes for the grid sweeps: SSE on x86-64 (its baseline), simd128 in wasm, a
//! plain array elsewhere. Explicit rather than left to the compiler: rustc's loop and SLP
//! vectorisers do not run at `opt-level = "s"`, the level the browser builds use for the
//! dependencies (and used for this crate), and the wasm's whole-line loops take this form
//! whatever the level (see [`EXPLICIT`]); and no compiler turns the x-lines' strided
//! recurrences into 4 × 4 tiles.
//!
//! Only IEEE add and multiply, each lane on its own, so a lane's result is bit-identical to
//! the same scalar expression (there is no fused multiply-add).

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
use core::arch::wasm32 as arch;
#[cfg(target_arch = "x86_64")]
use core::arch::x86_64 as arch;

/// Four lanes.
#[derive(Clone, Copy)]
pub struct F4(Inner);

/// Whether [`zip_update`]'s whole-line loops go through [`F4`] explicitly: only in wasm, where
/// the explicit form is what was measured; native builds vectorise those loops better
/// themselves. (The tiles of `plane` use [`F4`] on every target.)
pub const EXPLICIT: bool = cfg!(target_arch = "wasm32");

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
type Inner = arch::v128;
#[cfg(target_arch = "x86_64")]
type Inner = arch::__m128;
#[cfg(not(any(
    target_arch = "x86_64",
    all(target_arch = "wasm32", target_feature = "simd128")
)))]
type Inner = [f32; 4];

#[cfg(target_arch = "x86_64")]
impl F4 {
    /// `x` in every lane.
    #[inline(always)]
    pub fn splat(x: f32) -> Self {
        // SAFETY: SSE is part of the x86-64 baseline.
        Self(unsafe { arch::_mm_set1_ps(x) })
    }

    /// `s[0..4]`.
    #[inline(always)]
    pub fn load(s: &[f32]) -> Self {
        let s = &s[..4];
        // SAFETY: `s` holds four floats; the load is unaligned; SSE is baseline.
        Self(unsafe { arch::_mm_loadu_ps(s.as_ptr()) })
    }

    /// Writes the lanes to `s[0..4]`.
    #[inline(always)]
    pub fn store(self, s: &mut [f32]) {
        let s = &mut s[..4];
        // SAFETY: `s` holds four floats; the store is unaligned; SSE is baseline.
        unsafe { arch::_mm_storeu_ps(s.as_mut_ptr(), self.0) }
    }

    #[inline(always)]
    pub fn add(self, o: Self) -> Self {
        // SAFETY: as `splat`.
        Self(unsafe { arch::_mm_add_ps(self.0, o.0) })
    }

    #[inline(always)]
    pub fn sub(self, o: Self) -> Self {
        // SAFETY: as `splat`.
        Self(unsafe { arch::_mm_sub_ps(self.0, o.0) })
    }

    #[inline(always)]
    pub fn mul(self, o: Self) -> Self {
        // SAFETY: as `splat`.
        Self(unsafe { arch::_mm_mul_ps(self.0, o.0) })
    }

    /// Rows ↔ columns of the 4 × 4 block whose rows are `r`.
    #[inline(always)]
    pub fn transpose(r: [Self; 4]) -> [Self; 4] {
        use arch::{_mm_movehl_ps, _mm_movelh_ps, _mm_unpackhi_ps, _mm_unpacklo_ps};
        // SAFETY: as `splat`.
        unsafe {
            let t0 = _mm_unpacklo_ps(r[0].0, r[1].0);
            let t1 = _mm_unpacklo_ps(r[2].0, r[3].0);
            let t2 = _mm_unpackhi_ps(r[0].0, r[1].0);
            let t3 = _mm_unpackhi_ps(r[2].0, r[3].0);
            [
                Self(_mm_movelh_ps(t0, t1)),
                Self(_mm_movehl_ps(t1, t0)),
                Self(_mm_movelh_ps(t2, t3)),
                Self(_mm_movehl_ps(t3, t2)),
            ]
        }
    }
}

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
impl F4 {
    /// `x` in every lane.
    #[inline(always)]
    pub fn splat(x: f32) -> Self {
        Self(arch::f32x4_splat(x))
    }

    /// `s[0..4]`.
    #[inline(always)]
    pub fn load(s: &[f32]) -> Self {
        let s = &s[..4];
        // SAFETY: `s` holds 16 bytes; v128.load has no alignment requirement.
        Self(unsafe { arch::v128_load(s.as_ptr().cast()) })
    }

    /// Writes the lanes to `s[0..4]`.
    #[inline(always)]
    pub fn store(self, s: &mut [f32]) {
        let s = &mut s[..4];
        // SAFETY: `s` holds 16 bytes; v128.store has no alignment requirement.
        unsafe { arch::v128_store(s.as_mut_ptr().cast(), self.0) }
    }

    #[inline(always)]
    pub fn add(self, o: Self) -> Self {
        Self(arch::f32x4_add(self.0, o.0))
    }

    #[inline(always)]
    pub fn sub(self, o: Self) -> Self {
        Self(arch::f32x4_sub(self.0, o.0))
    }

    #[inline(always)]
    pub fn mul(self, o: Self) -> Self {
        Self(arch::f32x4_mul(self.0, o.0))
    }

    /// Rows ↔ columns of the 4 × 4 block whose rows are `r`.
    #[inline(always)]
    pub fn transpose(r: [Self; 4]) -> [Self; 4] {
        use arch::i32x4_shuffle as shuffle;
        let t0 = shuffle::<0, 4, 1, 5>(r[0].0, r[1].0);
        let t1 = shuffle::<0, 4, 1, 5>(r[2].0, r[3].0);
        let t2 = shuffle::<2, 6, 3, 7>(r[0].0, r[1].0);
        let t3 = shuffle::<2, 6, 3, 7>(r[2].0, r[3].0);
        [
            Self(shuffle::<0, 1, 4, 5>(t0, t1)),
            Self(shuffle::<2, 3, 6, 7>(t0, t1)),
            Self(shuffle::<0, 1, 4, 5>(t2, t3)),
            Self(shuffle::<2, 3, 6, 7>(t2, t3)),
        ]
    }
}

#[cfg(not(any(
    target_arch = "x86_64",
    all(target_arch = "wasm32", target_feature = "simd128")
)))]
impl F4 {
    /// `x` in every lane.
    #[inline(always)]
    pub fn splat(x: f32) -> Self {
        Self([x; 4])
    }

    /// `s[0..4]`.
    #[inline(always)]
    pub fn load(s: &[f32]) -> Self {
        Self([s[0], s[1], s[2], s[3]])
    }

    /// Writes the lanes to `s[0..4]`.
    #[inline(always)]
    pub fn store(self, s: &mut [f32]) {
        s[..4].copy_from_slice(&self.0);
    }

    #[inline(always)]
    pub fn add(self, o: Self) -> Self {
        Self(std::array::from_fn(|i| self.0[i] + o.0[i]))
    }

    #[inline(always)]
    pub fn sub(self, o: Self) -> Self {
        Self(std::array::from_fn(|i| self.0[i] - o.0[i]))
    }

    #[inline(always)]
    pub fn mul(self, o: Self) -> Self {
        Self(std::array::from_fn(|i| self.0[i] * o.0[i]))
    }

    /// Rows ↔ columns of the 4 × 4 block whose rows are `r`.
    #[inline(always)]
    pub fn transpose(r: [Self; 4]) -> [Self; 4] {
        std::array::from_fn(|c| Self(std::array::from_fn(|m| r[m].0[c])))
    }
}

impl F4 {
    /// `s[at..at + 4]`, without a bounds check of its own.
    ///
    /// # Safety
    /// `at + 4 ≤ s.len()`.
    #[inline(always)]
    pub unsafe fn load_at(s: &[f32], at: usize) -> Self {
        debug_assert!(at + 4 <= s.len(), "load at {at} of {}", s.len());
        // SAFETY: in bounds by the caller's contract.
        Self::load(unsafe { s.get_unchecked(at..at + 4) })
    }

    /// Writes the lanes to `s[at..at + 4]`, without a bounds check of its own.
    ///
    /// # Safety
    /// `at + 4 ≤ s.len()`.
    #[inline(always)]
    pub unsafe fn store_at(self, s: &mut [f32], at: usize) {
        debug_assert!(at + 4 <= s.len(), "store at {at} of {}", s.len());
        // SAFETY: in bounds by the caller's contract.
        self.store(unsafe { s.get_unchecked_mut(at..at + 4) });
    }
}

/// `out[q] = f(out[q], a[q])` over the shorter length. In wasm `f4` does four nodes at a
/// time and `f` the rest, so the two must be the same arithmetic; natively the compiler
/// vectorises `f`'s loop itself (measured faster than `f4` there: 0.56–0.59 against
/// 0.75–0.77 ms for the 65³ Douglas step).
#[inline(always)]
pub fn zip_update(
    out: &mut [f32],
    a: &[f32],
    f4: impl Fn(F4, F4) -> F4,
    f: impl Fn(f32, f32) -> f32,
) {
    if !EXPLICIT {
        let _ = f4;
        for (o, &x) in out.iter_mut().zip(a) {
            *o = f(*o, x);
        }
        return;
    }
    let len = out.len().min(a.len());
    let (out, a) = (&mut out[..len], &a[..len]);
    let mut q = 0;
    while q + 4 <= len {
        f4(F4::load(&out[q..]), F4::load(&a[q..])).store(&mut out[q..]);
        q += 4;
    }
    for (o, &x) in out[q..].iter_mut().zip(&a[q..]) {
        *o = f(*o, x);
    }
}

#[cfg(test)]
mod tests {
    use super::F4;

    #[test]
    fn lanes_add_multiply_and_transpose_as_scalars_do() {
        let rows: [[f32; 4]; 4] =
            std::array::from_fn(|m| std::array::from_fn(|c| 1.5 * m as f32 - c as f32 / 7.0));
        let v: [F4; 4] = std::array::from_fn(|m| F4::load(&rows[m]));
        let t = F4::transpose(v);
        for (c, col) in t.iter().enumerate() {
            let mut out = [0.0; 4];
            col.mul(F4::splat(0.3))
                .add(v[c])
                .sub(F4::splat(0.7))
                .store(&mut out);
            for m in 0..4 {
                let want = rows[m][c] * 0.3 + rows[c][m] - 0.7;
                assert_eq!(out[m].to_bits(), want.to_bits());
            }
        }
    }
}
