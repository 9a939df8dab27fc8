//! Trainers: the lower level (primitive skills) and the higher level (chemotaxis).

pub mod low;

pub use low::{CurveRow, LowTrainConfig, LowTrainer};
