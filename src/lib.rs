//! # chemoswim
//!
//! Articulated microrobots swimming in viscous (Stokes) flow, and the two-level reinforcement learning
//! that teaches them chemotaxis (after "Chemotactic navigation of articulated microrobots by
//! hierarchical reinforcement learning"). One crate builds the native library and CLI and the
//! WebAssembly SDK from the same code.
//!
//! Layers, bottom up (no module reaches upward; `tests/layers.rs` fails on a cycle): the numerics
//! (`math`, `simd`, `linalg`, `quadrature`, crate-private), [`stokes`] (regularized Stokeslets,
//! point layouts, walls, the rigid-motion solve), [`robot`] (flagellar chain and ameboid ring
//! kinematics, admissibility), [`field`] (concentration, background flow), [`dynamics`] (control steps
//! and time integration), [`gait`] (prescribed strokes and running them), [`scenario`] (the paper's
//! scenarios and the Fig. 6 constriction), [`rl`] (compact PPO), [`env`](mod@env) (the two levels'
//! environments), [`control`] (primitives, pretrained policies, the higher-level controller),
//! [`train`], [`eval`] (chemotaxis trials), [`sim`] and [`scenes`] (the live simulation and its presets),
//! [`probe`] (the instantaneous-solve interface); the front ends' shared drivers [`repro`] and
//! `bench` (the CLI and the Python package both run them) and [`plot`] (their SVG figures).
//!
//! The names most programs need are re-exported here: a swimmer ([`Swimmer`], [`SwimmerConfig`],
//! [`Robot`]), a prescribed gait ([`Gait`], [`run_gait`]), the solver's settings ([`Discretization`],
//! [`PointLayout`], [`Walls`]), a scenario and its trials ([`Scenario`], [`TrialConfig`],
//! [`run_trials`]), training ([`LowTrainer`], [`HighTrainer`], [`Policy`]), the live simulation
//! ([`Simulation`], [`SceneConfig`]) and the probe ([`probe_json`]).
#![warn(missing_docs)]

pub mod bench;
pub mod control;
pub mod dynamics;
pub mod env;
pub(crate) mod error;
pub mod eval;
pub mod field;
pub mod gait;
pub mod json;
pub(crate) mod linalg;
pub(crate) mod math;
pub mod plot;
pub mod probe;
#[cfg(all(feature = "python", not(target_arch = "wasm32")))]
mod python;
pub(crate) mod quadrature;
pub mod renamed;
pub mod repro;
pub mod rl;
pub mod rng;
pub mod robot;
pub mod scenario;
pub mod scenes;
pub mod sim;
pub(crate) mod simd;
pub mod stokes;
pub mod train;
#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use dynamics::{AtBound, Integrator, Swimmer, SwimmerConfig, SwimmerState};
pub use error::{Error, Result};
pub use eval::{run_trials, TrialConfig, TrialResult};
pub use field::{BackgroundFlow, Concentration, PointSource};
pub use gait::{run_gait, Gait};
pub use probe::{probe_json, ProbeOutput};
pub use rl::{Policy, PpoConfig};
pub use robot::{AngleBox, RingBox, Robot, Topology};
pub use scenario::{Constriction, Scenario};
pub use sim::{SceneConfig, Simulation};
pub use stokes::{ChannelGeometry, Discretization, PointLayout, Walls};
pub use train::{HighTrainConfig, HighTrainer, LowTrainConfig, LowTrainer};
