//! Adam optimiser over a flat parameter slice.
//!
//! Matches `torch.optim.Adam` (bias-corrected, `eps` added after the square
//! root) with CleanRL's `eps = 1e-5`. The bias-correction powers `β^t` are kept
//! as running products instead of `powi`, so the update is made of IEEE
//! `+ - * / sqrt` only and is bit-identical across platforms. The whole state
//! is serialisable so that checkpoints resume exactly.

use serde::{Deserialize, Serialize};

/// Adam state for one parameter vector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Adam {
    /// Learning rate.
    pub lr: f64,
    /// First-moment decay.
    pub beta1: f64,
    /// Second-moment decay.
    pub beta2: f64,
    /// Denominator epsilon.
    pub eps: f64,
    /// Number of steps taken.
    pub t: u64,
    /// `beta1^t`.
    pub beta1_pow: f64,
    /// `beta2^t`.
    pub beta2_pow: f64,
    /// First moments.
    pub m: Vec<f64>,
    /// Second moments.
    pub v: Vec<f64>,
}

impl Adam {
    /// Fresh state for `n` parameters with β = (0.9, 0.999) and ε = 1e-5.
    pub fn new(n: usize, lr: f64) -> Adam {
        Adam {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-5,
            t: 0,
            beta1_pow: 1.0,
            beta2_pow: 1.0,
            m: vec![0.0; n],
            v: vec![0.0; n],
        }
    }

    /// One update `params -= lr * m̂ / (sqrt(v̂) + eps)`.
    ///
    /// # Panics
    /// If the lengths differ from the state.
    pub fn step(&mut self, params: &mut [f64], grad: &[f64]) {
        assert_eq!(params.len(), self.m.len(), "Adam: params length");
        assert_eq!(grad.len(), self.m.len(), "Adam: grad length");
        self.t += 1;
        self.beta1_pow *= self.beta1;
        self.beta2_pow *= self.beta2;
        let step_size = self.lr / (1.0 - self.beta1_pow);
        let bc2_sqrt = (1.0 - self.beta2_pow).sqrt();
        let (b1, b2) = (self.beta1, self.beta2);
        for (((p, &g), m), v) in params
            .iter_mut()
            .zip(grad)
            .zip(&mut self.m)
            .zip(&mut self.v)
        {
            *m = b1 * *m + (1.0 - b1) * g;
            *v = b2 * *v + (1.0 - b2) * g * g;
            let denom = v.sqrt() / bc2_sqrt + self.eps;
            *p -= step_size * *m / denom;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_step_moves_by_lr_and_minimises_quadratic() {
        let mut p = vec![1.0, -2.0];
        let mut a = Adam::new(2, 0.1);
        a.step(&mut p, &[2.0, -4.0]);
        // First Adam step is ≈ lr * sign(g).
        assert!(
            (p[0] - 0.9).abs() < 1e-5 && (p[1] + 1.9).abs() < 1e-5,
            "{p:?}"
        );
        for _ in 0..2000 {
            let g = [2.0 * p[0], 2.0 * p[1]];
            a.step(&mut p, &g);
        }
        assert!(p[0].abs() < 1e-2 && p[1].abs() < 1e-2, "{p:?}");
        let json = serde_json::to_string(&a).unwrap();
        assert_eq!(serde_json::from_str::<Adam>(&json).unwrap(), a);
    }
}
