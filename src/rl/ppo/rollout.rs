//! Rollout collection: each environment's window of its continuing trajectory, in its own slot
//! (on rayon threads natively when asked, one after another on wasm32; the same bits either way).

use crate::rl::dist::{categorical, gaussian};
use crate::rl::env::{ActionSpace, ContinuingEnv};
use crate::rl::mlp::{Mlp, MlpWorkspace};
use crate::rl::normalize::RunningNorm;
use crate::rng::Rng;

/// Per-env rollout state and storage.
#[derive(Clone, Debug)]
pub(crate) struct EnvSlot {
    pub(crate) rng: Rng,
    pub(crate) actor_ws: MlpWorkspace,
    pub(crate) critic_ws: MlpWorkspace,
    pub(crate) raw: Vec<f64>,
    pub(crate) norm: Vec<f64>,
    pub(crate) sample: Vec<f64>,
    pub(crate) clipped: Vec<f64>,
    pub(crate) metrics: Vec<f64>,
    pub(crate) obs: Vec<f64>,
    pub(crate) raw_obs: Vec<f64>,
    pub(crate) actions: Vec<f64>,
    pub(crate) logp: Vec<f64>,
    pub(crate) values: Vec<f64>,
    pub(crate) rewards: Vec<f64>,
    pub(crate) metric_sums: Vec<f64>,
    pub(crate) bootstrap: f64,
}

impl EnvSlot {
    pub(crate) fn new(
        rng: Rng,
        actor: &Mlp,
        critic: &Mlp,
        space: ActionSpace,
        steps: usize,
    ) -> Self {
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
pub(crate) struct RolloutCtx<'a> {
    pub(crate) actor: &'a Mlp,
    pub(crate) critic: &'a Mlp,
    pub(crate) log_std: &'a [f64],
    pub(crate) std: &'a [f64],
    pub(crate) norm: Option<&'a RunningNorm>,
    pub(crate) space: ActionSpace,
    pub(crate) steps: usize,
}

pub(crate) fn collect_rollout<E: ContinuingEnv>(
    env: &mut E,
    slot: &mut EnvSlot,
    ctx: &RolloutCtx<'_>,
) {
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

pub(crate) fn run_rollouts<E: ContinuingEnv>(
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
