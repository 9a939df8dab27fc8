//! The higher level's sensing and decision logic, shared by the training environment and the live
//! simulation: coarse set from the concentrations at the nodes, random pick, cyclic adjustment, and
//! the observation of local scalars.
//!
//! Coarse sets (paper, "Higher-level RL"): chain `{F, LF, RF}` if the front tip senses more than the
//! rear tip, else `{LB, B, RB}`; ring: every polarity whose front half (start nodes `k .. k + N/2 - 1`)
//! contains the node of highest concentration. Observation: joint angles, log concentrations at the
//! nodes relative to their mean, and a one-hot of the coarse pick (the policy must know what it adjusts).

use crate::dynamics::Swimmer;
use crate::field::Concentration;
use crate::policy::PrimitiveLibrary;
use crate::rng::Rng;
use crate::robot::Topology;

/// Sensing and primitive selection for one robot.
#[derive(Debug, Clone)]
pub struct Navigator {
    library: PrimitiveLibrary,
    /// Random source of the coarse pick.
    pub rng: Rng,
    /// The current coarse pick.
    pub pick: usize,
    nodes: Vec<[f64; 2]>,
    conc: Vec<f64>,
    action: Vec<f64>,
}

impl Navigator {
    /// A navigator over `library`; `nodes` is the robot's node count.
    pub fn new(library: PrimitiveLibrary, nodes: usize, seed: u64) -> Self {
        let n = library.hinges();
        Navigator {
            library,
            rng: Rng::new(seed),
            pick: 0,
            nodes: Vec::with_capacity(nodes),
            conc: vec![0.0; nodes],
            action: vec![0.0; n],
        }
    }

    /// The primitive library.
    pub fn library(&self) -> &PrimitiveLibrary {
        &self.library
    }

    /// Observation length: joint angles, node concentrations, one-hot pick.
    pub fn observation_size(&self) -> usize {
        self.library.hinges() + self.conc.len() + self.library.len()
    }

    /// Senses the concentrations at the nodes; returns the log of their mean.
    pub fn sense(&mut self, swimmer: &mut Swimmer, field: &Concentration) -> f64 {
        swimmer.node_positions(&mut self.nodes);
        let t = swimmer.state().time;
        for (c, x) in self.conc.iter_mut().zip(&self.nodes) {
            *c = field.at(*x, t);
        }
        let mean = self.conc.iter().sum::<f64>() / self.conc.len() as f64;
        mean.max(1e-300).ln()
    }

    /// Draws the coarse pick from the last sensed concentrations.
    pub fn coarse_pick(&mut self) {
        self.pick = match self.library.topology() {
            Topology::Flagellar => {
                let front = self.conc[self.conc.len() - 1] > self.conc[0];
                let set: [usize; 3] = if front { [0, 1, 5] } else { [2, 3, 4] };
                set[self.rng.below(3)]
            }
            Topology::Ameboid => {
                let n = self.conc.len();
                let best = (0..n).fold(0, |b, i| if self.conc[i] > self.conc[b] { i } else { b });
                (best + n - self.rng.below(n / 2)) % n
            }
        };
    }

    /// The observation for the current shape and last sensing.
    pub fn observe(&self, theta: &[f64], out: &mut [f64]) {
        let n = theta.len();
        out[..n].copy_from_slice(theta);
        let m = self.conc.len();
        let mean_log = self.conc.iter().map(|c| c.max(1e-300).ln()).sum::<f64>() / m as f64;
        for (o, c) in out[n..n + m].iter_mut().zip(&self.conc) {
            *o = c.max(1e-300).ln() - mean_log;
        }
        for (i, o) in out[n + m..].iter_mut().enumerate() {
            *o = if i == self.pick { 1.0 } else { 0.0 };
        }
    }

    /// The primitive that the adjustment `adj in {-1, 0, 1}` selects from the current pick.
    pub fn refined(&self, adj: i64) -> usize {
        let m = self.library.len() as i64;
        (((self.pick as i64 + adj) % m + m) % m) as usize
    }

    /// The action of primitive `k` at joint angles `theta`.
    pub fn library_act(&mut self, k: usize, theta: &[f64], action: &mut [f64]) {
        self.library.act(k, theta, action);
    }

    /// One control step of primitive `k`.
    pub fn step_primitive(&mut self, k: usize, swimmer: &mut Swimmer) -> crate::error::Result<()> {
        self.library
            .act(k, &swimmer.state().theta, &mut self.action);
        swimmer.step(&self.action)?;
        Ok(())
    }
}
