//! Four-lane `f64` packs for the hot loops (Stokeslet kernel, pressure, LU updates), and the AVX2
//! dispatch of the native build.
//!
//! [`F64x4`] holds four independent lanes. On `wasm32` with `simd128` (enabled for that target in
//! `.cargo/config.toml`) it is two `v128` registers driven by explicit `core::arch::wasm32` `f64x2`
//! intrinsics, since wasm SIMD has only two `f64` lanes and LLVM does not reliably vectorise these
//! loops there. Elsewhere it is a plain `[f64; 4]` whose element-wise operations LLVM turns into one
//! AVX2 register when compiled under [`dispatch`]. Every lane performs exactly the IEEE operations of
//! the scalar code (no fused multiply-add, no reassociation), so the results are bit-identical to the
//! scalar formulas on every target; code is written once, generically over [`Lanes`], and used with
//! both `f64` and `F64x4`.

use std::ops::{Add, Div, Mul, Sub};

/// Number of lanes of [`F64x4`].
pub const LANES: usize = 4;

/// Arithmetic shared by `f64` and [`F64x4`], so that a formula is written once for both.
pub trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// Every lane set to `v`.
    fn splat(v: f64) -> Self;
    /// Correctly rounded square root of every lane.
    fn sqrt(self) -> Self;
}

impl Lanes for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

/// Four `f64` lanes (see the module documentation for the representation per target).
#[derive(Clone, Copy, Debug)]
pub struct F64x4(Repr);

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
type Repr = [core::arch::wasm32::v128; 2];
#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
type Repr = [f64; LANES];

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod repr {
    //! The `simd128` representation: lanes `0, 1` in the first `v128`, lanes `2, 3` in the second.
    use super::F64x4;
    use core::arch::wasm32::*;

    impl F64x4 {
        /// Loads four consecutive values.
        #[inline(always)]
        pub fn load(s: &[f64; 4]) -> Self {
            let p = s.as_ptr();
            // SAFETY: `s` is four readable f64, so both 16-byte loads (at element 0 and 2) are in
            // bounds; `v128_load` has no alignment requirement.
            unsafe { F64x4([v128_load(p.cast()), v128_load(p.add(2).cast())]) }
        }

        /// Stores the four lanes into `s`.
        #[inline(always)]
        pub fn store(self, s: &mut [f64; 4]) {
            let p = s.as_mut_ptr();
            // SAFETY: `s` is four writable f64, so both 16-byte stores are in bounds; `v128_store`
            // has no alignment requirement.
            unsafe {
                v128_store(p.cast(), self.0[0]);
                v128_store(p.add(2).cast(), self.0[1]);
            }
        }

        /// The pack of the four values `a`.
        #[inline(always)]
        pub fn from_array(a: [f64; 4]) -> Self {
            F64x4([f64x2(a[0], a[1]), f64x2(a[2], a[3])])
        }

        /// The four lanes.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            let [lo, hi] = self.0;
            [
                f64x2_extract_lane::<0>(lo),
                f64x2_extract_lane::<1>(lo),
                f64x2_extract_lane::<0>(hi),
                f64x2_extract_lane::<1>(hi),
            ]
        }

        #[inline(always)]
        pub(super) fn splat_repr(v: f64) -> Self {
            F64x4([f64x2_splat(v); 2])
        }

        #[inline(always)]
        pub(super) fn map(self, f: impl Fn(v128) -> v128) -> Self {
            F64x4([f(self.0[0]), f(self.0[1])])
        }

        #[inline(always)]
        pub(super) fn zip(self, o: Self, f: impl Fn(v128, v128) -> v128) -> Self {
            F64x4([f(self.0[0], o.0[0]), f(self.0[1], o.0[1])])
        }
    }

    // Plain functions around the intrinsics (a `#[target_feature]` function is not a `Fn` value).
    #[inline(always)]
    pub(super) fn add(a: v128, b: v128) -> v128 {
        f64x2_add(a, b)
    }
    #[inline(always)]
    pub(super) fn sub(a: v128, b: v128) -> v128 {
        f64x2_sub(a, b)
    }
    #[inline(always)]
    pub(super) fn mul(a: v128, b: v128) -> v128 {
        f64x2_mul(a, b)
    }
    #[inline(always)]
    pub(super) fn div(a: v128, b: v128) -> v128 {
        f64x2_div(a, b)
    }
    #[inline(always)]
    pub(super) fn sqrt(a: v128) -> v128 {
        f64x2_sqrt(a)
    }
}

#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
mod repr {
    //! The portable representation; under [`super::dispatch`] LLVM keeps it in one AVX2 register.
    use super::F64x4;

    impl F64x4 {
        /// Loads four consecutive values.
        #[inline(always)]
        pub fn load(s: &[f64; 4]) -> Self {
            F64x4(*s)
        }

        /// Stores the four lanes into `s`.
        #[inline(always)]
        pub fn store(self, s: &mut [f64; 4]) {
            *s = self.0;
        }

        /// The pack of the four values `a`.
        #[inline(always)]
        pub fn from_array(a: [f64; 4]) -> Self {
            F64x4(a)
        }

        /// The four lanes.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            self.0
        }

        #[inline(always)]
        pub(super) fn splat_repr(v: f64) -> Self {
            F64x4([v; 4])
        }

        #[inline(always)]
        pub(super) fn map(self, f: impl Fn(f64) -> f64) -> Self {
            F64x4(self.0.map(f))
        }

        #[inline(always)]
        pub(super) fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
            let (a, b) = (self.0, o.0);
            F64x4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
        }
    }

    #[inline(always)]
    pub(super) fn add(a: f64, b: f64) -> f64 {
        a + b
    }
    #[inline(always)]
    pub(super) fn sub(a: f64, b: f64) -> f64 {
        a - b
    }
    #[inline(always)]
    pub(super) fn mul(a: f64, b: f64) -> f64 {
        a * b
    }
    #[inline(always)]
    pub(super) fn div(a: f64, b: f64) -> f64 {
        a / b
    }
    #[inline(always)]
    pub(super) fn sqrt(a: f64) -> f64 {
        a.sqrt()
    }
}

macro_rules! lane_op {
    ($tr:ident, $m:ident) => {
        impl $tr for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $m(self, o: F64x4) -> F64x4 {
                self.zip(o, repr::$m)
            }
        }
    };
}
lane_op!(Add, add);
lane_op!(Sub, sub);
lane_op!(Mul, mul);
lane_op!(Div, div);

impl Lanes for F64x4 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F64x4::splat_repr(v)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(repr::sqrt)
    }
}

impl F64x4 {
    /// Loads the first four values of `s`, the lanes past its end set to zero.
    #[inline(always)]
    pub fn load_partial(s: &[f64]) -> Self {
        match s.first_chunk::<LANES>() {
            Some(s) => F64x4::load(s),
            None => F64x4::from_array(std::array::from_fn(|l| s.get(l).copied().unwrap_or(0.0))),
        }
    }

    /// Stores the first `min(4, s.len())` lanes into `s`. (Lane by lane: a short copy loop would
    /// become a `memory.copy` call on wasm, far slower than four stores.)
    #[inline(always)]
    pub fn store_partial(self, s: &mut [f64]) {
        for (l, v) in self.to_array().into_iter().enumerate() {
            if let Some(d) = s.get_mut(l) {
                *d = v;
            }
        }
    }
}

/// Runs `f`, on x86-64 CPUs with AVX2 as code compiled for AVX2 (same IEEE operations, wider
/// registers); elsewhere as it is. Everything `f` calls in its hot loop must be `#[inline(always)]`
/// to be compiled for AVX2 too.
#[inline(always)]
pub fn dispatch<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        unsafe fn avx2<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { avx2(f) };
        }
    }
    f()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_match_scalar_operations() {
        let a = [1.5, -2.25, 3.0e-7, 4.0e9];
        let b = [0.3, 7.0, -1.0e-3, 2.5];
        let (x, y) = (F64x4::from_array(a), F64x4::load(&b));
        let mut s = [0.0; 4];
        ((x * y + x) / (y - F64x4::splat(0.5)) + (x * x).sqrt()).store(&mut s);
        for l in 0..4 {
            let e = (a[l] * b[l] + a[l]) / (b[l] - 0.5) + (a[l] * a[l]).sqrt();
            assert_eq!(s[l].to_bits(), e.to_bits());
        }
        assert_eq!(x.to_array(), a);
    }
}
