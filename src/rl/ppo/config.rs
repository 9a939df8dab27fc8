//! PPO hyper-parameters ([`PpoConfig`]) and the summary of an iteration ([`IterationStats`]).

use serde::{Deserialize, Serialize};

use crate::rl::env::ActionSpace;
use crate::rl::error::RlError;

/// PPO hyper-parameters. Every field has a default (`#[serde(default)]`), so a
/// partial JSON object such as `{"num_envs": 4}` is a valid config; an unknown
/// (e.g. misspelt) field is an error. The sizes have upper bounds
/// ([`MAX_NUM_ENVS`], [`MAX_STEPS_PER_ENV`], [`MAX_ROLLOUT`], [`MAX_HIDDEN_LAYERS`],
/// [`MAX_HIDDEN_WIDTH`], [`MAX_UPDATE_EPOCHS`]; with the network's sizes,
/// [`MAX_MEMORY_BYTES`] and [`MAX_UPDATE_WORK`]) checked before anything is allocated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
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

/// Most environments of one run.
pub const MAX_NUM_ENVS: usize = 1024;
/// Longest rollout per environment and iteration.
pub const MAX_STEPS_PER_ENV: usize = 1 << 20;
/// Most samples of one iteration (`num_envs * steps_per_env`; also the largest minibatch).
pub const MAX_ROLLOUT: usize = 1 << 22;
/// Most hidden layers.
pub const MAX_HIDDEN_LAYERS: usize = 16;
/// Widest hidden layer.
pub const MAX_HIDDEN_WIDTH: usize = 4096;
/// Most passes over the rollout per iteration.
pub const MAX_UPDATE_EPOCHS: usize = 1000;
/// Largest estimated memory of a learner ([`PpoConfig::memory_bytes`]): 1 GiB.
pub const MAX_MEMORY_BYTES: f64 = (1u64 << 30) as f64;
/// Largest update of one iteration, in sample-parameter products
/// (`update_epochs * num_envs * steps_per_env * (actor + critic parameters)`, about a minute of
/// one core per 1e10): 1e11.
pub const MAX_UPDATE_WORK: f64 = 1e11;

impl PpoConfig {
    /// Checks ranges and the size bounds that need no network sizes; the error names the
    /// offending field.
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
        for (name, v, max) in [
            ("num_envs", self.num_envs, MAX_NUM_ENVS),
            ("steps_per_env", self.steps_per_env, MAX_STEPS_PER_ENV),
            ("update_epochs", self.update_epochs, MAX_UPDATE_EPOCHS),
            ("minibatch_size", self.minibatch_size, MAX_ROLLOUT),
            (
                "hidden (number of layers)",
                self.hidden.len(),
                MAX_HIDDEN_LAYERS,
            ),
        ] {
            if v > max {
                return bad(format!("{name} must be at most {max}, got {v}"));
            }
        }
        if let Some(i) = self.hidden.iter().position(|&h| h > MAX_HIDDEN_WIDTH) {
            return bad(format!(
                "hidden[{i}] is {}; layer widths must be at most {MAX_HIDDEN_WIDTH}",
                self.hidden[i]
            ));
        }
        if self.num_envs * self.steps_per_env > MAX_ROLLOUT {
            return bad(format!(
                "num_envs * steps_per_env must be at most {MAX_ROLLOUT} samples per iteration, got {} * {}",
                self.num_envs, self.steps_per_env
            ));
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
        // magnitudes beyond these make the update overflow (NaN weights) rather than learn
        for (name, v, lo, hi) in [
            ("learning_rate", self.learning_rate, 0.0, 1.0),
            ("clip_coef", self.clip_coef, 0.0, 10.0),
            ("vf_coef", self.vf_coef, 0.0, 1e3),
            ("ent_coef", self.ent_coef, -1e3, 1e3),
            ("max_grad_norm", self.max_grad_norm, 0.0, 1e6),
            ("obs_clip", self.obs_clip, 0.0, 1e6),
            ("init_log_std", self.init_log_std, -20.0, 5.0),
            ("reward_scale", self.reward_scale, -1e6, 1e6),
        ] {
            if !(lo..=hi).contains(&v) {
                return bad(format!("{name} must be in [{lo}, {hi}], got {v}"));
            }
        }
        if !(0.0..=1.0).contains(&self.reward_centering_rate) {
            return bad(format!(
                "reward_centering_rate must be in [0,1], got {}",
                self.reward_centering_rate
            ));
        }
        Ok(())
    }

    /// Checks the bounds that depend on the network's sizes (after [`PpoConfig::validate`]): the
    /// estimated memory of the learner ([`PpoConfig::memory_bytes`], at most
    /// [`MAX_MEMORY_BYTES`]) and the work of one update (at most [`MAX_UPDATE_WORK`]).
    pub fn check_size(&self, observation_size: usize, space: ActionSpace) -> Result<(), RlError> {
        let bytes = self.memory_bytes(observation_size, space);
        if bytes > MAX_MEMORY_BYTES {
            return Err(RlError::Config(format!(
                "this configuration needs about {:.1} GiB (num_envs {}, steps_per_env {}, hidden {:?}, \
                 observation size {observation_size}); the limit is {:.0} GiB",
                bytes / MAX_MEMORY_BYTES,
                self.num_envs,
                self.steps_per_env,
                self.hidden,
                MAX_MEMORY_BYTES / (1u64 << 30) as f64
            )));
        }
        let params = param_count(&self.actor_sizes(observation_size, space))
            + param_count(&self.critic_sizes(observation_size));
        let work =
            self.update_epochs as f64 * self.num_envs as f64 * self.steps_per_env as f64 * params;
        if work > MAX_UPDATE_WORK {
            return Err(RlError::Config(format!(
                "one update would take {work:.1e} sample-parameter products (update_epochs {} x {} samples x \
                 {params} parameters); the limit is {MAX_UPDATE_WORK:.0e}: lower update_epochs, the rollout or hidden",
                self.update_epochs,
                self.num_envs * self.steps_per_env
            )));
        }
        Ok(())
    }

    /// Estimated bytes of a learner with this config: the networks with their Adam moments and
    /// gradients, the rollout storage of every environment and of the batch, and the minibatch
    /// workspaces (float64 throughout).
    pub fn memory_bytes(&self, observation_size: usize, space: ActionSpace) -> f64 {
        let actor = self.actor_sizes(observation_size, space);
        let critic = self.critic_sizes(observation_size);
        let params = param_count(&actor) + param_count(&critic);
        let n = self.num_envs as f64 * self.steps_per_env as f64;
        let per_sample = 3.0 * observation_size as f64 + 2.0 * space.action_len() as f64 + 8.0;
        let mb = (self.minibatch_size as f64).min(n);
        let units: f64 = actor.iter().chain(&critic).map(|&u| u as f64).sum();
        8.0 * (5.0 * params + n * per_sample + 3.0 * mb * units)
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

/// Parameters of an MLP with these layer sizes (in f64: sizes from a file may be huge).
fn param_count(sizes: &[usize]) -> f64 {
    sizes
        .windows(2)
        .map(|w| (w[0] as f64 + 1.0) * w[1] as f64)
        .sum()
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
