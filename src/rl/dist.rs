//! Action distributions and their analytic gradients.
//!
//! * [`gaussian`]: diagonal Gaussian whose mean is the actor output and whose
//!   log-std is a free, state-independent parameter vector (as in CleanRL's
//!   continuous PPO). The env receives the sample clipped to `[-1, 1]`, but the
//!   unclipped sample is stored and used for log-probabilities, again like
//!   CleanRL (clipping is part of the environment, not of the policy).
//! * [`categorical`]: softmax over the actor's logits.
//!
//! Only the gradients PPO needs are provided, written out by hand; the
//! `exp`/`ln` are the deterministic ones from [`crate::math`]. All
//! functions work on caller-provided slices and never allocate.

/// Diagonal Gaussian with state-independent log-std.
pub mod gaussian {
    use crate::math;
    use crate::rng::Rng;

    /// `0.5 * ln(2π)`.
    pub const HALF_LN_2PI: f64 = 0.918_938_533_204_672_8;

    /// log π(a) = Σ −½((a−μ)/σ)² − log σ − ½ ln 2π.
    pub fn log_prob(mean: &[f64], log_std: &[f64], action: &[f64]) -> f64 {
        let mut lp = 0.0;
        for ((&m, &ls), &a) in mean.iter().zip(log_std).zip(action) {
            let z = (a - m) * math::exp(-ls);
            lp += -0.5 * z * z - ls - HALF_LN_2PI;
        }
        lp
    }

    /// Entropy Σ (log σ + ½ + ½ ln 2π) (independent of the mean).
    pub fn entropy(log_std: &[f64]) -> f64 {
        log_std.iter().map(|ls| ls + 0.5 + HALF_LN_2PI).sum()
    }

    /// Draws `out = μ + σ ⊙ ε` with `std = exp(log_std)` precomputed by the caller.
    pub fn sample(mean: &[f64], std: &[f64], rng: &mut Rng, out: &mut [f64]) {
        for ((o, &m), &s) in out.iter_mut().zip(mean).zip(std) {
            *o = m + s * rng.normal();
        }
    }

    /// Adds `scale * ∂log π(a)/∂μ` to `d_mean` and `scale * ∂log π(a)/∂log σ` to `d_log_std`.
    pub fn log_prob_grad(
        mean: &[f64],
        log_std: &[f64],
        action: &[f64],
        scale: f64,
        d_mean: &mut [f64],
        d_log_std: &mut [f64],
    ) {
        for i in 0..mean.len() {
            let inv_var = math::exp(-2.0 * log_std[i]);
            let diff = action[i] - mean[i];
            d_mean[i] += scale * diff * inv_var;
            d_log_std[i] += scale * (diff * diff * inv_var - 1.0);
        }
    }
}

/// Categorical distribution over softmax(logits).
pub mod categorical {
    use crate::math;
    use crate::rng::Rng;

    /// `ln Σ exp(logits)`, computed stably.
    pub fn log_sum_exp(logits: &[f64]) -> f64 {
        let max = logits.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let s: f64 = logits.iter().map(|&z| math::exp(z - max)).sum();
        max + math::ln(s)
    }

    /// log π(a).
    pub fn log_prob(logits: &[f64], action: usize) -> f64 {
        logits[action] - log_sum_exp(logits)
    }

    /// Entropy −Σ p log p.
    pub fn entropy(logits: &[f64]) -> f64 {
        let lse = log_sum_exp(logits);
        logits
            .iter()
            .map(|&z| {
                let lp = z - lse;
                -math::exp(lp) * lp
            })
            .sum()
    }

    /// Samples an index by inverting the CDF.
    pub fn sample(logits: &[f64], rng: &mut Rng) -> usize {
        let lse = log_sum_exp(logits);
        let u = rng.uniform();
        let mut cum = 0.0;
        for (i, &z) in logits.iter().enumerate() {
            cum += math::exp(z - lse);
            if u < cum {
                return i;
            }
        }
        logits.len() - 1
    }

    /// Index of the largest logit (first on ties).
    pub fn argmax(logits: &[f64]) -> usize {
        let mut best = 0;
        for (i, &z) in logits.iter().enumerate() {
            if z > logits[best] {
                best = i;
            }
        }
        best
    }

    /// Adds `s_lp * ∂log π(a)/∂z + s_ent * ∂H/∂z` to `d_logits`.
    /// (∂log π(a)/∂z_j = 1[j=a] − p_j;  ∂H/∂z_j = −p_j (log p_j + H).)
    pub fn grad(logits: &[f64], action: usize, s_lp: f64, s_ent: f64, d_logits: &mut [f64]) {
        let lse = log_sum_exp(logits);
        let h = entropy(logits);
        for (j, (&z, d)) in logits.iter().zip(d_logits.iter_mut()).enumerate() {
            let lp = z - lse;
            let p = math::exp(lp);
            let onehot = if j == action { 1.0 } else { 0.0 };
            *d += s_lp * (onehot - p) - s_ent * p * (lp + h);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Elementary;

    fn fd(f: &dyn Fn(&[f64]) -> f64, x: &[f64], i: usize) -> f64 {
        let h = 1e-6;
        let mut a = x.to_vec();
        let mut b = x.to_vec();
        a[i] += h;
        b[i] -= h;
        (f(&a) - f(&b)) / (2.0 * h)
    }

    #[test]
    fn gaussian_values_and_gradients() {
        let mean = [0.3, -0.2];
        let ls = [-0.5, 0.1];
        let a = [0.9, -1.4];
        // Against a direct formula with std libm.
        let direct: f64 = (0..2)
            .map(|i| {
                let s = ls[i].dexp();
                -((a[i] - mean[i]) / s).powi(2) / 2.0
                    - s.dln()
                    - (2.0 * std::f64::consts::PI).sqrt().dln()
            })
            .sum();
        assert!((gaussian::log_prob(&mean, &ls, &a) - direct).abs() < 1e-12);
        let mut dm = [0.0; 2];
        let mut dl = [0.0; 2];
        gaussian::log_prob_grad(&mean, &ls, &a, 1.0, &mut dm, &mut dl);
        for i in 0..2 {
            let gm = fd(&|m| gaussian::log_prob(m, &ls, &a), &mean, i);
            let gl = fd(&|l| gaussian::log_prob(&mean, l, &a), &ls, i);
            assert!((gm - dm[i]).abs() < 1e-7 && (gl - dl[i]).abs() < 1e-7);
        }
        let want_h = 2.0 * 0.5 * (1.0 + (2.0 * std::f64::consts::PI).dln()) + ls[0] + ls[1];
        assert!((gaussian::entropy(&ls) - want_h).abs() < 1e-12);
    }

    #[test]
    fn categorical_values_and_gradients() {
        let z = [0.5, -1.0, 2.0];
        let p: Vec<f64> = z.iter().map(|v: &f64| v.dexp()).collect();
        let s: f64 = p.iter().sum();
        assert!((categorical::log_prob(&z, 2) - (p[2] / s).dln()).abs() < 1e-12);
        let h: f64 = p.iter().map(|v| -(v / s) * (v / s).dln()).sum();
        assert!((categorical::entropy(&z) - h).abs() < 1e-12);
        let mut d = [0.0; 3];
        categorical::grad(&z, 1, 0.7, -0.3, &mut d);
        for (j, dj) in d.iter().enumerate() {
            let f = |x: &[f64]| 0.7 * categorical::log_prob(x, 1) - 0.3 * categorical::entropy(x);
            assert!((fd(&f, &z, j) - dj).abs() < 1e-7);
        }
        assert_eq!(categorical::argmax(&z), 2);
        let mut rng = crate::rng::Rng::new(1);
        let mut counts = [0; 3];
        for _ in 0..30_000 {
            counts[categorical::sample(&z, &mut rng)] += 1;
        }
        for j in 0..3 {
            assert!((counts[j] as f64 / 30_000.0 - p[j] / s).abs() < 0.01);
        }
    }
}
