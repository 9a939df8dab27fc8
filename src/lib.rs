//! # chemoswim
//!
//! Articulated microrobots swimming in viscous (Stokes) flow, and the two-level reinforcement learning
//! that teaches them chemotaxis (after "Chemotactic navigation of articulated microrobots by
//! hierarchical reinforcement learning"). One crate builds the native library and CLI and the
//! WebAssembly SDK from the same code.
//!
//! Layers, bottom up: [`stokes`] (regularized Stokeslets, NEAREST discretisation, rigid-motion solve),
//! [`robot`] (flagellar chain and ameboid ring kinematics, actuation, admissibility), [`dynamics`]
//! (control steps and time integration), [`field`] (concentration, background flow), [`gait`]
//! (prescribed strokes) and [`probe`] (the instantaneous-solve interface).
#![warn(missing_docs)]

pub mod bench;
pub mod chemotaxis;
pub mod dynamics;
pub mod env;
pub mod error;
pub mod field;
pub mod gait;
#[doc(hidden)]
pub mod golden;
pub mod json;
pub mod linalg;
pub mod math;
pub mod plot;
pub mod policy;
pub mod probe;
#[cfg(all(feature = "python", not(target_arch = "wasm32")))]
mod python;
pub mod quadrature;
pub mod repro;
pub mod rl;
pub mod rng;
pub mod robot;
pub mod scenario;
pub mod scenes;
pub mod sim;
pub mod simd;
pub mod simulate;
pub mod stokes;
pub mod train;
#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use dynamics::{AtBound, Integrator, Swimmer, SwimmerConfig, SwimmerState};
pub use error::{Error, Result};
pub use robot::{AngleBox, RingBox, Robot, Topology};
