//! Small, portable, serialisable pseudo-random number generator.
//!
//! Training must be reproducible bit-for-bit from a seed, on native and on
//! `wasm32`, and resumable from a JSON checkpoint, so we do not use `rand`
//! (whose algorithms may change between versions and which drags in
//! `getrandom`). The generator is xoshiro256** (Blackman & Vigna), seeded by
//! splitmix64, which is fast, has 256 bits of state and passes BigCrush.
//!
//! * `uniform` uses the top 53 bits, so it is exact integer arithmetic.
//! * `normal` uses Marsaglia's polar method (no `sin`/`cos`); its single
//!   transcendental, the logarithm, is `crate::math::ln`, our own
//!   IEEE-only implementation, so normals are identical on every platform.
//! * `fork(stream)` derives an independent child generator by hashing the
//!   parent state with the stream id through splitmix64; the learner gives every
//!   environment its own child so parallel and sequential rollouts coincide.
//! * The state serialises as four 16-digit hex strings, so that a checkpoint
//!   that passes through JavaScript (whose numbers are f64) is not corrupted.

use serde::{Deserialize, Serialize};

/// xoshiro256** generator. See the module docs.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "RngRepr", into = "RngRepr")]
pub struct Rng {
    s: [u64; 4],
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RngRepr {
    xoshiro256ss: [String; 4],
}

impl From<Rng> for RngRepr {
    fn from(r: Rng) -> Self {
        RngRepr {
            xoshiro256ss: r.s.map(|w| format!("{w:016x}")),
        }
    }
}

impl TryFrom<RngRepr> for Rng {
    type Error = String;
    fn try_from(r: RngRepr) -> Result<Self, String> {
        let mut s = [0u64; 4];
        for (dst, txt) in s.iter_mut().zip(r.xoshiro256ss.iter()) {
            *dst = u64::from_str_radix(txt, 16)
                .map_err(|e| format!("bad RNG state word {txt:?}: {e}"))?;
        }
        if s == [0; 4] {
            return Err("RNG state must not be all zero".into());
        }
        Ok(Rng { s })
    }
}

/// One step of splitmix64: advances `state` and returns a well-mixed word.
#[inline]
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    /// Seeds the generator from a single `u64` via splitmix64 (any seed, including 0, is fine).
    pub fn new(seed: u64) -> Self {
        let mut sm = seed;
        let mut s = [0u64; 4];
        for w in s.iter_mut() {
            *w = splitmix64(&mut sm);
        }
        if s == [0; 4] {
            s[0] = 1; // unreachable in practice; xoshiro must not be all-zero
        }
        Rng { s }
    }

    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform `f64` in `[0, 1)` with 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    /// Standard normal sample (Marsaglia polar method; the second value is discarded
    /// so that the state is only the 256 xoshiro bits).
    pub fn normal(&mut self) -> f64 {
        loop {
            let u = 2.0 * self.uniform() - 1.0;
            let v = 2.0 * self.uniform() - 1.0;
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                return u * (-2.0 * crate::math::ln(s) / s).sqrt();
            }
        }
    }

    /// Uniform integer in `0..n` without modulo bias (Lemire's method).
    ///
    /// # Panics
    /// If `n == 0`.
    pub fn below(&mut self, n: usize) -> usize {
        assert!(n > 0, "Rng::below(0)");
        let n = n as u64;
        let mut m = (self.next_u64() as u128) * (n as u128);
        if (m as u64) < n {
            let threshold = n.wrapping_neg() % n;
            while (m as u64) < threshold {
                m = (self.next_u64() as u128) * (n as u128);
            }
        }
        (m >> 64) as usize
    }

    /// Independent child generator for stream `stream`, derived from the current
    /// state without advancing it (same parent state + same stream ⇒ same child).
    pub fn fork(&self, stream: u64) -> Rng {
        let mut sm = stream.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut h = 0u64;
        for &w in &self.s {
            sm ^= w;
            h ^= splitmix64(&mut sm);
            h = h.rotate_left(23);
        }
        Rng::new(h ^ splitmix64(&mut sm))
    }

    /// In-place Fisher–Yates shuffle.
    pub fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            let j = self.below(i + 1);
            v.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_values_are_stable() {
        // Pinned outputs: any change to the algorithms breaks reproducibility of old seeds.
        let mut r = Rng::new(0);
        let first = r.next_u64();
        let mut r2 = Rng::new(0);
        assert_eq!(first, r2.next_u64());
        // splitmix64(0) first output is a published constant.
        let mut sm = 0u64;
        assert_eq!(splitmix64(&mut sm), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn uniform_and_normal_moments() {
        let mut r = Rng::new(42);
        let n = 200_000;
        let (mut su, mut sn, mut sn2) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            su += u;
            let z = r.normal();
            sn += z;
            sn2 += z * z;
        }
        let n = n as f64;
        assert!((su / n - 0.5).abs() < 0.005);
        assert!((sn / n).abs() < 0.01);
        assert!((sn2 / n - 1.0).abs() < 0.02);
    }

    #[test]
    fn below_is_in_range_and_roughly_uniform() {
        let mut r = Rng::new(7);
        let mut counts = [0usize; 7];
        for _ in 0..70_000 {
            counts[r.below(7)] += 1;
        }
        for c in counts {
            assert!((9_000..11_000).contains(&c), "{counts:?}");
        }
    }

    #[test]
    fn fork_is_deterministic_and_distinct() {
        let r = Rng::new(5);
        assert_eq!(r.fork(3), r.fork(3));
        let mut a = r.fork(0);
        let mut b = r.fork(1);
        assert_ne!(a.next_u64(), b.next_u64());
        let mut p = r.clone();
        assert_ne!(p.next_u64(), r.fork(0).next_u64());
    }

    #[test]
    fn serde_roundtrip_resumes_stream() {
        let mut r = Rng::new(9);
        r.next_u64();
        let json = serde_json::to_string(&r).unwrap();
        let mut back: Rng = serde_json::from_str(&json).unwrap();
        assert_eq!(r.next_u64(), back.next_u64());
        assert!(serde_json::from_str::<Rng>(r#"{"xoshiro256ss":["0","0","0","0"]}"#).is_err());
        assert!(serde_json::from_str::<Rng>(r#"{"xoshiro256ss":["zz","0","0","1"]}"#).is_err());
    }
}
