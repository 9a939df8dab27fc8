//! Proximal Policy Optimisation for continuing tasks.
//!
//! The algorithm follows CleanRL's `ppo_continuous_action.py` (clipped
//! surrogate, clipped value loss, per-minibatch advantage normalisation, global
//! gradient-norm clipping, one Adam over all parameters with ε = 1e-5,
//! orthogonal init, separate actor and critic networks, state-independent
//! log-std) with the changes a *reset-free* setting needs:
//!
//! * no terminal flags: each rollout is a window of one endless trajectory per
//!   env and GAE bootstraps from the value after the window ([`crate::rl::gae`]);
//! * optional reward centring (Naik et al. 2024) and a reward scale;
//! * constant learning rate (annealing assumes a known end of training, which
//!   an interactive browser session does not have).
//!
//! Determinism: every environment owns a forked [`Rng`] stored in the learner,
//! and the observation normaliser is frozen during a rollout and updated once
//! afterwards in env order. Rollouts of different envs are therefore
//! independent computations, and running them on rayon threads (native, when
//! `parallel` is set) or one after another (always on wasm32) gives the same
//! bits. The update phase is sequential and uses the learner's own RNG for
//! minibatch shuffling. Nothing here reads a clock; callers time iterations.
//!
//! Allocation: per-env buffers (workspaces, rollout storage) are allocated once
//! (on the first iteration, sized from the env) and reused, so an env step
//! allocates nothing.

use serde::{Deserialize, Serialize};

use crate::rl::adam::Adam;
use crate::rl::dist::{categorical, gaussian};
use crate::rl::env::{ActionSpace, ContinuingEnv};
use crate::rl::error::RlError;
use crate::rl::gae::{gae_continuing, RewardCentering};
use crate::rl::math;
use crate::rl::mlp::{BatchWorkspace, Mlp, MlpWorkspace};
use crate::rl::normalize::RunningNorm;
use crate::rl::policy::Policy;
use crate::rng::Rng;

/// PPO hyper-parameters. Every field has a default (`#[serde(default)]`), so a
/// partial JSON object such as `{"num_envs": 4}` is a valid config.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PpoConfig {
    /// Seed for initialisation, per-env action noise and minibatch shuffling.
    pub seed: u64,
    /// Number of environments passed to [`Ppo::iterate`].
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
    /// Metric name (from [`ContinuingEnv::metric_names`]).
    pub name: String,
    /// Mean over all steps of all envs.
    pub mean: f64,
}

/// Summary of one [`Ppo::iterate`] call (no timing: the caller measures time).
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

/// Per-env rollout state and storage.
#[derive(Clone, Debug)]
pub(crate) struct EnvSlot {
    pub(crate) rng: Rng,
    actor_ws: MlpWorkspace,
    critic_ws: MlpWorkspace,
    raw: Vec<f64>,
    norm: Vec<f64>,
    sample: Vec<f64>,
    clipped: Vec<f64>,
    metrics: Vec<f64>,
    obs: Vec<f64>,
    raw_obs: Vec<f64>,
    actions: Vec<f64>,
    logp: Vec<f64>,
    values: Vec<f64>,
    rewards: Vec<f64>,
    metric_sums: Vec<f64>,
    bootstrap: f64,
}

impl EnvSlot {
    fn new(rng: Rng, actor: &Mlp, critic: &Mlp, space: ActionSpace, steps: usize) -> Self {
        let obs = actor.input_size();
        let alen = space.action_len();
        EnvSlot {
            rng,
            actor_ws: actor.workspace(),
            critic_ws: critic.workspace(),
            raw: vec![0.0; obs],
            norm: vec![0.0; obs],
            sample: vec![0.0; alen],
            clipped: vec![0.0; alen],
            metrics: Vec::new(),
            obs: vec![0.0; steps * obs],
            raw_obs: vec![0.0; steps * obs],
            actions: vec![0.0; steps * alen],
            logp: vec![0.0; steps],
            values: vec![0.0; steps],
            rewards: vec![0.0; steps],
            metric_sums: Vec::new(),
            bootstrap: 0.0,
        }
    }
}

/// Read-only data shared by all rollout workers.
struct RolloutCtx<'a> {
    actor: &'a Mlp,
    critic: &'a Mlp,
    log_std: &'a [f64],
    std: &'a [f64],
    norm: Option<&'a RunningNorm>,
    space: ActionSpace,
    steps: usize,
}

fn collect_rollout<E: ContinuingEnv>(env: &mut E, slot: &mut EnvSlot, ctx: &RolloutCtx<'_>) {
    let obs_n = slot.raw.len();
    let alen = ctx.space.action_len();
    let n_metrics = env.metric_names().len();
    if slot.metrics.len() != n_metrics {
        slot.metrics = vec![0.0; n_metrics];
    }
    slot.metric_sums.clear();
    slot.metric_sums.resize(n_metrics, 0.0);
    let EnvSlot {
        rng,
        actor_ws,
        critic_ws,
        raw,
        norm,
        sample,
        clipped,
        metrics,
        obs,
        raw_obs,
        actions,
        logp,
        values,
        rewards,
        metric_sums,
        bootstrap,
    } = slot;
    for t in 0..ctx.steps {
        env.observe(raw);
        raw_obs[t * obs_n..(t + 1) * obs_n].copy_from_slice(raw);
        match ctx.norm {
            Some(n) => n.normalize(raw, norm),
            None => norm.copy_from_slice(raw),
        }
        obs[t * obs_n..(t + 1) * obs_n].copy_from_slice(norm);
        let out = ctx.actor.forward(norm, actor_ws);
        match ctx.space {
            ActionSpace::Continuous(_) => {
                gaussian::sample(out, ctx.std, rng, sample);
                logp[t] = gaussian::log_prob(out, ctx.log_std, sample);
                for (c, &s) in clipped.iter_mut().zip(sample.iter()) {
                    *c = s.clamp(-1.0, 1.0);
                }
            }
            ActionSpace::Discrete(_) => {
                let a = categorical::sample(out, rng);
                logp[t] = categorical::log_prob(out, a);
                sample[0] = a as f64;
                clipped[0] = a as f64;
            }
        }
        actions[t * alen..(t + 1) * alen].copy_from_slice(sample);
        values[t] = ctx.critic.forward(norm, critic_ws)[0];
        rewards[t] = env.step(clipped, metrics);
        for (s, m) in metric_sums.iter_mut().zip(metrics.iter()) {
            *s += m;
        }
    }
    env.observe(raw);
    match ctx.norm {
        Some(n) => n.normalize(raw, norm),
        None => norm.copy_from_slice(raw),
    }
    *bootstrap = ctx.critic.forward(norm, critic_ws)[0];
}

/// Flattened rollout of all envs (index `env * steps + t`).
#[derive(Clone, Debug, Default)]
pub(crate) struct Batch {
    pub(crate) obs: Vec<f64>,
    pub(crate) actions: Vec<f64>,
    pub(crate) logp: Vec<f64>,
    pub(crate) values: Vec<f64>,
    pub(crate) advantages: Vec<f64>,
    pub(crate) returns: Vec<f64>,
}

/// Minibatch buffers.
#[derive(Clone, Debug)]
pub(crate) struct Scratch {
    mb_obs: Vec<f64>,
    mb_adv: Vec<f64>,
    actor_bw: BatchWorkspace,
    critic_bw: BatchWorkspace,
    d_actor: Vec<f64>,
    d_critic: Vec<f64>,
    pub(crate) g_actor: Vec<f64>,
    pub(crate) g_critic: Vec<f64>,
    pub(crate) g_log_std: Vec<f64>,
}

impl Scratch {
    fn new(actor: &Mlp, critic: &Mlp, log_std_len: usize, mb: usize) -> Self {
        Scratch {
            mb_obs: vec![0.0; mb * actor.input_size()],
            mb_adv: vec![0.0; mb],
            actor_bw: actor.batch_workspace(mb),
            critic_bw: critic.batch_workspace(mb),
            d_actor: vec![0.0; mb * actor.output_size()],
            d_critic: vec![0.0; mb],
            g_actor: vec![0.0; actor.num_params()],
            g_critic: vec![0.0; critic.num_params()],
            g_log_std: vec![0.0; log_std_len],
        }
    }
}

/// Per-minibatch results.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct MbStats {
    pub(crate) loss: f64,
    pub(crate) pg_loss: f64,
    pub(crate) v_loss: f64,
    pub(crate) entropy: f64,
    pub(crate) approx_kl: f64,
    pub(crate) clip_frac: f64,
}

/// Computes the PPO loss on minibatch `idx` and writes its gradient into
/// `s.g_actor`, `s.g_critic`, `s.g_log_std` (overwritten).
#[allow(clippy::too_many_arguments)]
pub(crate) fn loss_and_grad(
    cfg: &PpoConfig,
    space: ActionSpace,
    actor: &Mlp,
    critic: &Mlp,
    log_std: &[f64],
    batch: &Batch,
    idx: &[usize],
    s: &mut Scratch,
) -> MbStats {
    let m = idx.len();
    let mf = m as f64;
    let obs_n = actor.input_size();
    let n_out = actor.output_size();
    let alen = space.action_len();
    for (r, &i) in idx.iter().enumerate() {
        s.mb_obs[r * obs_n..(r + 1) * obs_n]
            .copy_from_slice(&batch.obs[i * obs_n..(i + 1) * obs_n]);
        s.mb_adv[r] = batch.advantages[i];
    }
    let adv = &mut s.mb_adv[..m];
    if cfg.norm_adv && m > 1 {
        let mean = adv.iter().sum::<f64>() / mf;
        let var = adv.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / (mf - 1.0);
        let denom = var.sqrt() + 1e-8;
        adv.iter_mut().for_each(|a| *a = (*a - mean) / denom);
    }
    s.g_actor.fill(0.0);
    s.g_critic.fill(0.0);
    s.g_log_std.fill(0.0);
    let d_actor = &mut s.d_actor[..m * n_out];
    d_actor.fill(0.0);
    let out = actor.forward_batch(&s.mb_obs[..m * obs_n], m, &mut s.actor_bw);
    let mut st = MbStats::default();
    let c = cfg.clip_coef;
    let ent_grad = -cfg.ent_coef / mf;
    let entropy_const = match space {
        ActionSpace::Continuous(_) => gaussian::entropy(log_std),
        ActionSpace::Discrete(_) => 0.0,
    };
    for (r, &i) in idx.iter().enumerate() {
        let o = &out[r * n_out..(r + 1) * n_out];
        let a = &batch.actions[i * alen..(i + 1) * alen];
        let (new_lp, ent) = match space {
            ActionSpace::Continuous(_) => (gaussian::log_prob(o, log_std, a), entropy_const),
            ActionSpace::Discrete(_) => {
                let ai = a[0] as usize;
                (categorical::log_prob(o, ai), categorical::entropy(o))
            }
        };
        let log_ratio = new_lp - batch.logp[i];
        let ratio = math::exp(log_ratio);
        let adv_r = adv[r];
        let pg1 = -adv_r * ratio;
        let pg2 = -adv_r * ratio.clamp(1.0 - c, 1.0 + c);
        let g_lp = if pg1 >= pg2 { -adv_r * ratio / mf } else { 0.0 };
        st.pg_loss += pg1.max(pg2);
        st.entropy += ent;
        st.approx_kl += (ratio - 1.0) - log_ratio;
        if (ratio - 1.0).abs() > c {
            st.clip_frac += 1.0;
        }
        let d = &mut d_actor[r * n_out..(r + 1) * n_out];
        match space {
            ActionSpace::Continuous(_) => {
                gaussian::log_prob_grad(o, log_std, a, g_lp, d, &mut s.g_log_std);
                s.g_log_std.iter_mut().for_each(|g| *g += ent_grad);
            }
            ActionSpace::Discrete(_) => categorical::grad(o, a[0] as usize, g_lp, ent_grad, d),
        }
    }
    actor.backward_batch(d_actor, &mut s.actor_bw, &mut s.g_actor);
    let v = critic.forward_batch(&s.mb_obs[..m * obs_n], m, &mut s.critic_bw);
    let d_critic = &mut s.d_critic[..m];
    for (r, &i) in idx.iter().enumerate() {
        let (ret, old_v, new_v) = (batch.returns[i], batch.values[i], v[r]);
        let unc = (new_v - ret) * (new_v - ret);
        let (loss, grad) = if cfg.clip_vloss {
            let diff = new_v - old_v;
            let v_clip = old_v + diff.clamp(-c, c);
            let cl = (v_clip - ret) * (v_clip - ret);
            if unc >= cl {
                (0.5 * unc, new_v - ret)
            } else {
                let g = if diff.abs() < c { v_clip - ret } else { 0.0 };
                (0.5 * cl, g)
            }
        } else {
            (0.5 * unc, new_v - ret)
        };
        st.v_loss += loss;
        d_critic[r] = cfg.vf_coef * grad / mf;
    }
    critic.backward_batch(d_critic, &mut s.critic_bw, &mut s.g_critic);
    st.pg_loss /= mf;
    st.v_loss /= mf;
    st.entropy /= mf;
    st.approx_kl /= mf;
    st.clip_frac /= mf;
    st.loss = st.pg_loss - cfg.ent_coef * st.entropy + cfg.vf_coef * st.v_loss;
    st
}

/// The PPO learner. Create with [`Ppo::new`], call [`Ppo::iterate`] repeatedly,
/// export with [`Ppo::policy`] / [`Ppo::checkpoint_json`].
#[derive(Clone, Debug)]
pub struct Ppo {
    pub(crate) config: PpoConfig,
    pub(crate) observation_size: usize,
    pub(crate) action_space: ActionSpace,
    pub(crate) actor: Mlp,
    pub(crate) critic: Mlp,
    pub(crate) log_std: Vec<f64>,
    pub(crate) adam_actor: Adam,
    pub(crate) adam_critic: Adam,
    pub(crate) adam_log_std: Adam,
    pub(crate) obs_norm: Option<RunningNorm>,
    pub(crate) centering: RewardCentering,
    pub(crate) rng: Rng,
    pub(crate) iteration: u64,
    pub(crate) slots: Vec<EnvSlot>,
    batch: Batch,
    scratch: Scratch,
    indices: Vec<usize>,
    scaled_rewards: Vec<f64>,
}

impl Ppo {
    /// New learner with freshly initialised networks.
    pub fn new(
        config: PpoConfig,
        observation_size: usize,
        action_space: ActionSpace,
    ) -> Result<Ppo, RlError> {
        config.validate()?;
        if observation_size == 0 {
            return Err(RlError::Config(
                "observation_size must be at least 1".into(),
            ));
        }
        if action_space.actor_outputs() == 0 {
            return Err(RlError::Config(
                "action space must have at least one action".into(),
            ));
        }
        let mut rng = Rng::new(config.seed);
        let actor = Mlp::orthogonal(
            &config.actor_sizes(observation_size, action_space),
            0.01,
            &mut rng,
        );
        let critic = Mlp::orthogonal(&config.critic_sizes(observation_size), 1.0, &mut rng);
        let log_std = match action_space {
            ActionSpace::Continuous(n) => vec![config.init_log_std; n],
            ActionSpace::Discrete(_) => Vec::new(),
        };
        let env_rngs = (0..config.num_envs).map(|i| rng.fork(i as u64)).collect();
        let obs_norm = config
            .obs_norm
            .then(|| RunningNorm::new(observation_size, config.obs_clip));
        Ok(Ppo::assemble(
            config,
            observation_size,
            action_space,
            actor,
            critic,
            log_std,
            None,
            obs_norm,
            RewardCentering::new(),
            rng,
            env_rngs,
            0,
        ))
    }

    /// Convenience: [`Ppo::new`] with the sizes taken from `env`.
    pub fn for_env<E: ContinuingEnv>(config: PpoConfig, env: &E) -> Result<Ppo, RlError> {
        Ppo::new(config, env.observation_size(), env.action_space())
    }

    #[allow(clippy::too_many_arguments)]
    pub(crate) fn assemble(
        config: PpoConfig,
        observation_size: usize,
        action_space: ActionSpace,
        actor: Mlp,
        critic: Mlp,
        log_std: Vec<f64>,
        adams: Option<(Adam, Adam, Adam)>,
        obs_norm: Option<RunningNorm>,
        centering: RewardCentering,
        rng: Rng,
        env_rngs: Vec<Rng>,
        iteration: u64,
    ) -> Ppo {
        let lr = config.learning_rate;
        let (adam_actor, adam_critic, adam_log_std) = adams.unwrap_or_else(|| {
            (
                Adam::new(actor.num_params(), lr),
                Adam::new(critic.num_params(), lr),
                Adam::new(log_std.len(), lr),
            )
        });
        let steps = config.steps_per_env;
        let slots = env_rngs
            .into_iter()
            .map(|r| EnvSlot::new(r, &actor, &critic, action_space, steps))
            .collect();
        let n = steps * config.num_envs;
        let alen = action_space.action_len();
        let batch = Batch {
            obs: vec![0.0; n * observation_size],
            actions: vec![0.0; n * alen],
            logp: vec![0.0; n],
            values: vec![0.0; n],
            advantages: vec![0.0; n],
            returns: vec![0.0; n],
        };
        let mb = config.minibatch_size.min(n);
        let scratch = Scratch::new(&actor, &critic, log_std.len(), mb);
        Ppo {
            config,
            observation_size,
            action_space,
            actor,
            critic,
            log_std,
            adam_actor,
            adam_critic,
            adam_log_std,
            obs_norm,
            centering,
            rng,
            iteration,
            slots,
            batch,
            scratch,
            indices: (0..n).collect(),
            scaled_rewards: vec![0.0; n],
        }
    }

    /// Starts from the networks of a trained `policy` (fine-tuning, e.g. a general chemotaxis policy
    /// in a new scenario): actor, critic if stored, log-std and observation normalisation are
    /// copied; the optimiser state stays fresh. The policy must have this learner's sizes.
    pub fn warm_start(&mut self, policy: &Policy) -> Result<(), RlError> {
        let mismatch = |what: &str| {
            RlError::Config(format!(
                "the initial policy's {what} differs from this run's (observation {}, {:?}, actor {:?})",
                self.observation_size,
                self.action_space,
                self.actor.sizes()
            ))
        };
        if policy.observation_size() != self.observation_size {
            return Err(mismatch("observation size"));
        }
        if policy.action_space() != self.action_space {
            return Err(mismatch("action space"));
        }
        if policy.actor().sizes() != self.actor.sizes() {
            return Err(mismatch("actor network"));
        }
        if let Some(c) = policy.critic() {
            if c.sizes() != self.critic.sizes() {
                return Err(mismatch("critic network"));
            }
        }
        if policy.obs_norm().is_some() != self.obs_norm.is_some() {
            return Err(mismatch("observation normalisation"));
        }
        self.actor = policy.actor().clone();
        if let Some(c) = policy.critic() {
            self.critic = c.clone();
        }
        self.log_std = policy.log_std().to_vec();
        self.obs_norm = policy.obs_norm().cloned();
        Ok(())
    }

    /// The configuration.
    pub fn config(&self) -> &PpoConfig {
        &self.config
    }
    /// Completed iterations.
    pub fn iteration(&self) -> u64 {
        self.iteration
    }
    /// Observation size.
    pub fn observation_size(&self) -> usize {
        self.observation_size
    }
    /// Action space.
    pub fn action_space(&self) -> ActionSpace {
        self.action_space
    }
    /// Actor network.
    pub fn actor(&self) -> &Mlp {
        &self.actor
    }
    /// Critic network.
    pub fn critic(&self) -> &Mlp {
        &self.critic
    }
    /// Gaussian log-std (empty for discrete actions).
    pub fn log_std(&self) -> &[f64] {
        &self.log_std
    }
    /// Observation normaliser, if enabled.
    pub fn obs_norm(&self) -> Option<&RunningNorm> {
        self.obs_norm.as_ref()
    }

    /// Deployable snapshot of the current policy (with critic), `meta` = `{}`.
    pub fn policy(&self) -> Policy {
        Policy::new(
            self.observation_size,
            self.action_space,
            self.actor.clone(),
            self.log_std.clone(),
            Some(self.critic.clone()),
            self.obs_norm.clone(),
            serde_json::Value::Object(Default::default()),
        )
        .expect("learner state is always consistent")
    }

    /// One PPO iteration: collect `steps_per_env` steps from every env, then
    /// run `update_epochs` epochs of minibatch updates.
    ///
    /// # Panics
    /// If `envs.len() != num_envs` or an env's observation size / action space
    /// differs from the learner's (programming errors).
    pub fn iterate<E: ContinuingEnv>(&mut self, envs: &mut [E]) -> IterationStats {
        assert_eq!(
            envs.len(),
            self.config.num_envs,
            "Ppo::iterate: number of envs"
        );
        for (i, e) in envs.iter().enumerate() {
            assert_eq!(
                e.observation_size(),
                self.observation_size,
                "env {i}: observation size"
            );
            assert_eq!(e.action_space(), self.action_space, "env {i}: action space");
        }
        let steps = self.config.steps_per_env;
        let obs_n = self.observation_size;
        let alen = self.action_space.action_len();
        let n_envs = envs.len();
        let n = steps * n_envs;

        // ---- rollout ----
        let std: Vec<f64> = self.log_std.iter().map(|&l| math::exp(l)).collect();
        {
            let ctx = RolloutCtx {
                actor: &self.actor,
                critic: &self.critic,
                log_std: &self.log_std,
                std: &std,
                norm: self.obs_norm.as_ref(),
                space: self.action_space,
                steps,
            };
            run_rollouts(envs, &mut self.slots, &ctx, self.config.parallel);
        }

        // ---- gather, GAE ----
        let names = envs[0].metric_names();
        let mut metric_totals = vec![0.0; names.len()];
        let mut reward_total = 0.0;
        for (e, slot) in self.slots.iter().enumerate() {
            let r = e * steps..(e + 1) * steps;
            self.batch.obs[e * steps * obs_n..(e + 1) * steps * obs_n].copy_from_slice(&slot.obs);
            self.batch.actions[e * steps * alen..(e + 1) * steps * alen]
                .copy_from_slice(&slot.actions);
            self.batch.logp[r.clone()].copy_from_slice(&slot.logp);
            self.batch.values[r.clone()].copy_from_slice(&slot.values);
            for (dst, &src) in self.scaled_rewards[r].iter_mut().zip(&slot.rewards) {
                reward_total += src;
                *dst = src * self.config.reward_scale;
            }
            for (t, s) in metric_totals.iter_mut().zip(&slot.metric_sums) {
                *t += s;
            }
        }
        let mean_reward = reward_total / n as f64;
        let reward_offset = if self.config.reward_centering {
            let scaled_mean = self.scaled_rewards.iter().sum::<f64>() / n as f64;
            self.centering
                .update(scaled_mean, self.config.reward_centering_rate)
        } else {
            0.0
        };
        for (e, slot) in self.slots.iter().enumerate() {
            let r = e * steps..(e + 1) * steps;
            gae_continuing(
                &self.scaled_rewards[r.clone()],
                &self.batch.values[r.clone()],
                slot.bootstrap,
                self.config.gamma,
                self.config.gae_lambda,
                reward_offset,
                &mut self.batch.advantages[r.clone()],
                &mut self.batch.returns[r],
            );
        }
        let explained_variance = explained_variance(&self.batch.values, &self.batch.returns);

        // ---- update ----
        // Start every iteration from the identity permutation so that the
        // shuffle order depends only on the (checkpointed) RNG state.
        let mut indices = std::mem::take(&mut self.indices);
        for (k, i) in indices.iter_mut().enumerate() {
            *i = k;
        }
        let mb = self.config.minibatch_size.min(n);
        let mut acc = MbStats::default();
        let mut grad_norm_sum = 0.0;
        let mut updates = 0usize;
        for _ in 0..self.config.update_epochs {
            self.rng.shuffle(&mut indices);
            for chunk in indices.chunks(mb) {
                let st = loss_and_grad(
                    &self.config,
                    self.action_space,
                    &self.actor,
                    &self.critic,
                    &self.log_std,
                    &self.batch,
                    chunk,
                    &mut self.scratch,
                );
                let s = &mut self.scratch;
                let sq: f64 = s
                    .g_actor
                    .iter()
                    .chain(&s.g_critic)
                    .chain(&s.g_log_std)
                    .map(|g| g * g)
                    .sum();
                let norm = sq.sqrt();
                grad_norm_sum += norm;
                if self.config.max_grad_norm > 0.0 {
                    let coef = self.config.max_grad_norm / (norm + 1e-6);
                    if coef < 1.0 {
                        for g in s
                            .g_actor
                            .iter_mut()
                            .chain(s.g_critic.iter_mut())
                            .chain(s.g_log_std.iter_mut())
                        {
                            *g *= coef;
                        }
                    }
                }
                self.adam_actor.step(self.actor.params_mut(), &s.g_actor);
                self.adam_critic.step(self.critic.params_mut(), &s.g_critic);
                self.adam_log_std.step(&mut self.log_std, &s.g_log_std);
                acc.pg_loss += st.pg_loss;
                acc.v_loss += st.v_loss;
                acc.entropy += st.entropy;
                acc.approx_kl += st.approx_kl;
                acc.clip_frac += st.clip_frac;
                updates += 1;
            }
        }
        self.indices = indices;

        // ---- observation statistics (frozen during the rollout) ----
        if let Some(norm) = self.obs_norm.as_mut() {
            for slot in &self.slots {
                norm.update_batch(&slot.raw_obs, steps);
            }
        }
        self.iteration += 1;
        let u = updates as f64;
        IterationStats {
            iteration: self.iteration,
            env_steps: self.iteration * n as u64,
            mean_reward,
            metrics: names
                .iter()
                .zip(&metric_totals)
                .map(|(name, t)| MetricMean {
                    name: (*name).to_string(),
                    mean: t / n as f64,
                })
                .collect(),
            policy_loss: acc.pg_loss / u,
            value_loss: acc.v_loss / u,
            entropy: acc.entropy / u,
            approx_kl: acc.approx_kl / u,
            clip_fraction: acc.clip_frac / u,
            explained_variance,
            grad_norm: grad_norm_sum / u,
            reward_offset,
            mean_action_std: match self.action_space {
                ActionSpace::Continuous(k) => {
                    Some(self.log_std.iter().map(|&l| math::exp(l)).sum::<f64>() / k as f64)
                }
                ActionSpace::Discrete(_) => None,
            },
        }
    }
}

fn run_rollouts<E: ContinuingEnv>(
    envs: &mut [E],
    slots: &mut [EnvSlot],
    ctx: &RolloutCtx<'_>,
    parallel: bool,
) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        if parallel && envs.len() > 1 {
            use rayon::prelude::*;
            envs.par_iter_mut()
                .zip(slots.par_iter_mut())
                .for_each(|(env, slot)| collect_rollout(env, slot, ctx));
            return;
        }
    }
    #[cfg(target_arch = "wasm32")]
    let _ = parallel;
    for (env, slot) in envs.iter_mut().zip(slots.iter_mut()) {
        collect_rollout(env, slot, ctx);
    }
}

fn explained_variance(pred: &[f64], target: &[f64]) -> f64 {
    let n = target.len() as f64;
    let mt = target.iter().sum::<f64>() / n;
    let vt = target.iter().map(|y| (y - mt) * (y - mt)).sum::<f64>() / n;
    if vt == 0.0 {
        return 0.0;
    }
    let md = target.iter().zip(pred).map(|(y, p)| y - p).sum::<f64>() / n;
    let vd = target
        .iter()
        .zip(pred)
        .map(|(y, p)| (y - p - md) * (y - p - md))
        .sum::<f64>()
        / n;
    1.0 - vd / vt
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::toy::{PointTarget, SignBandit};

    fn small_config(num_envs: usize) -> PpoConfig {
        PpoConfig {
            num_envs,
            steps_per_env: 64,
            hidden: vec![16, 16],
            minibatch_size: 64,
            update_epochs: 4,
            seed: 3,
            ..PpoConfig::default()
        }
    }

    fn point_envs(n: usize, seed: u64) -> Vec<PointTarget> {
        (0..n).map(|i| PointTarget::new(seed + i as u64)).collect()
    }

    #[test]
    fn loss_gradient_matches_finite_differences() {
        for space_discrete in [false, true] {
            let cfg = PpoConfig {
                ent_coef: 0.01,
                ..small_config(2)
            };
            let (mut ppo, n) = if space_discrete {
                let mut envs: Vec<SignBandit> = (0..2).map(SignBandit::new).collect();
                let mut p = Ppo::for_env(cfg, &envs[0]).unwrap();
                p.iterate(&mut envs);
                (p, 128)
            } else {
                let mut envs = point_envs(2, 0);
                let mut p = Ppo::for_env(cfg, &envs[0]).unwrap();
                p.log_std.iter_mut().for_each(|l| *l = -0.3);
                p.iterate(&mut envs);
                (p, 128)
            };
            // Make old log-probs / values differ from the current ones so that
            // some samples are clipped and all branches are exercised.
            let mut rng = Rng::new(99);
            for i in 0..n {
                ppo.batch.logp[i] += 0.3 * rng.normal();
                ppo.batch.values[i] += 0.3 * rng.normal();
            }
            let idx: Vec<usize> = (0..40).map(|i| i * 3).collect();
            let cfg = ppo.config.clone();
            let space = ppo.action_space;
            let mut scratch = ppo.scratch.clone();
            let base = loss_and_grad(
                &cfg,
                space,
                &ppo.actor,
                &ppo.critic,
                &ppo.log_std,
                &ppo.batch,
                &idx,
                &mut scratch,
            );
            assert!(
                base.clip_frac > 0.0 && base.clip_frac < 1.0,
                "clip fraction {}",
                base.clip_frac
            );
            let analytic: Vec<f64> = scratch
                .g_actor
                .iter()
                .chain(&scratch.g_critic)
                .chain(&scratch.g_log_std)
                .cloned()
                .collect();
            let na = ppo.actor.num_params();
            let nc = ppo.critic.num_params();
            let h = 1e-6;
            let mut fd = vec![0.0; analytic.len()];
            for (k, g) in fd.iter_mut().enumerate() {
                let mut eval = |delta: f64| {
                    let (mut a, mut c, mut l) =
                        (ppo.actor.clone(), ppo.critic.clone(), ppo.log_std.clone());
                    if k < na {
                        a.params_mut()[k] += delta;
                    } else if k < na + nc {
                        c.params_mut()[k - na] += delta;
                    } else {
                        l[k - na - nc] += delta;
                    }
                    loss_and_grad(&cfg, space, &a, &c, &l, &ppo.batch, &idx, &mut scratch).loss
                };
                *g = (eval(h) - eval(-h)) / (2.0 * h);
            }
            let diff: f64 = fd
                .iter()
                .zip(&analytic)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            let norm: f64 = analytic.iter().map(|a| a * a).sum::<f64>().sqrt();
            assert!(
                diff / norm < 1e-6,
                "discrete={space_discrete}: relative error {}",
                diff / norm
            );
        }
    }

    #[test]
    fn same_seed_same_weights_and_parallel_equals_sequential() {
        let run = |parallel: bool| {
            let cfg = PpoConfig {
                parallel,
                reward_centering: true,
                ..small_config(4)
            };
            let mut envs = point_envs(4, 10);
            let mut ppo = Ppo::for_env(cfg, &envs[0]).unwrap();
            let mut stats = Vec::new();
            for _ in 0..3 {
                stats.push(ppo.iterate(&mut envs));
            }
            (
                ppo.actor.params().to_vec(),
                ppo.critic.params().to_vec(),
                ppo.log_std.clone(),
                stats,
                envs,
            )
        };
        let a = run(true);
        let b = run(true);
        let c = run(false);
        assert_eq!(a.0, b.0);
        assert_eq!(a.0, c.0, "parallel and sequential actors differ");
        assert_eq!(a.1, c.1);
        assert_eq!(a.2, c.2);
        assert_eq!(a.3, c.3);
        assert_eq!(a.4, c.4);
        let other = {
            let mut envs = point_envs(4, 10);
            let mut ppo = Ppo::for_env(
                PpoConfig {
                    seed: 4,
                    ..small_config(4)
                },
                &envs[0],
            )
            .unwrap();
            ppo.iterate(&mut envs);
            ppo.actor.params().to_vec()
        };
        assert_ne!(a.0, other);
    }

    #[test]
    fn config_validation_names_the_field() {
        let e = PpoConfig {
            gamma: 1.5,
            ..PpoConfig::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("gamma"), "{e}");
        let e = PpoConfig {
            hidden: vec![64, 0],
            ..PpoConfig::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("hidden[1]"), "{e}");
        let e = Ppo::new(
            PpoConfig {
                num_envs: 0,
                ..PpoConfig::default()
            },
            3,
            ActionSpace::Discrete(2),
        )
        .unwrap_err();
        assert!(e.to_string().contains("num_envs"), "{e}");
        let partial: PpoConfig = serde_json::from_str(r#"{"num_envs": 3}"#).unwrap();
        assert_eq!(partial.num_envs, 3);
        assert_eq!(partial.hidden, vec![64, 64]);
    }

    /// Continuous path learns: point mass must chase relocating targets.
    #[test]
    fn learns_point_target() {
        let cfg = PpoConfig {
            num_envs: 8,
            steps_per_env: 128,
            hidden: vec![32, 32],
            update_epochs: 5,
            minibatch_size: 128,
            learning_rate: 1e-3,
            reward_centering: true,
            seed: 7,
            ..PpoConfig::default()
        };
        let mut envs = point_envs(8, 100);
        let mut ppo = Ppo::for_env(cfg, &envs[0]).unwrap();
        let first = ppo.iterate(&mut envs).mean_reward;
        let mut last = first;
        let t = std::time::Instant::now();
        for _ in 0..39 {
            let s = ppo.iterate(&mut envs);
            last = s.mean_reward;
            eprintln!(
                "it {:3} reward {:.3} captures {:.4} kl {:.4} clip {:.3} ev {:.3} std {:.3}",
                s.iteration,
                s.mean_reward,
                s.metrics[2].mean,
                s.approx_kl,
                s.clip_fraction,
                s.explained_variance,
                s.mean_action_std.unwrap()
            );
        }
        eprintln!("{:.1} ms/iteration", t.elapsed().as_secs_f64() * 1e3 / 39.0);
        // Deterministic greedy evaluation.
        let mut policy = ppo.policy();
        let mut env = PointTarget::new(12345);
        let (mut obs, mut act, mut m) = ([0.0; 4], [0.0; 2], [0.0; 3]);
        let (mut total, mut captures) = (0.0, 0.0);
        for _ in 0..2000 {
            env.observe(&mut obs);
            policy.act_deterministic(&obs, &mut act);
            total += env.step(&act, &mut m);
            captures += m[2];
        }
        eprintln!(
            "first {first:.3} last {last:.3} greedy {:.3} captures {captures}",
            total / 2000.0
        );
        assert!(first < -0.5, "random policy should be poor: {first}");
        assert!(
            total / 2000.0 > -0.15,
            "greedy mean reward {}",
            total / 2000.0
        );
        assert!(captures >= 50.0, "captures {captures}");
    }

    /// Categorical path learns the sign bandit.
    #[test]
    fn learns_sign_bandit() {
        let cfg = PpoConfig {
            num_envs: 4,
            steps_per_env: 64,
            hidden: vec![16],
            update_epochs: 4,
            learning_rate: 3e-3,
            ent_coef: 0.0,
            seed: 5,
            ..PpoConfig::default()
        };
        let mut envs: Vec<SignBandit> = (0..4).map(|i| SignBandit::new(50 + i)).collect();
        let mut ppo = Ppo::for_env(cfg, &envs[0]).unwrap();
        let first = ppo.iterate(&mut envs);
        let mut last = first.clone();
        for _ in 0..19 {
            last = ppo.iterate(&mut envs);
        }
        eprintln!(
            "bandit: first {:.3} last {:.3} entropy {:.3}",
            first.mean_reward, last.mean_reward, last.entropy
        );
        assert!(first.mean_reward < 0.7);
        assert!(last.mean_reward > 0.9, "{}", last.mean_reward);
        assert_eq!(last.metrics[0].name, "correct");
        let mut p = ppo.policy();
        let mut a = [0.0];
        p.act_deterministic(&[1.0, 0.5], &mut a);
        assert_eq!(a[0], 1.0);
        p.act_deterministic(&[-1.0, 0.5], &mut a);
        assert_eq!(a[0], 0.0);
    }

    /// `cargo test --release -- --ignored --nocapture bench_iteration`
    #[test]
    #[ignore]
    fn bench_iteration() {
        for (parallel, hidden) in [(false, vec![64, 64]), (true, vec![64, 64])] {
            let cfg = PpoConfig {
                parallel,
                hidden,
                num_envs: 8,
                steps_per_env: 256,
                ..PpoConfig::default()
            };
            let mut envs = point_envs(8, 1);
            let mut ppo = Ppo::for_env(cfg, &envs[0]).unwrap();
            ppo.iterate(&mut envs);
            let t = std::time::Instant::now();
            for _ in 0..3 {
                ppo.iterate(&mut envs);
            }
            println!(
                "default config (8 envs x 256 steps, 10 epochs, mb 64, 64x64), parallel={parallel}: {:.1} ms/iteration",
                t.elapsed().as_secs_f64() * 1e3 / 3.0
            );
        }
    }
}
