//! The lower-level run: PPO on [`LowLevelEnv`]s with this crate's tuned defaults.

use super::trainer::{TrainConfig, TrainableEnv, Trainer};
use crate::env::low::{LowEnvConfig, LowEnvState, LowLevelEnv};
use crate::error::Result;
use crate::rl::ppo::PpoConfig;
use crate::robot::Topology;

impl TrainableEnv for LowLevelEnv {
    type Config = LowEnvConfig;
    type State = LowEnvState;
    const KIND: &'static str = "chemoswim-low-checkpoint";

    fn build(config: &LowEnvConfig, _index: usize, _seed: u64) -> Result<Self> {
        LowLevelEnv::new(*config)
    }

    fn save(&self) -> LowEnvState {
        LowLevelEnv::save(self)
    }

    fn restore(&mut self, state: &LowEnvState) -> Result<()> {
        LowLevelEnv::restore(self, state)
    }

    /// `"at_bound"` when it is not the default, the chain's `"box_scale"` when it is not 1, and
    /// the ring's `"ring_box"` always: the primitives
    /// of the policy run with them (under the hinge box the policy observes the hinge deviations;
    /// a ring policy without it is from before the hinge box became the default, and is read as
    /// trained in the link box, [`crate::control::primitives::policy_ring_box`]).
    fn deploy_meta(config: &LowEnvConfig) -> serde_json::Map<String, serde_json::Value> {
        let mut m = serde_json::Map::new();
        if !config.at_bound.is_default() {
            m.insert("at_bound".into(), config.at_bound.name().into());
        }
        if config.robot == crate::robot::Topology::Ameboid {
            let b = config.ring_box.unwrap_or_default();
            m.insert("ring_box".into(), b.name().into());
        }
        if let Some(s) = config.box_scale.filter(|s| *s != 1.0) {
            m.insert("box_scale".into(), s.into());
        }
        m
    }
}

/// A lower-level training run.
pub type LowTrainer = Trainer<LowLevelEnv>;
/// Its configuration.
pub type LowTrainConfig = TrainConfig<LowEnvConfig>;

/// Defaults tuned for this crate's robots (docs/training.md): 8 reset-free environments, 64-64 tanh,
/// constant learning rate, reward centring.
pub fn low_config(env: LowEnvConfig, seed: u64) -> LowTrainConfig {
    let ppo = PpoConfig {
        seed,
        num_envs: 8,
        steps_per_env: 128,
        hidden: vec![64, 64],
        learning_rate: 3e-4,
        gamma: 0.99,
        gae_lambda: 0.95,
        clip_coef: 0.2,
        update_epochs: 5,
        minibatch_size: 256,
        reward_centering: true,
        // The ring's 20 hinges random-walk into their limits quickly: explore gently, and keep the
        // raw joint angles (already O(1)) as observations instead of statistics that collapse
        // while the robot is stuck at a limit.
        init_log_std: if env.robot == Topology::Ameboid {
            -1.6
        } else {
            -0.5
        },
        obs_norm: env.robot != Topology::Ameboid,
        ..PpoConfig::default()
    };
    TrainConfig { env, ppo }
}
