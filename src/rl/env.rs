//! The environment interface the learner trains on.
//!
//! The microrobot tasks are *continuing*: a swimmer is never reset, it keeps
//! swimming in one long trajectory. The trait therefore has no `reset` and no
//! `done`; the learner only ever observes, acts and reads a reward. Randomness
//! that the environment needs lives inside the environment (seeded by its
//! owner), so every environment is a self-contained, `Send` unit that a rayon
//! worker can step without touching shared state.

use serde::{Deserialize, Serialize};

/// Shape of the action an environment accepts.
///
/// Serialises as `{"continuous": n}` or `{"discrete": k}`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ActionSpace {
    /// `n` real actions, each in `[-1, 1]`.
    Continuous(usize),
    /// One choice among `k` options.
    Discrete(usize),
}

impl ActionSpace {
    /// Number of outputs of the actor network (`n` means, or `k` logits).
    pub fn actor_outputs(&self) -> usize {
        match *self {
            ActionSpace::Continuous(n) | ActionSpace::Discrete(n) => n,
        }
    }

    /// Length of the action slice passed to [`ContinuingEnv::step`] (`n`, or 1 for discrete).
    pub fn action_len(&self) -> usize {
        match *self {
            ActionSpace::Continuous(n) => n,
            ActionSpace::Discrete(_) => 1,
        }
    }
}

/// A never-ending environment (no resets, no terminal states).
pub trait ContinuingEnv: Send {
    /// Length of the observation vector.
    fn observation_size(&self) -> usize;
    /// The action space.
    fn action_space(&self) -> ActionSpace;
    /// Names of the per-step metrics this env reports (e.g. `["pressure_diff","rotation_rate","speed"]`).
    fn metric_names(&self) -> &'static [&'static str];
    /// Writes the current observation into `out` (`out.len() == observation_size()`).
    fn observe(&self, out: &mut [f64]);
    /// Continuous: action in `[-1,1]^n` (already clipped). Discrete: `action.len()==1`, `action[0]` = index as f64.
    /// Writes metric values into `metrics` (len == metric_names().len()), returns the reward.
    fn step(&mut self, action: &[f64], metrics: &mut [f64]) -> f64;
}
