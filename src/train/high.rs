//! The higher-level run: discrete PPO on [`HighLevelEnv`]s over the shipped primitives (or the
//! configured ones, [`HighEnvConfig::primitives`]).

use super::trainer::{TrainConfig, TrainableEnv, Trainer};
use crate::control::pretrained;
use crate::env::high::{HighEnvConfig, HighEnvState, HighLevelEnv};
use crate::error::Result;
use crate::rl::ppo::PpoConfig;
use crate::rng::Rng;

impl TrainableEnv for HighLevelEnv {
    type Config = HighEnvConfig;
    type State = HighEnvState;
    const KIND: &'static str = "chemoswim-high-checkpoint";

    fn build(config: &HighEnvConfig, index: usize, seed: u64) -> Result<Self> {
        let lib = pretrained::library_from(config.robot, config.hinges, &config.primitives)?;
        let s = Rng::new(seed).fork(1000 + index as u64).next_u64();
        HighLevelEnv::new(config.clone(), lib, s)
    }

    fn save(&self) -> HighEnvState {
        self.parts()
    }

    fn restore(&mut self, s: &HighEnvState) -> Result<()> {
        self.restore_parts(s)
    }
}

/// A higher-level training run.
pub type HighTrainer = Trainer<HighLevelEnv>;
/// Its configuration.
pub type HighTrainConfig = TrainConfig<HighEnvConfig>;

/// Defaults: 8 environments x 64 decisions per iteration, 64-64 tanh, entropy bonus for exploration.
pub fn high_config(env: HighEnvConfig, seed: u64) -> HighTrainConfig {
    let ppo = PpoConfig {
        seed,
        num_envs: 8,
        steps_per_env: 64,
        hidden: vec![64, 64],
        learning_rate: 3e-4,
        gamma: 0.95,
        gae_lambda: 0.95,
        update_epochs: 5,
        minibatch_size: 128,
        ent_coef: 0.01,
        reward_centering: true,
        ..PpoConfig::default()
    };
    TrainConfig { env, ppo }
}
