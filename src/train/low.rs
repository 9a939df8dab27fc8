//! The lower-level trainer: PPO on [`LowLevelEnv`]s, one iteration at a time, with checkpoints that
//! resume bit-for-bit (the PPO state and every environment's swimmer state are saved together).
//!
//! The same type runs natively (rollouts on both cores through rayon) and in the browser worker.

use crate::env::low::{LowEnvConfig, LowEnvState, LowLevelEnv};
use crate::error::{Error, Result};
use crate::rl::ppo::{IterationStats, Ppo, PpoConfig};
use crate::robot::Topology;
use serde::{Deserialize, Serialize};

/// Everything that defines a lower-level training run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LowTrainConfig {
    /// The environment.
    pub env: LowEnvConfig,
    /// PPO settings (including the seed).
    pub ppo: PpoConfig,
}

impl LowTrainConfig {
    /// Defaults tuned for this crate's robots (README, "Training"): 8 reset-free environments, 64-64 tanh,
    /// constant learning rate, reward centring.
    pub fn new(env: LowEnvConfig, seed: u64) -> Self {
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
        LowTrainConfig { env, ppo }
    }
}

/// One row of the learning curve (the paper's Fig. 2D-F).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CurveRow {
    /// Iteration (1-based).
    pub iteration: u64,
    /// Environment steps so far.
    pub env_steps: u64,
    /// Mean reward per step.
    pub mean_reward: f64,
    /// Mean front-minus-rear pressure difference.
    pub pressure_difference: f64,
    /// Mean rotation rate of the heading.
    pub rotation_rate: f64,
    /// Mean centroid velocity along the robot's axis (chain) or polarity (ring).
    pub speed: f64,
    /// Fraction of steps replaced by the null action.
    pub rejected_fraction: f64,
    /// Policy entropy.
    pub entropy: f64,
}

impl CurveRow {
    fn from_stats(s: &IterationStats) -> Self {
        let m = |name: &str| {
            s.metrics
                .iter()
                .find(|m| m.name == name)
                .map(|m| m.mean)
                .unwrap_or(0.0)
        };
        CurveRow {
            iteration: s.iteration,
            env_steps: s.env_steps,
            mean_reward: s.mean_reward,
            pressure_difference: m("pressure_difference"),
            rotation_rate: m("rotation_rate"),
            speed: m("forward_velocity"),
            rejected_fraction: m("rejected"),
            entropy: s.entropy,
        }
    }

    /// CSV header matching [`CurveRow::csv`].
    pub const CSV_HEADER: &'static str =
        "iteration,env_steps,mean_reward,pressure_difference,rotation_rate,speed,rejected_fraction,entropy";

    /// One CSV line.
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{}",
            self.iteration,
            self.env_steps,
            self.mean_reward,
            self.pressure_difference,
            self.rotation_rate,
            self.speed,
            self.rejected_fraction,
            self.entropy
        )
    }
}

/// A lower-level training run in progress.
pub struct LowTrainer {
    config: LowTrainConfig,
    ppo: Ppo,
    envs: Vec<LowLevelEnv>,
    curve: Vec<CurveRow>,
}

#[derive(Serialize, Deserialize)]
struct Checkpoint {
    format: String,
    version: u32,
    config: LowTrainConfig,
    ppo: String,
    envs: Vec<LowEnvState>,
    curve: Vec<CurveRow>,
}

const CHECKPOINT_FORMAT: &str = "chemoswim-low-checkpoint";

impl LowTrainer {
    /// Starts a run.
    pub fn new(config: LowTrainConfig) -> Result<Self> {
        config.ppo.validate()?;
        let envs = (0..config.ppo.num_envs)
            .map(|_| LowLevelEnv::new(config.env))
            .collect::<Result<Vec<_>>>()?;
        let ppo = Ppo::for_env(config.ppo.clone(), &envs[0])?;
        Ok(LowTrainer {
            config,
            ppo,
            envs,
            curve: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &LowTrainConfig {
        &self.config
    }

    /// Runs one PPO iteration (rollout of every environment, then the update).
    pub fn iterate(&mut self) -> CurveRow {
        let stats = self.ppo.iterate(&mut self.envs);
        let row = CurveRow::from_stats(&stats);
        self.curve.push(row);
        row
    }

    /// The learning curve so far.
    pub fn curve(&self) -> &[CurveRow] {
        &self.curve
    }

    /// Iterations completed.
    pub fn iteration(&self) -> u64 {
        self.ppo.iteration()
    }

    /// The deployable policy as JSON, with `meta` (provenance) attached.
    pub fn policy_json(&self, meta: serde_json::Value) -> Result<String> {
        Ok(self.ppo.policy_json(meta)?)
    }

    /// A checkpoint (PPO state, every environment, the curve) as JSON.
    pub fn checkpoint_json(&self) -> Result<String> {
        let c = Checkpoint {
            format: CHECKPOINT_FORMAT.into(),
            version: 1,
            config: self.config.clone(),
            ppo: self.ppo.checkpoint_json()?,
            envs: self.envs.iter().map(LowLevelEnv::save).collect(),
            curve: self.curve.clone(),
        };
        Ok(serde_json::to_string(&c)?)
    }

    /// Restores a run from [`LowTrainer::checkpoint_json`].
    pub fn from_checkpoint_json(text: &str) -> Result<Self> {
        let c: Checkpoint =
            serde_json::from_str(text).map_err(|e| Error::Parse(format!("checkpoint: {e}")))?;
        if c.format != CHECKPOINT_FORMAT || c.version != 1 {
            return Err(Error::Parse(format!(
                "checkpoint: expected format \"{CHECKPOINT_FORMAT}\" version 1, got \"{}\" version {}",
                c.format, c.version
            )));
        }
        let mut t = LowTrainer::new(c.config)?;
        t.ppo = Ppo::from_checkpoint_json(&c.ppo)?;
        if c.envs.len() != t.envs.len() {
            return Err(Error::Parse(
                "checkpoint: number of environments does not match num_envs".into(),
            ));
        }
        for (e, s) in t.envs.iter_mut().zip(&c.envs) {
            e.restore(s)?;
        }
        t.curve = c.curve;
        Ok(t)
    }
}
