//! Generalised advantage estimation for *continuing* tasks.
//!
//! A rollout is a fixed-length window `t = 0..T` cut out of one never-ending
//! trajectory per environment. There are no terminal flags at all: the value
//! after the window, `V(s_T)`, is always bootstrapped, and the recursion is
//!
//! ```text
//! δ_t = (r_t − r̄) + γ V(s_{t+1}) − V(s_t)
//! A_t = δ_t + γλ A_{t+1},        A_T = 0
//! R_t = A_t + V(s_t)             (value target)
//! ```
//!
//! `r̄` is the optional *reward centring* offset (Naik et al., 2024, "Reward
//! Centering"): subtracting a running estimate of the average reward removes the
//! large state-independent constant `r̄/(1−γ)` from the values, which makes
//! discounted methods much better behaved in continuing problems with γ → 1.
//! [`RewardCentering`] keeps that estimate as an exponential moving average of
//! the per-iteration mean reward (initialised with the first batch mean).

use serde::{Deserialize, Serialize};

/// GAE(λ) over one env's window. `values[t] = V(s_t)`, `bootstrap = V(s_T)`.
/// Writes advantages and returns (value targets).
///
/// # Panics
/// If the slice lengths differ.
#[allow(clippy::too_many_arguments)]
pub fn gae_continuing(
    rewards: &[f64],
    values: &[f64],
    bootstrap: f64,
    gamma: f64,
    lambda: f64,
    reward_offset: f64,
    advantages: &mut [f64],
    returns: &mut [f64],
) {
    let t_len = rewards.len();
    assert!(values.len() == t_len && advantages.len() == t_len && returns.len() == t_len);
    let mut next_value = bootstrap;
    let mut last = 0.0;
    for t in (0..t_len).rev() {
        let delta = (rewards[t] - reward_offset) + gamma * next_value - values[t];
        last = delta + gamma * lambda * last;
        advantages[t] = last;
        returns[t] = last + values[t];
        next_value = values[t];
    }
}

/// Running average-reward estimate used for reward centring.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RewardCentering {
    /// Current estimate r̄ (0 until the first update).
    pub mean: f64,
    /// Whether any batch has been seen.
    pub initialised: bool,
}

impl RewardCentering {
    /// Empty estimate.
    pub fn new() -> Self {
        RewardCentering {
            mean: 0.0,
            initialised: false,
        }
    }

    /// Folds in the mean reward of a new batch with step size `rate`
    /// (the first batch sets the estimate directly). Returns the new r̄.
    pub fn update(&mut self, batch_mean: f64, rate: f64) -> f64 {
        if self.initialised {
            self.mean += rate * (batch_mean - self.mean);
        } else {
            self.mean = batch_mean;
            self.initialised = true;
        }
        self.mean
    }
}

impl Default for RewardCentering {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_three_steps() {
        // γ = 0.5, λ = 0.5, r = [1,0,2], V = [0.5,1,0], V(s_3) = 2.
        // δ2 = 2 + 0.5*2 − 0 = 3;    A2 = 3
        // δ1 = 0 + 0.5*0 − 1 = −1;   A1 = −1 + 0.25*3 = −0.25
        // δ0 = 1 + 0.5*1 − 0.5 = 1;  A0 = 1 + 0.25*(−0.25) = 0.9375
        let (mut a, mut r) = ([0.0; 3], [0.0; 3]);
        gae_continuing(
            &[1.0, 0.0, 2.0],
            &[0.5, 1.0, 0.0],
            2.0,
            0.5,
            0.5,
            0.0,
            &mut a,
            &mut r,
        );
        assert_eq!(a, [0.9375, -0.25, 3.0]);
        assert_eq!(r, [1.4375, 0.75, 3.0]);
    }

    #[test]
    fn lambda_one_is_discounted_return_with_bootstrap_and_lambda_zero_is_td() {
        let rw = [1.0, 1.0];
        let v = [0.0, 0.0];
        let (mut a, mut r) = ([0.0; 2], [0.0; 2]);
        gae_continuing(&rw, &v, 10.0, 0.9, 1.0, 0.0, &mut a, &mut r);
        // R0 = 1 + 0.9 + 0.81*10 = 10.0, R1 = 1 + 0.9*10 = 10.0
        assert!((r[0] - 10.0).abs() < 1e-12 && (r[1] - 10.0).abs() < 1e-12);
        gae_continuing(&rw, &[2.0, 3.0], 10.0, 0.9, 0.0, 0.0, &mut a, &mut r);
        // TD(0): A0 = 1 + 0.9*3 − 2 = 1.7, A1 = 1 + 9 − 3 = 7
        assert!((a[0] - 1.7).abs() < 1e-12 && (a[1] - 7.0).abs() < 1e-12);
    }

    #[test]
    fn reward_centring_offsets_every_step() {
        // r̄ = 1: centred rewards [0, 1]; γ = 1, λ = 1, V = 0, bootstrap 0.
        let (mut a, mut r) = ([0.0; 2], [0.0; 2]);
        gae_continuing(&[1.0, 2.0], &[0.0, 0.0], 0.0, 1.0, 1.0, 1.0, &mut a, &mut r);
        assert_eq!(a, [1.0, 1.0]);
        let mut c = RewardCentering::new();
        assert_eq!(c.update(4.0, 0.1), 4.0);
        assert!((c.update(2.0, 0.5) - 3.0).abs() < 1e-15);
    }
}
