//! Proximal Policy Optimisation for continuing tasks.
//!
//! The algorithm follows CleanRL's `ppo_continuous_action.py` (clipped
//! surrogate, clipped value loss, per-minibatch advantage normalisation, global
//! gradient-norm clipping, one Adam over all parameters with ε = 1e-5,
//! orthogonal init, separate actor and critic networks, state-independent
//! log-std) with the changes a *reset-free* setting needs:
//!
//! * no terminal flags: each rollout is a window of one endless trajectory per
//!   env and GAE bootstraps from the value after the window (`rl::gae`);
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

mod config;
mod loss;
mod rollout;

use crate::math;
use crate::rl::adam::Adam;
use crate::rl::env::{ActionSpace, ContinuingEnv};
use crate::rl::error::RlError;
use crate::rl::gae::{gae_continuing, RewardCentering};
use crate::rl::mlp::Mlp;
use crate::rl::normalize::RunningNorm;
use crate::rl::policy::Policy;
use crate::rng::Rng;

pub use config::{
    IterationStats, MetricMean, PpoConfig, MAX_HIDDEN_LAYERS, MAX_HIDDEN_WIDTH, MAX_MEMORY_BYTES,
    MAX_NUM_ENVS, MAX_ROLLOUT, MAX_STEPS_PER_ENV, MAX_UPDATE_EPOCHS, MAX_UPDATE_WORK,
};
use loss::{loss_and_grad, Batch, MbStats, Scratch};
use rollout::{run_rollouts, EnvSlot, RolloutCtx};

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
        config.check_size(observation_size, action_space)?;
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
