//! Small continuing tasks used to test that the learner learns.
//!
//! They follow the same rules as the microrobot environments (no resets, own
//! RNG inside the env, per-step metrics), so they double as examples of how to
//! implement [`ContinuingEnv`].

use serde::{Deserialize, Serialize};

use crate::rl::env::{ActionSpace, ContinuingEnv};
use crate::rng::Rng;

/// 2-D point mass in the box `[-1,1]²` that must reach a target and stay within
/// `radius` of it for `hold_steps` steps; then the target jumps to a new random
/// place. Never reset.
///
/// Observation: `[target − position (2), velocity (2)]`. Action: desired
/// velocity in `[-1,1]²` (first-order lag `v ← 0.8 v + 0.2 a`, `x ← x + 0.1 v`).
/// Reward: `−distance` to the target, plus `capture_bonus` on the step the target is captured. Metrics: `distance`, `speed`, `captures`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointTarget {
    /// Position.
    pub pos: [f64; 2],
    /// Velocity.
    pub vel: [f64; 2],
    /// Target position.
    pub target: [f64; 2],
    /// Consecutive steps spent within `radius`.
    pub held: u32,
    /// Steps to hold before the target moves.
    pub hold_steps: u32,
    /// Capture radius.
    pub radius: f64,
    /// Reward for completing a hold (without it, the agent learns to hover just
    /// outside the radius so that the target never moves away).
    pub capture_bonus: f64,
    /// The env's own randomness.
    pub rng: Rng,
}

impl PointTarget {
    /// New env with its own seed.
    pub fn new(seed: u64) -> Self {
        let mut rng = Rng::new(seed);
        let mut p = PointTarget {
            pos: [0.0; 2],
            vel: [0.0; 2],
            target: [0.0; 2],
            held: 0,
            hold_steps: 10,
            radius: 0.1,
            capture_bonus: 5.0,
            rng: Rng::new(0),
        };
        p.pos = [rng.uniform() * 1.6 - 0.8, rng.uniform() * 1.6 - 0.8];
        p.target = [rng.uniform() * 1.6 - 0.8, rng.uniform() * 1.6 - 0.8];
        p.rng = rng;
        p
    }

    fn distance(&self) -> f64 {
        let dx = self.target[0] - self.pos[0];
        let dy = self.target[1] - self.pos[1];
        (dx * dx + dy * dy).sqrt()
    }
}

impl ContinuingEnv for PointTarget {
    fn observation_size(&self) -> usize {
        4
    }
    fn action_space(&self) -> ActionSpace {
        ActionSpace::Continuous(2)
    }
    fn metric_names(&self) -> &'static [&'static str] {
        &["distance", "speed", "captures"]
    }
    fn observe(&self, out: &mut [f64]) {
        out[0] = self.target[0] - self.pos[0];
        out[1] = self.target[1] - self.pos[1];
        out[2] = self.vel[0];
        out[3] = self.vel[1];
    }
    fn step(&mut self, action: &[f64], metrics: &mut [f64]) -> f64 {
        for ((v, p), &a) in self.vel.iter_mut().zip(self.pos.iter_mut()).zip(action) {
            *v = 0.8 * *v + 0.2 * a;
            *p += 0.1 * *v;
            if p.abs() > 1.0 {
                *p = p.clamp(-1.0, 1.0);
                *v = 0.0;
            }
        }
        let d = self.distance();
        let mut captured = 0.0;
        let mut reward = -d;
        if d < self.radius {
            self.held += 1;
            if self.held >= self.hold_steps {
                self.held = 0;
                captured = 1.0;
                reward += self.capture_bonus;
                self.target = [
                    self.rng.uniform() * 1.6 - 0.8,
                    self.rng.uniform() * 1.6 - 0.8,
                ];
            }
        } else {
            self.held = 0;
        }
        metrics[0] = d;
        metrics[1] = (self.vel[0] * self.vel[0] + self.vel[1] * self.vel[1]).sqrt();
        metrics[2] = captured;
        reward
    }
}

/// Two-armed contextual bandit as a continuing task: the observation is a cue
/// `s = ±1` (plus a constant distractor feature); arm 1 pays 1 when `s > 0`,
/// arm 0 pays 1 when `s < 0`. A new cue is drawn every step. Metric: `correct`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignBandit {
    /// Current cue.
    pub cue: f64,
    /// The env's own randomness.
    pub rng: Rng,
}

impl SignBandit {
    /// New env with its own seed.
    pub fn new(seed: u64) -> Self {
        let mut rng = Rng::new(seed);
        let cue = if rng.below(2) == 0 { -1.0 } else { 1.0 };
        SignBandit { cue, rng }
    }
}

impl ContinuingEnv for SignBandit {
    fn observation_size(&self) -> usize {
        2
    }
    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete(2)
    }
    fn metric_names(&self) -> &'static [&'static str] {
        &["correct"]
    }
    fn observe(&self, out: &mut [f64]) {
        out[0] = self.cue;
        out[1] = 0.5;
    }
    fn step(&mut self, action: &[f64], metrics: &mut [f64]) -> f64 {
        let want = if self.cue > 0.0 { 1 } else { 0 };
        let r = if action[0] as usize == want { 1.0 } else { 0.0 };
        metrics[0] = r;
        self.cue = if self.rng.below(2) == 0 { -1.0 } else { 1.0 };
        r
    }
}
