//! PPO hyper-parameters ([`PpoConfig`]) and the summary of an iteration ([`IterationStats`]).

use serde::{Deserialize, Serialize};

use crate::rl::env::ActionSpace;
use crate::rl::error::RlError;

/// PPO hyper-parameters. Every field has a default (`#[serde(default)]`), so a
/// partial JSON object such as `{"num_envs": 4}` is a valid config.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PpoConfig {
    /// Seed for initialisation, per-env action noise and minibatch shuffling.
    pub seed: u64,
    /// Number of environments passed to [`super::Ppo::iterate`].
    pub num_envs: usize,
    /// Rollout length per env per iteration.
    pub steps_per_env: usize,
    /// Hidden layer widths (same for actor and critic).
    pub hidden: Vec<usize>,
    /// Adam learning rate (constant).
    pub learning_rate: f64,
    /// Discount factor.
    pub gamma: f64,
    /// GAE λ.
    pub gae_lambda: f64,
    /// PPO ratio clip ε (also used for the value clip).
    pub clip_coef: f64,
    /// Value-loss coefficient.
    pub vf_coef: f64,
    /// Use the clipped value loss.
    pub clip_vloss: bool,
    /// Entropy bonus coefficient.
    pub ent_coef: f64,
    /// Passes over the rollout per iteration.
    pub update_epochs: usize,
    /// Minibatch size (the last minibatch of an epoch may be smaller).
    pub minibatch_size: usize,
    /// Global gradient-norm clip (0 disables).
    pub max_grad_norm: f64,
    /// Normalise advantages per minibatch.
    pub norm_adv: bool,
    /// Running observation normalisation.
    pub obs_norm: bool,
    /// Clip for normalised observations.
    pub obs_clip: f64,
    /// Initial log-std of the Gaussian policy.
    pub init_log_std: f64,
    /// Rewards are multiplied by this before GAE (statistics report raw rewards).
    pub reward_scale: f64,
    /// Subtract a running average reward (reward centring) in GAE.
    pub reward_centering: bool,
    /// Step size of the running average-reward estimate (per iteration).
    pub reward_centering_rate: f64,
    /// Collect rollouts on rayon threads (native only; results are identical either way).
    pub parallel: bool,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            seed: 1,
            num_envs: 8,
            steps_per_env: 256,
            hidden: vec![64, 64],
            learning_rate: 3e-4,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_coef: 0.2,
            vf_coef: 0.5,
            clip_vloss: true,
            ent_coef: 0.0,
            update_epochs: 10,
            minibatch_size: 64,
            max_grad_norm: 0.5,
            norm_adv: true,
            obs_norm: true,
            obs_clip: 10.0,
            init_log_std: 0.0,
            reward_scale: 1.0,
            reward_centering: false,
            reward_centering_rate: 0.1,
            parallel: true,
        }
    }
}

impl PpoConfig {
    /// Checks ranges; the error names the offending field.
    pub fn validate(&self) -> Result<(), RlError> {
        let bad = |m: String| Err(RlError::Config(m));
        let finite = [
            ("learning_rate", self.learning_rate),
            ("gamma", self.gamma),
            ("gae_lambda", self.gae_lambda),
            ("clip_coef", self.clip_coef),
            ("vf_coef", self.vf_coef),
            ("ent_coef", self.ent_coef),
            ("max_grad_norm", self.max_grad_norm),
            ("obs_clip", self.obs_clip),
            ("init_log_std", self.init_log_std),
            ("reward_scale", self.reward_scale),
            ("reward_centering_rate", self.reward_centering_rate),
        ];
        for (name, v) in finite {
            if !v.is_finite() {
                return bad(format!("{name} must be finite, got {v}"));
            }
        }
        if self.num_envs == 0 {
            return bad("num_envs must be at least 1".into());
        }
        if self.steps_per_env == 0 {
            return bad("steps_per_env must be at least 1".into());
        }
        if self.update_epochs == 0 {
            return bad("update_epochs must be at least 1".into());
        }
        if self.minibatch_size == 0 {
            return bad("minibatch_size must be at least 1".into());
        }
        if let Some(i) = self.hidden.iter().position(|&h| h == 0) {
            return bad(format!("hidden[{i}] is 0; layer widths must be positive"));
        }
        if self.learning_rate <= 0.0 {
            return bad(format!(
                "learning_rate must be > 0, got {}",
                self.learning_rate
            ));
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return bad(format!("gamma must be in [0,1], got {}", self.gamma));
        }
        if !(0.0..=1.0).contains(&self.gae_lambda) {
            return bad(format!(
                "gae_lambda must be in [0,1], got {}",
                self.gae_lambda
            ));
        }
        if self.clip_coef <= 0.0 {
            return bad(format!("clip_coef must be > 0, got {}", self.clip_coef));
        }
        if self.max_grad_norm < 0.0 {
            return bad(format!(
                "max_grad_norm must be >= 0, got {}",
                self.max_grad_norm
            ));
        }
        if self.obs_clip <= 0.0 {
            return bad(format!("obs_clip must be > 0, got {}", self.obs_clip));
        }
        if !(0.0..=1.0).contains(&self.reward_centering_rate) {
            return bad(format!(
                "reward_centering_rate must be in [0,1], got {}",
                self.reward_centering_rate
            ));
        }
        Ok(())
    }

    pub(crate) fn actor_sizes(&self, obs: usize, space: ActionSpace) -> Vec<usize> {
        let mut s = vec![obs];
        s.extend_from_slice(&self.hidden);
        s.push(space.actor_outputs());
        s
    }

    pub(crate) fn critic_sizes(&self, obs: usize) -> Vec<usize> {
        let mut s = vec![obs];
        s.extend_from_slice(&self.hidden);
        s.push(1);
        s
    }
}

/// Mean of one env metric over the last rollout.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricMean {
    /// Metric name (from [`crate::rl::env::ContinuingEnv::metric_names`]).
    pub name: String,
    /// Mean over all steps of all envs.
    pub mean: f64,
}

/// Summary of one [`super::Ppo::iterate`] call (no timing: the caller measures time).
///
/// Loss-type fields are means over all minibatch updates of the iteration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IterationStats {
    /// Number of completed iterations, including this one (1 for the first).
    pub iteration: u64,
    /// Total env steps collected so far.
    pub env_steps: u64,
    /// Mean raw (unscaled, uncentred) reward per step in this rollout.
    pub mean_reward: f64,
    /// Per-metric means over this rollout.
    pub metrics: Vec<MetricMean>,
    /// Clipped surrogate loss.
    pub policy_loss: f64,
    /// Value loss (½ squared error, clipped if configured).
    pub value_loss: f64,
    /// Mean policy entropy.
    pub entropy: f64,
    /// Approximate KL(old‖new), estimator `(r−1) − ln r`.
    pub approx_kl: f64,
    /// Fraction of samples with `|r−1| > clip_coef`.
    pub clip_fraction: f64,
    /// `1 − Var(R − V)/Var(R)` of the rollout values (0 if `Var(R) = 0`).
    pub explained_variance: f64,
    /// Mean gradient norm before clipping.
    pub grad_norm: f64,
    /// Reward-centring offset used (in scaled units; 0 if disabled).
    pub reward_offset: f64,
    /// Mean action std (continuous only).
    pub mean_action_std: Option<f64>,
}
