//! Fields the robot lives in: chemical concentration and background flow.

pub mod concentration;
pub mod flow;
pub mod grid;

pub use concentration::{Concentration, PointSource, SourcePath};
pub use flow::BackgroundFlow;
