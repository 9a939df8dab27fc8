//! Deployable policy: actor network + frozen observation normaliser + action space.
//!
//! This is what the simulation runs once trained (or loads from a JSON policy
//! file, see [`crate::rl::weights`]). It owns its workspaces so that acting is
//! allocation-free and can be called every physics step. Normalisation
//! statistics are never updated here: a deployed policy must behave exactly as
//! it did when it was saved. The critic is optional and only kept so that a
//! saved policy can be inspected (`value`) or used to warm-start training.

use crate::math;
use crate::rl::dist::{categorical, gaussian};
use crate::rl::env::ActionSpace;
use crate::rl::error::RlError;
use crate::rl::mlp::{Mlp, MlpWorkspace};
use crate::rl::normalize::RunningNorm;
use crate::rng::Rng;

/// A trained policy ready to act.
#[derive(Clone, Debug)]
pub struct Policy {
    observation_size: usize,
    action_space: ActionSpace,
    actor: Mlp,
    log_std: Vec<f64>,
    critic: Option<Mlp>,
    obs_norm: Option<RunningNorm>,
    meta: serde_json::Value,
    std: Vec<f64>,
    actor_ws: MlpWorkspace,
    critic_ws: Option<MlpWorkspace>,
    norm_buf: Vec<f64>,
}

impl Policy {
    /// Assembles a policy, checking that all shapes agree.
    pub fn new(
        observation_size: usize,
        action_space: ActionSpace,
        actor: Mlp,
        log_std: Vec<f64>,
        critic: Option<Mlp>,
        obs_norm: Option<RunningNorm>,
        meta: serde_json::Value,
    ) -> Result<Policy, RlError> {
        let inv = |m: String| Err(RlError::Invalid(m));
        if actor.input_size() != observation_size {
            return inv(format!(
                "actor input size {} != observation_size {observation_size}",
                actor.input_size()
            ));
        }
        if actor.output_size() != action_space.actor_outputs() {
            return inv(format!(
                "actor output size {} does not match action space {action_space:?}",
                actor.output_size()
            ));
        }
        let want_log_std = match action_space {
            ActionSpace::Continuous(n) => n,
            ActionSpace::Discrete(_) => 0,
        };
        if log_std.len() != want_log_std {
            return inv(format!(
                "log_std has length {}, expected {want_log_std}",
                log_std.len()
            ));
        }
        if let Some(c) = &critic {
            if c.input_size() != observation_size || c.output_size() != 1 {
                return inv(format!(
                    "critic sizes {:?} must map {observation_size} -> 1",
                    c.sizes()
                ));
            }
        }
        if let Some(n) = &obs_norm {
            if n.mean.len() != observation_size || n.var.len() != observation_size {
                return inv(format!(
                    "obs_norm mean/var have lengths {}/{}, expected {observation_size}",
                    n.mean.len(),
                    n.var.len()
                ));
            }
        }
        if !meta.is_object() {
            return inv("meta must be a JSON object".into());
        }
        Ok(Policy {
            observation_size,
            action_space,
            std: log_std.iter().map(|&l| math::exp(l)).collect(),
            actor_ws: actor.workspace(),
            critic_ws: critic.as_ref().map(|c| c.workspace()),
            norm_buf: vec![0.0; observation_size],
            actor,
            log_std,
            critic,
            obs_norm,
            meta,
        })
    }

    /// Observation length.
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
    /// Critic network, if stored.
    pub fn critic(&self) -> Option<&Mlp> {
        self.critic.as_ref()
    }
    /// Gaussian log-std (empty for discrete).
    pub fn log_std(&self) -> &[f64] {
        &self.log_std
    }
    /// Frozen observation normaliser.
    pub fn obs_norm(&self) -> Option<&RunningNorm> {
        self.obs_norm.as_ref()
    }
    /// Free-form provenance object.
    pub fn meta(&self) -> &serde_json::Value {
        &self.meta
    }
    /// Replaces the provenance object (must be a JSON object).
    pub fn set_meta(&mut self, meta: serde_json::Value) -> Result<(), RlError> {
        if !meta.is_object() {
            return Err(RlError::Invalid("meta must be a JSON object".into()));
        }
        self.meta = meta;
        Ok(())
    }

    fn normalise(&mut self, obs: &[f64]) {
        assert_eq!(
            obs.len(),
            self.observation_size,
            "Policy: observation length"
        );
        match &self.obs_norm {
            Some(n) => n.normalize(obs, &mut self.norm_buf),
            None => self.norm_buf.copy_from_slice(obs),
        }
    }

    /// Greedy action, allocation-free. Continuous: the mean clipped to `[-1,1]`
    /// (`out.len() == n`); discrete: argmax index as f64 (`out.len() == 1`).
    pub fn act_deterministic(&mut self, obs: &[f64], out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.action_space.action_len(),
            "Policy: action length"
        );
        self.normalise(obs);
        let y = self.actor.forward(&self.norm_buf, &mut self.actor_ws);
        match self.action_space {
            ActionSpace::Continuous(_) => {
                for (o, &m) in out.iter_mut().zip(y) {
                    *o = m.clamp(-1.0, 1.0);
                }
            }
            ActionSpace::Discrete(_) => out[0] = categorical::argmax(y) as f64,
        }
    }

    /// Sampled action (as during training, clipped to `[-1,1]` for continuous), allocation-free.
    pub fn act_stochastic(&mut self, obs: &[f64], rng: &mut Rng, out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.action_space.action_len(),
            "Policy: action length"
        );
        self.normalise(obs);
        let y = self.actor.forward(&self.norm_buf, &mut self.actor_ws);
        match self.action_space {
            ActionSpace::Continuous(_) => {
                gaussian::sample(y, &self.std, rng, out);
                out.iter_mut().for_each(|a| *a = a.clamp(-1.0, 1.0));
            }
            ActionSpace::Discrete(_) => out[0] = categorical::sample(y, rng) as f64,
        }
    }

    /// Critic's value estimate of `obs`, if a critic is stored.
    pub fn value(&mut self, obs: &[f64]) -> Option<f64> {
        self.normalise(obs);
        let c = self.critic.as_ref()?;
        let ws = self.critic_ws.as_mut()?;
        Some(c.forward(&self.norm_buf, ws)[0])
    }
}
