//! Deterministic elementary functions: every transcendental the crate evaluates goes through here.
//!
//! `exp`, `ln` and `tanh` (the learner's functions) are our own; `sin`, `cos`, `sin_cos`, `atan2`,
//! `asin`, `hypot`, `powf` and `log10` (the geometry's) are the registry's `libm` crate, a pure-Rust
//! port of musl's libm, compiled from the same source on every target. [`Elementary`] gives them
//! method syntax on `f64` (`x.dsin()`, `d` for deterministic); the std methods of the same names are
//! refused by clippy (`clippy.toml`, `disallowed-methods`), so a new call cannot slip back to the
//! platform's libm.
//!
//! Why not `f64::exp` & co.? Rust forwards those to the platform's libm: glibc on
//! native Linux, a musl-derived port on `wasm32-unknown-unknown`. They are *not*
//! guaranteed to agree in the last bit, and one differing bit in a `tanh` inside
//! the policy network is enough to make a native and a browser training run
//! diverge. Everything here is written with IEEE-754 `+ - * /` and bit
//! manipulation only (Rust never fuses these into FMAs), so the results are
//! bit-identical on every target. The algorithms are the classic table-free
//! fdlibm ones (error < 1 ulp for `exp`/`ln`); `tanh` uses a continued
//! fraction near zero and `exp` elsewhere (error of a few ulp at most). Speed is
//! comparable to libm, which matters because `tanh` is the network activation.
//! Constants are given by their exact bit patterns from fdlibm.
//! `sqrt` is not here: IEEE requires it to be correctly rounded everywhere.

const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
const INV_LN2: f64 = f64::from_bits(0x3ff7_1547_652b_82fe);
const HALF_LN2: f64 = f64::from_bits(0x3fd6_2e42_fefa_39ef);
const TWO_M28: f64 = f64::from_bits(0x3e30_0000_0000_0000);

/// `e^x`, bit-identical on all platforms (fdlibm `e_exp.c`).
pub fn exp(x: f64) -> f64 {
    const P1: f64 = f64::from_bits(0x3fc5_5555_5555_553e);
    const P2: f64 = f64::from_bits(0xbf66_c16c_16be_bd93);
    const P3: f64 = f64::from_bits(0x3f11_566a_af25_de2c);
    const P4: f64 = f64::from_bits(0xbebb_bd41_c5d2_6bf1);
    const P5: f64 = f64::from_bits(0x3e66_3769_72be_a4d0);
    if x.is_nan() {
        return x;
    }
    if x > f64::from_bits(0x4086_2e42_fefa_39ef) {
        return f64::INFINITY;
    }
    if x < f64::from_bits(0xc087_4910_d52d_3051) {
        return 0.0;
    }
    let ax = x.abs();
    if ax < TWO_M28 {
        return 1.0 + x;
    }
    let (hi, lo, k) = if ax > HALF_LN2 {
        let k = (INV_LN2 * x + if x < 0.0 { -0.5 } else { 0.5 }) as i64;
        let t = k as f64;
        (x - t * LN2_HI, t * LN2_LO, k)
    } else {
        (x, 0.0, 0)
    };
    let r = hi - lo;
    let t = r * r;
    let c = r - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
    if k == 0 {
        return 1.0 - ((r * c) / (c - 2.0) - r);
    }
    let y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    if k >= -1021 {
        f64::from_bits((y.to_bits() as i64 + (k << 52)) as u64)
    } else {
        // Result is subnormal: scale in two steps.
        let twom1000 = f64::from_bits(0x0170_0000_0000_0000);
        f64::from_bits((y.to_bits() as i64 + ((k + 1000) << 52)) as u64) * twom1000
    }
}

/// Natural logarithm, bit-identical on all platforms (fdlibm/musl `log.c`).
pub fn ln(x: f64) -> f64 {
    const LG1: f64 = f64::from_bits(0x3fe5_5555_5555_5593);
    const LG2: f64 = f64::from_bits(0x3fd9_9999_9997_fa04);
    const LG3: f64 = f64::from_bits(0x3fd2_4924_9422_9359);
    const LG4: f64 = f64::from_bits(0x3fcc_71c5_1d8e_78af);
    const LG5: f64 = f64::from_bits(0x3fc7_4664_96cb_03de);
    const LG6: f64 = f64::from_bits(0x3fc3_9a09_d078_c69f);
    const LG7: f64 = f64::from_bits(0x3fc2_f112_df3e_5244);
    let mut bits = x.to_bits();
    let mut hx = (bits >> 32) as u32;
    let mut k: i32 = 0;
    let mut x = x;
    if hx < 0x0010_0000 || (hx >> 31) != 0 {
        if bits << 1 == 0 {
            return f64::NEG_INFINITY;
        }
        if (hx >> 31) != 0 {
            return f64::NAN;
        }
        // Subnormal: scale up.
        k -= 54;
        x *= 18_014_398_509_481_984.0; // 2^54
        bits = x.to_bits();
        hx = (bits >> 32) as u32;
    } else if hx >= 0x7ff0_0000 {
        return x;
    } else if hx == 0x3ff0_0000 && bits << 32 == 0 {
        return 0.0;
    }
    // Reduce x into [sqrt(2)/2, sqrt(2)].
    hx = hx.wrapping_add(0x3ff0_0000 - 0x3fe6_a09e);
    k += (hx >> 20) as i32 - 0x3ff;
    hx = (hx & 0x000f_ffff) + 0x3fe6_a09e;
    bits = ((hx as u64) << 32) | (bits & 0xffff_ffff);
    x = f64::from_bits(bits);
    let f = x - 1.0;
    let hfsq = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    let dk = k as f64;
    s * (hfsq + r) + dk * LN2_LO - hfsq + f + dk * LN2_HI
}

/// Hyperbolic tangent, bit-identical on all platforms.
///
/// `|x| < 0.625`: Lambert's continued fraction `x/(1+x²/(3+x²/(5+…)))`, evaluated
/// with the forward convergent recurrence (one division) as a small correction
/// to `x`. Otherwise
/// `1 - 2/(e^{2|x|}+1)`, which has no cancellation there.
#[inline]
pub fn tanh(x: f64) -> f64 {
    let a = x.abs();
    let r = if a < TWO_M28 || a.is_nan() {
        return x;
    } else if a < 0.625 {
        // tanh a = a/(1+q) with q = a²/(3 + a²/(5 + a²/(7 + …))), so
        // tanh a = a − a·q/(1+q) = a − a·P/(P+Q) for the convergent q ≈ P/Q.
        // Only the small correction carries the recurrence's rounding error.
        let x2 = a * a;
        let (mut p_prev, mut p_cur) = (0.0, x2);
        let (mut q_prev, mut q_cur) = (1.0, 3.0);
        let mut bn = 3.0;
        for _ in 2..=9 {
            bn += 2.0;
            let p_next = bn * p_cur + x2 * p_prev;
            let q_next = bn * q_cur + x2 * q_prev;
            p_prev = p_cur;
            p_cur = p_next;
            q_prev = q_cur;
            q_cur = q_next;
        }
        a - a * (p_cur / (p_cur + q_cur))
    } else if a > 22.0 {
        1.0
    } else {
        1.0 - 2.0 / (exp(2.0 * a) + 1.0)
    };
    r.copysign(x)
}

/// `sin x` (`libm`, bit-identical on all targets).
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// `cos x` (`libm`).
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// `(sin x, cos x)` (`libm::sincos`: one argument reduction for both; each bit-identical to
/// [`sin`] and [`cos`], test `sin_cos_is_sin_and_cos_bit_for_bit`).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// The angle of `(x, y)`, `atan2(y, x)` (`libm`).
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// `asin x` (`libm`).
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// `sqrt(x² + y²)` without overflow (`libm`).
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

/// `x^y` (`libm`).
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// `log10 x` (`libm`).
#[inline]
pub fn log10(x: f64) -> f64 {
    libm::log10(x)
}

/// The functions of this module as methods on `f64`, named after the std methods they replace with
/// a `d` (deterministic) in front: `a.dsin_cos()` for `a.sin_cos()`, `y.datan2(x)` for `y.atan2(x)`
/// ([`tanh`], the network's activation, is called as a function).
pub trait Elementary: Copy {
    /// [`sin`].
    fn dsin(self) -> f64;
    /// [`cos`].
    fn dcos(self) -> f64;
    /// [`sin_cos`].
    fn dsin_cos(self) -> (f64, f64);
    /// [`atan2`]`(self, x)`.
    fn datan2(self, x: f64) -> f64;
    /// [`asin`].
    fn dasin(self) -> f64;
    /// [`hypot`]`(self, y)`.
    fn dhypot(self, y: f64) -> f64;
    /// [`powf`]`(self, y)`.
    fn dpowf(self, y: f64) -> f64;
    /// [`log10`].
    fn dlog10(self) -> f64;
    /// [`exp`].
    fn dexp(self) -> f64;
    /// [`ln`].
    fn dln(self) -> f64;
}

impl Elementary for f64 {
    #[inline]
    fn dsin(self) -> f64 {
        sin(self)
    }
    #[inline]
    fn dcos(self) -> f64 {
        cos(self)
    }
    #[inline]
    fn dsin_cos(self) -> (f64, f64) {
        sin_cos(self)
    }
    #[inline]
    fn datan2(self, x: f64) -> f64 {
        atan2(self, x)
    }
    #[inline]
    fn dasin(self) -> f64 {
        asin(self)
    }
    #[inline]
    fn dhypot(self, y: f64) -> f64 {
        hypot(self, y)
    }
    #[inline]
    fn dpowf(self, y: f64) -> f64 {
        powf(self, y)
    }
    #[inline]
    fn dlog10(self) -> f64 {
        log10(self)
    }
    #[inline]
    fn dexp(self) -> f64 {
        exp(self)
    }
    #[inline]
    fn dln(self) -> f64 {
        ln(self)
    }
}

#[cfg(test)]
#[allow(clippy::disallowed_methods)] // the std functions are the reference here
mod tests {
    use super::*;

    /// Uniform test inputs in `[0, 1)` (splitmix64: the crate's `Rng` sits above this module).
    struct Rng(u64);

    impl Rng {
        fn new(seed: u64) -> Self {
            Rng(seed)
        }

        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }

        fn uniform(&mut self) -> f64 {
            (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn exp_matches_libm_closely() {
        let mut rng = Rng::new(1);
        let mut worst = 0;
        for i in 0..200_000 {
            let x = if i % 2 == 0 {
                (rng.uniform() - 0.5) * 1400.0
            } else {
                (rng.uniform() - 0.5) * 10.0
            };
            worst = worst.max(ulps(exp(x), x.exp()));
        }
        assert!(worst <= 1, "worst exp error {worst} ulp");
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-1000.0), 0.0);
        assert_eq!(exp(1000.0), f64::INFINITY);
        assert!(exp(-740.0) > 0.0);
    }

    #[test]
    fn ln_matches_libm_closely() {
        let mut rng = Rng::new(2);
        let mut worst = 0;
        for i in 0..200_000 {
            let x = match i % 3 {
                0 => rng.uniform(),
                1 => rng.uniform() * 1e6,
                _ => f64::from_bits(rng.next_u64() >> 2),
            };
            if x > 0.0 {
                worst = worst.max(ulps(ln(x), x.ln()));
            }
        }
        assert!(worst <= 1, "worst ln error {worst} ulp");
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(ln(0.0), f64::NEG_INFINITY);
        assert!(ln(-1.0).is_nan());
    }

    #[test]
    fn tanh_matches_libm_closely() {
        let mut rng = Rng::new(3);
        let mut worst = 0;
        for i in 0..200_000 {
            let x = match i % 3 {
                0 => (rng.uniform() - 0.5) * 2.0,
                1 => (rng.uniform() - 0.5) * 50.0,
                _ => (rng.uniform() - 0.5) * 1e-3,
            };
            worst = worst.max(ulps(tanh(x), x.tanh()));
        }
        assert!(worst <= 2, "worst tanh error {worst} ulp");
        assert_eq!(tanh(0.0), 0.0);
        assert_eq!(tanh(100.0), 1.0);
        assert_eq!(tanh(-100.0), -1.0);
    }

    #[test]
    fn sin_cos_is_sin_and_cos_bit_for_bit() {
        let mut rng = Rng::new(4);
        let special = [
            0.0,
            -0.0,
            1e-300,
            2f64.powi(-27) * 2f64.sqrt(),
            2f64.powi(-26),
            std::f64::consts::FRAC_PI_4,
            std::f64::consts::PI,
            1e22,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        let random = (0..400_000).map(|i| {
            let u = rng.uniform() - 0.5;
            match i % 4 {
                0 => u * 8.0,
                1 => u * 2e3,
                2 => u * 2f64.powi(-24),
                _ => f64::from_bits(rng.next_u64()),
            }
        });
        for x in special.into_iter().chain(special.map(|v| -v)).chain(random) {
            let (s, c) = sin_cos(x);
            assert_eq!(s.to_bits(), sin(x).to_bits(), "sin {x:e}");
            assert_eq!(c.to_bits(), cos(x).to_bits(), "cos {x:e}");
        }
    }

    /// `cargo test --release -- --ignored --nocapture bench_tanh`
    #[test]
    #[ignore]
    fn bench_tanh() {
        let n = 2_000_000;
        let t = std::time::Instant::now();
        let mut acc = 0.0;
        for i in 0..n {
            acc += tanh((i % 1000) as f64 * 0.003 - 1.5);
        }
        let a = t.elapsed().as_nanos() as f64 / n as f64;
        let t = std::time::Instant::now();
        for i in 0..n {
            acc += ((i % 1000) as f64 * 0.003 - 1.5).tanh();
        }
        let b = t.elapsed().as_nanos() as f64 / n as f64;
        println!("det tanh {a:.1} ns, libm tanh {b:.1} ns ({acc})");
    }
}
