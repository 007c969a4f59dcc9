//! Square roots, `max` and `min` through the instructions wasm has, with the same results;
//! weighted quantiles by selection.
//!
//! glam is built with `libm` so that its sines, cosines and exponentials give the same bits
//! natively and in wasm. That routes its `sqrt` through libm too, which on wasm32 with stable
//! Rust is a software routine (libm uses `f32.sqrt` only with its nightly-only intrinsics):
//! every `length`, `distance` and `normalize` there costs tens of instructions instead of
//! one. A square root is correctly rounded on every target (IEEE 754), so `f32::sqrt` gives
//! the bits libm's gives: the methods of [`Length`] are glam's own formulas with that root,
//! equal to glam's bit for bit (tests below).
//!
//! Likewise `f32::max` and `f32::min` are calls to `fmaxf` / `fminf` in wasm (wasm's
//! `f32.max` returns NaN where Rust's returns the other operand): [`non_negative`],
//! [`greater`] and [`lesser`] are a compare and a select, one `f32x4.pmax` / `pmin` per four
//! values once vectorised.
//!
//! [`weighted_quantile`] finds a weighted quantile by selection, in linear time, where a sort
//! would take n log n on the page's thread (the default blast point of a million triangles).
//!
//! [`Uniform`] is the one seeded generator of the crate and its tests (smoke and dust, random
//! grids and inputs): the same values on every run and target.

use glam::{DVec3, Quat, Vec3};

/// glam's `length`, `distance`, `normalize_or_zero` and `try_normalize`, bit for bit, with the
/// hardware square root (see the module doc).
pub trait Length: Sized {
    /// The scalar type.
    type Scalar;
    /// `self.length()`.
    fn norm(self) -> Self::Scalar;
    /// `self.distance(other)`.
    fn dist(self, other: Self) -> Self::Scalar;
    /// `self.normalize_or_zero()`.
    fn unit_or_zero(self) -> Self;
    /// `self.try_normalize()`.
    fn try_unit(self) -> Option<Self>;
}

macro_rules! length {
    ($v:ty, $s:ty) => {
        impl Length for $v {
            type Scalar = $s;
            #[inline(always)]
            fn norm(self) -> $s {
                self.dot(self).sqrt()
            }
            #[inline(always)]
            fn dist(self, other: Self) -> $s {
                (self - other).norm()
            }
            #[inline(always)]
            fn unit_or_zero(self) -> Self {
                self.try_unit().unwrap_or(Self::ZERO)
            }
            #[inline(always)]
            fn try_unit(self) -> Option<Self> {
                let rcp = 1.0 / self.norm();
                (rcp.is_finite() && rcp > 0.0).then(|| self * rcp)
            }
        }
    };
}
length!(Vec3, f32);
length!(DVec3, f64);

/// `q.normalize()` (glam's formula: `q · (1 / |q|)`), with the hardware square root.
#[inline(always)]
pub fn unit_quat(q: Quat) -> Quat {
    q * (1.0 / q.dot(q).sqrt())
}

/// `x.max(0.0)` as a compare and a select: the same value for every `x` (NaN gives 0) but −0,
/// which gives +0.
#[inline(always)]
pub fn non_negative(x: f32) -> f32 {
    if x > 0.0 {
        x
    } else {
        0.0
    }
}

/// `a.max(b)`, as a compare and a select, for every `b` (a NaN `b` gives `a`, as `max` does)
/// and every `a` but NaN: keep the operand that may be NaN second.
#[inline(always)]
pub fn greater(a: f32, b: f32) -> f32 {
    if b > a {
        b
    } else {
        a
    }
}

/// `a.min(b)`, as a compare and a select, for every `b` (a NaN `b` gives `a`, as `min` does)
/// and every `a` but NaN: keep the operand that may be NaN second.
#[inline(always)]
pub fn lesser(a: f32, b: f32) -> f32 {
    if b < a {
        b
    } else {
        a
    }
}

/// The least height `h` of `(height, weight)` pairs whose weights at heights ≤ `h` sum to
/// at least `target` (the last height when none does): what a sort by height and a running
/// sum give, found by repeated partition about a middle element, in expected linear time.
/// The pairs are reordered.
pub fn weighted_quantile(pairs: &mut [(f32, f32)], mut target: f32) -> f32 {
    let mut v = pairs;
    let mut last = f32::NAN;
    while !v.is_empty() {
        let mid = v.len() / 2;
        let (lo, pivot, hi) = v.select_nth_unstable_by(mid, |a, b| a.0.total_cmp(&b.0));
        let below: f32 = lo.iter().map(|p| p.1).sum();
        if below >= target && !lo.is_empty() {
            v = lo;
        } else if below + pivot.1 >= target {
            return pivot.0;
        } else {
            target -= below + pivot.1;
            last = pivot.0;
            v = hi;
        }
    }
    last
}

/// Uniform values from a xorshift64 generator: the same sequence from the same seed on every
/// run and target (shifts and integer-to-float conversions only).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Uniform(u64);

impl Uniform {
    /// A generator from `seed` (0, which xorshift never leaves, is replaced by a fixed odd
    /// constant).
    pub const fn new(seed: u64) -> Self {
        Self(if seed == 0 {
            0x9e37_79b9_7f4a_7c15
        } else {
            seed
        })
    }

    /// The next 64 raw bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// A value in [0, 1), 24 bits of it.
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// A direction uniform on the unit sphere.
    pub fn direction(&mut self) -> Vec3 {
        let z = 2.0 * self.next_f32() - 1.0;
        let a = std::f32::consts::TAU * self.next_f32();
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * libm::cosf(a), z, r * libm::sinf(a))
    }

    /// `x` rounded down or up at random, up with the chance of its fraction: the mean is `x`
    /// (a rate of 0.3 particles a step gives one about every third step). Negative and NaN
    /// give 0.
    pub fn round(&mut self, x: f32) -> u32 {
        if x.is_nan() || x <= 0.0 {
            return 0;
        }
        let whole = x.floor();
        let up = self.next_f32() < x - whole;
        whole.min(u32::MAX as f32) as u32 + u32::from(up)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What [`weighted_quantile`] stands for: sort by height, sum the weights in order.
    fn by_sorting(pairs: &[(f32, f32)], target: f32) -> f32 {
        let mut v = pairs.to_vec();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut sum = 0.0;
        for &(h, w) in &v {
            sum += w;
            if sum >= target {
                return h;
            }
        }
        v.last().map_or(f32::NAN, |p| p.0)
    }

    #[test]
    fn uniform_values_directions_and_rounding_are_what_they_say() {
        let (mut a, mut b) = (Uniform::new(0), Uniform::new(0));
        assert!((0..1000).all(|_| a.next_f32().to_bits() == b.next_f32().to_bits()));
        let mut u = Uniform::new(0);
        let (mut sum, mut rounded, mut centre) = (0.0f64, 0u64, Vec3::ZERO);
        let n = 100_000;
        for _ in 0..n {
            let x = u.next_f32();
            assert!((0.0..1.0).contains(&x));
            sum += f64::from(x);
            let d = u.direction();
            assert!((d.norm() - 1.0).abs() < 1e-5, "{d}");
            centre += d;
            rounded += u64::from(u.round(2.3));
        }
        assert!((sum / f64::from(n) - 0.5).abs() < 0.01);
        assert!(
            centre.norm() / (n as f32) < 0.01,
            "directions lean {centre}"
        );
        let mean = rounded as f64 / f64::from(n);
        assert!(
            (mean - 2.3).abs() < 0.01,
            "2.3 rounded to {mean} on average"
        );
        for bad in [-1.0, 0.0, f32::NAN, f32::NEG_INFINITY] {
            assert_eq!(u.round(bad), 0);
        }
        assert_eq!(u.round(5.0), 5);
    }

    #[test]
    fn the_weighted_selection_is_the_sorted_running_sum() {
        let mut state = Uniform::new(0x2545_f491_4f6c_dd1d);
        let mut u = move || state.next_f32();
        for case in 0..400 {
            let n = [1, 2, 3, 7, 50, 1000, 20_000][case % 7];
            // Weights small integers (sums exact whatever the order), heights with ties.
            let levels = [1.0, 3.0, 100.0, 1e6][case % 4];
            let pairs: Vec<(f32, f32)> = (0..n)
                .map(|_| ((u() * levels).floor(), (u() * 4.0).floor()))
                .collect();
            let total: f32 = pairs.iter().map(|p| p.1).sum();
            for share in [0.0, 1e-3, 0.35, 0.5, 0.999, 1.0, 1.5] {
                let target = share * total;
                let want = by_sorting(&pairs, target);
                let got = weighted_quantile(&mut pairs.clone(), target);
                assert_eq!(
                    got.to_bits(),
                    want.to_bits(),
                    "case {case}, n {n}, share {share}"
                );
            }
        }
        assert!(weighted_quantile(&mut [], 1.0).is_nan());
    }

    /// A spread of awkward values: zero, subnormals, huge, tiny, negative, non-finite.
    fn values() -> Vec<f32> {
        let mut xs = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-45,
            1e-38,
            3.4e38,
            f32::INFINITY,
            f32::NAN,
        ];
        let mut s = 0x2545_f491_u32;
        for _ in 0..600 {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            xs.push(f32::from_bits(s)); // every exponent, NaNs included
            xs.push((s >> 8) as f32 / (1 << 20) as f32 - 8.0); // the sizes met in use
        }
        xs
    }

    fn same(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn lengths_are_glams_bit_for_bit() {
        let xs = values();
        for w in xs.windows(3) {
            let v = Vec3::new(w[0], w[1], w[2]);
            let u = Vec3::new(w[2], w[0], w[1]);
            assert!(same(v.norm(), v.length()), "{v}");
            assert!(same(v.dist(u), v.distance(u)), "{v} {u}");
            let (a, b) = (v.unit_or_zero(), v.normalize_or_zero());
            assert!((0..3).all(|k| same(a[k], b[k])), "{v}");
            assert_eq!(
                v.try_unit().map(|x| x.to_array().map(f32::to_bits)),
                v.try_normalize().map(|x| x.to_array().map(f32::to_bits))
            );
            let d = v.as_dvec3() * 1.0e-3;
            assert_eq!(d.norm().to_bits(), d.length().to_bits(), "{d}");
            assert_eq!(d.try_unit(), d.try_normalize());
            let q = Quat::from_xyzw(w[0], w[1], w[2], 0.5);
            if q.is_finite() && q.length() > 0.0 && q.length().is_finite() {
                assert_eq!(
                    unit_quat(q).to_array().map(f32::to_bits),
                    q.normalize().to_array().map(f32::to_bits)
                );
            }
        }
    }

    #[test]
    fn max_and_min_agree_with_std() {
        for &x in &values() {
            let m = x.max(0.0);
            assert!(
                same(non_negative(x), m) || (x == 0.0 && non_negative(x).to_bits() == 0),
                "{x}"
            );
            for &y in &values()[..60] {
                if !(x.is_nan() || (x == 0.0 && y == 0.0)) {
                    assert!(same(lesser(x, y), x.min(y)), "{x} {y}");
                    assert!(same(greater(x, y), x.max(y)), "{x} {y}");
                }
            }
        }
    }
}
