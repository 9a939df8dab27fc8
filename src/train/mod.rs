//! Trainers: the lower level (primitive skills) and the higher level (chemotaxis), both a generic
//! [`Trainer`] over a [`TrainableEnv`].

pub mod browser;
pub mod high;
pub mod low;
pub mod short;
pub mod trainer;

pub use browser::{browser_high_config, browser_low_config, browser_low_env, Budget};
pub use high::{high_config, HighTrainConfig, HighTrainer};
pub use low::{low_config, LowTrainConfig, LowTrainer};
pub use short::{high_config_from_json, low_config_from_json};
pub use trainer::{CurveRow, TrainConfig, TrainableEnv, Trainer, CHECKPOINT_VERSION};
