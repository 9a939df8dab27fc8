//! Trainers: the lower level (primitive skills) and the higher level (chemotaxis), both a generic
//! [`Trainer`] over a [`TrainableEnv`].

pub mod high;
pub mod low;
pub mod trainer;

pub use high::{high_config, HighTrainConfig, HighTrainer};
pub use low::{low_config, LowTrainConfig, LowTrainer};
pub use trainer::{CurveRow, TrainConfig, TrainableEnv, Trainer};
