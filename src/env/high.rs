//! The higher level: chemotaxis by sequencing primitives (paper: "Higher-level RL"; model.md section 5).
//!
//! Every `T` control steps the environment forms the coarse set of primitives from the concentrations
//! at the robot's nodes (chain: `{F, LF, RF}` if the front tip senses more than the rear tip, else
//! `{LB, B, RB}`; ring: every polarity whose front half contains the node of highest concentration),
//! picks one at random, and the discrete PPO policy shifts it by `a_adj in {-1, 0, +1}` in the cyclic
//! order of the primitives; the shifted primitive then runs for `T` control steps.
//!
//! Observation (local scalars only, never positions or headings): the joint angles, the log
//! concentrations at the nodes relative to their mean, and a one-hot of the coarse pick (the policy
//! must know what it adjusts). Reward: `scale * (ln C_after - ln C_before)` of the node-averaged
//! concentration over the interval: proportional to its relative change, which keeps the reward's
//! size independent of the source strength and comparable far from and near the source.
//!
//! Reset-free: the robot is never moved by the environment. When it reaches the target the
//! environment relocates the sources (as an experimenter would) at the training distance in a random
//! direction, keeping the scene's geometry (disturbance at a right angle, same distance).

use crate::dynamics::{Swimmer, SwimmerConfig};
use crate::error::{Error, Result};
use crate::field::{BackgroundFlow, Concentration, PointSource};
use crate::policy::PrimitiveLibrary;
use crate::rl::env::{ActionSpace, ContinuingEnv};
use crate::rng::Rng;
use crate::robot::{Robot, Topology};
use serde::{Deserialize, Serialize};

/// Settings of the higher-level environment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HighEnvConfig {
    /// Robot topology.
    pub robot: Topology,
    /// Hinges.
    pub hinges: usize,
    /// Control steps per higher-level decision `T` (chain 5, ring 20).
    pub interval: usize,
    /// Distance at which a relocated target is placed.
    pub source_distance: f64,
    /// Strength of a disturbing source placed at a right angle (0: none).
    pub disturbance: f64,
    /// Background flow during training.
    pub flow: BackgroundFlow,
    /// The target counts as reached within this distance of the centroid.
    pub success_radius: f64,
    /// Reward scale.
    pub reward_scale: f64,
}

impl HighEnvConfig {
    /// Defaults: `T = 5` (chain) or 20 (ring), sources at distance 4, success radius 0.25, no
    /// disturbance, quiescent fluid.
    pub fn new(robot: Topology, hinges: usize) -> Self {
        HighEnvConfig {
            robot,
            hinges,
            interval: if robot == Topology::Flagellar { 5 } else { 20 },
            source_distance: 4.0,
            disturbance: 0.0,
            flow: BackgroundFlow::None,
            success_radius: 0.25,
            reward_scale: 100.0,
        }
    }
}

/// Number of metrics reported per higher-level step.
pub const HIGH_METRICS: [&str; 3] = ["distance_to_target", "reached", "log_concentration"];

/// The higher-level environment over a live swimmer.
#[derive(Debug, Clone)]
pub struct HighLevelEnv {
    config: HighEnvConfig,
    swimmer: Swimmer,
    library: PrimitiveLibrary,
    concentration: Concentration,
    rng: Rng,
    pick: usize,
    nodes: Vec<[f64; 2]>,
    conc: Vec<f64>,
    action: Vec<f64>,
    reached: u64,
}

impl HighLevelEnv {
    /// A new environment: robot at the origin, target at `source_distance` in a random direction.
    pub fn new(config: HighEnvConfig, library: PrimitiveLibrary, seed: u64) -> Result<Self> {
        if library.topology() != config.robot || library.hinges() != config.hinges {
            return Err(Error::invalid("the primitive library is for another robot"));
        }
        if config.interval == 0 || config.interval > 10_000 {
            return Err(Error::invalid("interval must be in 1..=10000"));
        }
        let robot = Robot::new(
            config.robot,
            config.hinges,
            crate::robot::AngleBox::Symmetric,
        )?;
        let mut sc = SwimmerConfig::new(robot);
        sc.flow = config.flow;
        let swimmer = Swimmer::new(sc)?;
        let n = config.hinges;
        let mut env = HighLevelEnv {
            nodes: Vec::new(),
            conc: vec![0.0; robot.nodes()],
            action: vec![0.0; n],
            rng: Rng::new(seed),
            pick: 0,
            reached: 0,
            concentration: Concentration::default(),
            swimmer,
            library,
            config,
        };
        env.relocate_sources();
        env.sense();
        env.pick = env.coarse_pick();
        Ok(env)
    }

    /// Replaces the sources (evaluation: the scenes of the paper).
    pub fn set_sources(&mut self, sources: Vec<PointSource>) -> Result<()> {
        let c = Concentration { sources };
        c.validate()?;
        self.concentration = c;
        self.sense();
        self.pick = self.coarse_pick();
        Ok(())
    }

    /// The swimmer.
    pub fn swimmer(&self) -> &Swimmer {
        &self.swimmer
    }

    /// Mutable swimmer (evaluation places the robot before a trial).
    pub fn swimmer_mut(&mut self) -> &mut Swimmer {
        &mut self.swimmer
    }

    /// The concentration field.
    pub fn concentration(&self) -> &Concentration {
        &self.concentration
    }

    /// Times the target was reached.
    pub fn reached(&self) -> u64 {
        self.reached
    }

    fn relocate_sources(&mut self) {
        let (c, _) = self.swimmer.centroid_and_heading();
        let a = 2.0 * std::f64::consts::PI * self.rng.uniform();
        let d = self.config.source_distance;
        let mut sources = vec![PointSource::fixed(
            [c[0] + d * a.cos(), c[1] + d * a.sin()],
            1.0,
        )];
        if self.config.disturbance > 0.0 {
            let b = a + if self.rng.uniform() < 0.5 { 0.5 } else { -0.5 } * std::f64::consts::PI;
            sources.push(PointSource::fixed(
                [c[0] + d * b.cos(), c[1] + d * b.sin()],
                self.config.disturbance,
            ));
        }
        self.concentration = Concentration { sources };
    }

    /// Concentrations at the nodes now; returns the log of their mean.
    fn sense(&mut self) -> f64 {
        self.swimmer.node_positions(&mut self.nodes);
        let t = self.swimmer.state().time;
        for (c, x) in self.conc.iter_mut().zip(&self.nodes) {
            *c = self.concentration.at(*x, t);
        }
        let mean = self.conc.iter().sum::<f64>() / self.conc.len() as f64;
        mean.max(1e-300).ln()
    }

    /// The coarse set's random pick, from the last sensed concentrations.
    fn coarse_pick(&mut self) -> usize {
        match self.config.robot {
            Topology::Flagellar => {
                let front = self.conc[self.conc.len() - 1] > self.conc[0];
                let set: [usize; 3] = if front { [0, 1, 5] } else { [2, 3, 4] };
                set[self.rng.below(3)]
            }
            Topology::Ameboid => {
                let n = self.conc.len();
                let best = (0..n).fold(0, |b, i| if self.conc[i] > self.conc[b] { i } else { b });
                // polarity k's front half holds the start nodes k .. k + n/2 - 1
                let half = n / 2;
                let j = self.rng.below(half);
                (best + n - j) % n
            }
        }
    }

    /// Distance from the centroid to the target.
    pub fn distance_to_target(&mut self) -> f64 {
        let (c, _) = self.swimmer.centroid_and_heading();
        let p = self.concentration.sources[0].position_at(self.swimmer.state().time);
        ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)).sqrt()
    }

    /// Runs primitive `k` for the interval (public for evaluation with a fixed higher-level policy).
    pub fn run_primitive(&mut self, k: usize) -> Result<()> {
        for _ in 0..self.config.interval {
            self.library
                .act(k, &self.swimmer.state().theta, &mut self.action);
            self.swimmer.step(&self.action)?;
        }
        Ok(())
    }

    /// The primitive the adjustment `adj in {-1, 0, 1}` selects from the current pick.
    pub fn refined(&self, adj: i64) -> usize {
        let m = self.library.len() as i64;
        (((self.pick as i64 + adj) % m + m) % m) as usize
    }
}

impl ContinuingEnv for HighLevelEnv {
    fn observation_size(&self) -> usize {
        self.config.hinges + self.conc.len() + self.library.len()
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete(3)
    }

    fn metric_names(&self) -> &'static [&'static str] {
        &HIGH_METRICS
    }

    fn observe(&self, out: &mut [f64]) {
        let n = self.config.hinges;
        out[..n].copy_from_slice(&self.swimmer.state().theta);
        let m = self.conc.len();
        let mean_log = self.conc.iter().map(|c| c.max(1e-300).ln()).sum::<f64>() / m as f64;
        for (o, c) in out[n..n + m].iter_mut().zip(&self.conc) {
            *o = c.max(1e-300).ln() - mean_log;
        }
        for (i, o) in out[n + m..].iter_mut().enumerate() {
            *o = if i == self.pick { 1.0 } else { 0.0 };
        }
    }

    fn step(&mut self, action: &[f64], metrics: &mut [f64]) -> f64 {
        let before = self.sense();
        let k = self.refined(action[0].round() as i64 - 1);
        let ok = self.run_primitive(k).is_ok();
        let after = self.sense();
        let reward = if ok {
            self.config.reward_scale * (after - before)
        } else {
            0.0
        };
        let d = self.distance_to_target();
        let reached = d < self.config.success_radius;
        if reached {
            self.reached += 1;
            self.relocate_sources();
            self.sense();
        }
        self.pick = self.coarse_pick();
        metrics[0] = d;
        metrics[1] = reached as u8 as f64;
        metrics[2] = after;
        reward
    }
}
