//! Reinforcement-learning environments over the physics (the physics never knows about RL).

pub mod high;
pub mod low;

pub use low::{LowEnvConfig, LowLevelEnv, Skill};
