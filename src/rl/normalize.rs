//! Running observation normalisation (Welford / Chan parallel update).
//!
//! Physical observations (pressures, rotation rates, concentrations) have very
//! different scales, and tanh networks want inputs of order one. Like Gym's
//! `NormalizeObservation` we keep a running mean and (population) variance and
//! feed `clip((x − μ)/√(σ² + ε), ±clip)` to the networks. Two differences,
//! both for reproducibility: the statistics are frozen during a rollout and
//! merged once per iteration in a fixed order (so parallel and sequential
//! collection give the same numbers), and the deployable policy never updates
//! them (frozen when acting deterministically).

use serde::{Deserialize, Serialize};

/// Running mean/variance of observations plus the normalisation parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunningNorm {
    /// Per-feature mean.
    pub mean: Vec<f64>,
    /// Per-feature population variance.
    pub var: Vec<f64>,
    /// Number of samples folded in (0 ⇒ identity normalisation).
    pub count: f64,
    /// Normalised values are clipped to `[-clip, clip]`.
    #[serde(default = "default_clip")]
    pub clip: f64,
    /// Added to the variance before the square root.
    #[serde(default = "default_eps")]
    pub epsilon: f64,
}

fn default_clip() -> f64 {
    10.0
}
fn default_eps() -> f64 {
    1e-8
}

impl RunningNorm {
    /// Identity statistics (mean 0, var 1, count 0) for `n` features.
    pub fn new(n: usize, clip: f64) -> Self {
        RunningNorm {
            mean: vec![0.0; n],
            var: vec![1.0; n],
            count: 0.0,
            clip,
            epsilon: default_eps(),
        }
    }

    /// Merges `rows` observations stored row-major in `data`.
    pub fn update_batch(&mut self, data: &[f64], rows: usize) {
        let n = self.mean.len();
        assert_eq!(
            data.len(),
            rows * n,
            "RunningNorm::update_batch: data length"
        );
        if rows == 0 {
            return;
        }
        let nb = rows as f64;
        let tot = self.count + nb;
        for j in 0..n {
            let mut m = 0.0;
            for r in 0..rows {
                m += data[r * n + j];
            }
            m /= nb;
            let mut v = 0.0;
            for r in 0..rows {
                let d = data[r * n + j] - m;
                v += d * d;
            }
            v /= nb;
            if self.count == 0.0 {
                self.mean[j] = m;
                self.var[j] = v;
            } else {
                let delta = m - self.mean[j];
                self.mean[j] += delta * nb / tot;
                let m2 = self.var[j] * self.count + v * nb + delta * delta * self.count * nb / tot;
                self.var[j] = m2 / tot;
            }
        }
        self.count = tot;
    }

    /// Writes the normalised `x` into `out` (allocation-free).
    #[inline]
    pub fn normalize(&self, x: &[f64], out: &mut [f64]) {
        if self.count == 0.0 {
            for (o, &v) in out.iter_mut().zip(x) {
                *o = v.clamp(-self.clip, self.clip);
            }
            return;
        }
        for (((o, &v), &m), &s2) in out.iter_mut().zip(x).zip(&self.mean).zip(&self.var) {
            *o = ((v - m) / (s2 + self.epsilon).sqrt()).clamp(-self.clip, self.clip);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunked_updates_equal_global_statistics() {
        let data: Vec<f64> = (0..40)
            .map(|i| ((i * 37) % 11) as f64 * 0.5 - 1.0)
            .collect();
        let mut a = RunningNorm::new(2, 10.0);
        a.update_batch(&data, 20);
        let mut b = RunningNorm::new(2, 10.0);
        b.update_batch(&data[..14], 7);
        b.update_batch(&data[14..], 13);
        for j in 0..2 {
            assert!((a.mean[j] - b.mean[j]).abs() < 1e-12);
            assert!((a.var[j] - b.var[j]).abs() < 1e-12);
        }
        let col: Vec<f64> = (0..20).map(|r| data[r * 2]).collect();
        let m = col.iter().sum::<f64>() / 20.0;
        let v = col.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / 20.0;
        assert!((a.mean[0] - m).abs() < 1e-12 && (a.var[0] - v).abs() < 1e-12);
        let mut out = [0.0; 2];
        a.normalize(&[m, 1e9], &mut out);
        assert!(out[0].abs() < 1e-12 && out[1] == 10.0);
    }
}
