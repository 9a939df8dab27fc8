//! The minibatch update: the clipped surrogate and value losses and their gradient.

use super::PpoConfig;
use crate::math;
use crate::rl::dist::{categorical, gaussian};
use crate::rl::env::ActionSpace;
use crate::rl::mlp::{BatchWorkspace, Mlp};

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
    pub(crate) mb_obs: Vec<f64>,
    pub(crate) mb_adv: Vec<f64>,
    pub(crate) actor_bw: BatchWorkspace,
    pub(crate) critic_bw: BatchWorkspace,
    pub(crate) d_actor: Vec<f64>,
    pub(crate) d_critic: Vec<f64>,
    pub(crate) g_actor: Vec<f64>,
    pub(crate) g_critic: Vec<f64>,
    pub(crate) g_log_std: Vec<f64>,
}

impl Scratch {
    pub(crate) fn new(actor: &Mlp, critic: &Mlp, log_std_len: usize, mb: usize) -> Self {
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
