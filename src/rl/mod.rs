//! Reinforcement learning for `chemoswim`: PPO on continuing (reset-free) tasks.
//!
//! Everything is hand-written (no ML framework) so that the same code trains
//! natively and inside a browser Web Worker (`wasm32-unknown-unknown`), and is
//! bit-for-bit reproducible from a seed on both: random numbers come from
//! [`crate::rng::Rng`], transcendental functions from `crate::math`, and rollouts
//! use one forked RNG per environment so that rayon-parallel (native) and
//! sequential (wasm) collection produce identical data.
//!
//! Layout: [`env`](mod@env) (the environment trait), `mlp` (networks), `adam`,
//! `dist` (Gaussian/categorical), `gae` (continuing GAE + reward centring),
//! `normalize` (observation normaliser), [`ppo`] (the learner), [`policy`]
//! (deployable actor), [`weights`] (JSON policy files and checkpoints), `toy`
//! (small test tasks, test builds only). The numerics (mlp, adam, dist, gae, normalize) are
//! crate-private.

pub(crate) mod adam;
pub(crate) mod dist;
pub mod env;
pub mod error;
pub(crate) mod gae;
pub(crate) mod mlp;
pub(crate) mod normalize;
pub mod policy;
pub mod ppo;
#[cfg(test)]
mod toy;
pub mod weights;

pub use env::{ActionSpace, ContinuingEnv};
pub use error::RlError;
pub use policy::Policy;
pub use ppo::{IterationStats, MetricMean, Ppo, PpoConfig};
