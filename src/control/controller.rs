//! The higher-level controller (paper: "Higher-level RL"; docs/model.md section 5), the one owner of
//! the higher level's decision, used alike by the higher-level training environment (`env::high`),
//! the chemotaxis trials (`chemotaxis`) and the live simulation (`sim`): every `T` control steps it **senses** the concentrations at the
//! robot's nodes, draws a **coarse pick** of primitive, **adjusts** it by `a_adj in {-1, 0, +1}` in
//! the cyclic order of the primitives, and **holds** the adjusted primitive for `T` control steps.
//!
//! Coarse sets: chain `{F, LF, RF}` if the front tip senses more than the rear tip, else
//! `{LB, B, RB}`; ring: every polarity whose front half (start nodes `k .. k + N/2 - 1`) contains the
//! node of highest concentration. Observation of the adjustment policy: joint angles, log
//! concentrations at the nodes relative to their mean, and a one-hot of the coarse pick (the policy
//! must know what it adjusts).

use crate::math::Elementary;

use crate::control::PrimitiveLibrary;
use crate::dynamics::Swimmer;
use crate::error::{Error, Result};
use crate::field::Concentration;
use crate::rl::env::ActionSpace;
use crate::rl::policy::Policy;
use crate::rng::Rng;
use crate::robot::Topology;

/// Longest decision interval `T` accepted (control steps).
pub const MAX_INTERVAL: usize = 10_000;

/// The higher-level controller of one robot: sensing, coarse pick, adjustment (by an optional
/// learned policy) and the interval `T` for which the chosen primitive is held.
#[derive(Debug, Clone)]
pub struct HighController {
    library: PrimitiveLibrary,
    interval: usize,
    policy: Option<Box<Policy>>,
    /// Random source of the coarse pick (and, in [`HighController::act`], of the policy's samples).
    pub rng: Rng,
    /// The current coarse pick.
    pub pick: usize,
    nodes: Vec<[f64; 2]>,
    conc: Vec<f64>,
    action: Vec<f64>,
    obs: Vec<f64>,
    /// Control steps into the current interval ([`HighController::act`]).
    counter: usize,
    /// The primitive held in the current interval ([`HighController::act`]).
    current: usize,
}

impl HighController {
    /// The paper's decision interval `T` of a robot: 5 control steps (chain) or 20 (ring).
    pub fn default_interval(robot: Topology) -> usize {
        match robot {
            Topology::Flagellar => 5,
            Topology::Ameboid => 20,
        }
    }

    /// A controller over `library` for a robot of `nodes` nodes, deciding every `interval` control
    /// steps (1 ..= [`MAX_INTERVAL`]), its coarse pick drawn from a stream seeded by `seed`; no
    /// adjustment policy (the bare coarse selection) until [`HighController::set_policy`].
    pub fn new(
        library: PrimitiveLibrary,
        nodes: usize,
        interval: usize,
        seed: u64,
    ) -> Result<Self> {
        if interval == 0 || interval > MAX_INTERVAL {
            return Err(Error::invalid(format!(
                "interval must be in 1..={MAX_INTERVAL}"
            )));
        }
        let n = library.hinges();
        let obs = n + nodes + library.len();
        Ok(HighController {
            library,
            interval,
            policy: None,
            rng: Rng::new(seed),
            pick: 0,
            nodes: Vec::with_capacity(nodes),
            conc: vec![0.0; nodes],
            action: vec![0.0; n],
            obs: vec![0.0; obs],
            counter: 0,
            current: 0,
        })
    }

    /// Sets the adjustment policy (`None`: the bare coarse selection). `what` names the policy in
    /// the error when it does not fit this robot (observation size, `Discrete(3)` actions).
    pub fn set_policy(&mut self, policy: Option<Policy>, what: &str) -> Result<()> {
        if let Some(p) = &policy {
            if p.observation_size() != self.observation_size()
                || p.action_space() != ActionSpace::Discrete(3)
            {
                return Err(Error::invalid(format!(
                    "{what} is not a higher-level policy for this robot (it observes {} values with \
                     {:?}; this robot's controller gives {} and needs Discrete(3))",
                    p.observation_size(),
                    p.action_space(),
                    self.observation_size()
                )));
            }
        }
        self.policy = policy.map(Box::new);
        Ok(())
    }

    /// The primitive library.
    pub fn library(&self) -> &PrimitiveLibrary {
        &self.library
    }

    /// The decision interval `T` (control steps).
    pub fn interval(&self) -> usize {
        self.interval
    }

    /// Observation length: joint angles, node concentrations, one-hot pick.
    pub fn observation_size(&self) -> usize {
        self.obs.len()
    }

    /// Senses the concentrations at the nodes; returns the log of their mean.
    pub fn sense(&mut self, swimmer: &mut Swimmer, field: &Concentration) -> f64 {
        swimmer.node_positions(&mut self.nodes);
        let t = swimmer.state().time;
        for (c, x) in self.conc.iter_mut().zip(&self.nodes) {
            *c = field.at(*x, t);
        }
        let mean = self.conc.iter().sum::<f64>() / self.conc.len() as f64;
        mean.max(1e-300).dln()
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
        observe(&self.conc, self.pick, theta, out);
    }

    /// The adjustment action `a_adj + 1 in {0, 1, 2}` for the shape `theta` and the current pick:
    /// the policy's sample drawn with `rng` (sampled, as in training: the argmax alone can lock into
    /// turning on the spot), or 1 (no adjustment) without a policy.
    pub fn sample_adjustment(&mut self, theta: &[f64], rng: &mut Rng) -> f64 {
        sample(
            &mut self.policy,
            &self.conc,
            self.pick,
            theta,
            &mut self.obs,
            rng,
        )
    }

    /// The primitive that the adjustment action (`a_adj + 1`, rounded) selects from the current pick.
    pub fn adjusted(&self, action: f64) -> usize {
        let adj = action.round() as i64 - 1;
        let m = self.library.len() as i64;
        (((self.pick as i64 + adj) % m + m) % m) as usize
    }

    /// Holds primitive `k` for the interval: `T` control steps of `swimmer`.
    pub fn hold(&mut self, k: usize, swimmer: &mut Swimmer) -> Result<()> {
        for _ in 0..self.interval {
            self.library
                .act(k, &swimmer.state().theta, &mut self.action);
            swimmer.step(&self.action)?;
        }
        Ok(())
    }

    /// The action of one control step of a live scene, written to `action`: at the start of every
    /// interval the controller senses `field`, draws the coarse pick and adjusts it (the policy
    /// sampled with the controller's own stream); then it holds that primitive.
    pub fn act(&mut self, swimmer: &mut Swimmer, field: &Concentration, action: &mut [f64]) {
        if self.counter == 0 {
            self.sense(swimmer, field);
            self.coarse_pick();
            let a = sample(
                &mut self.policy,
                &self.conc,
                self.pick,
                &swimmer.state().theta,
                &mut self.obs,
                &mut self.rng,
            );
            self.current = self.adjusted(a);
        }
        self.counter = (self.counter + 1) % self.interval;
        self.library
            .act(self.current, &swimmer.state().theta, action);
    }
}

/// The observation of [`HighController::observe`] from its parts.
fn observe(conc: &[f64], pick: usize, theta: &[f64], out: &mut [f64]) {
    let n = theta.len();
    out[..n].copy_from_slice(theta);
    let m = conc.len();
    let mean_log = conc.iter().map(|c| c.max(1e-300).dln()).sum::<f64>() / m as f64;
    for (o, c) in out[n..n + m].iter_mut().zip(conc) {
        *o = c.max(1e-300).dln() - mean_log;
    }
    for (i, o) in out[n + m..].iter_mut().enumerate() {
        *o = if i == pick { 1.0 } else { 0.0 };
    }
}

/// The adjustment action of [`HighController::sample_adjustment`] from its parts.
fn sample(
    policy: &mut Option<Box<Policy>>,
    conc: &[f64],
    pick: usize,
    theta: &[f64],
    obs: &mut [f64],
    rng: &mut Rng,
) -> f64 {
    match policy {
        None => 1.0,
        Some(p) => {
            observe(conc, pick, theta, obs);
            let mut a = [0.0];
            p.act_stochastic(obs, rng, &mut a);
            a[0]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::pretrained;

    fn chain() -> HighController {
        let lib = pretrained::library(Topology::Flagellar, 9).unwrap();
        HighController::new(
            lib,
            11,
            HighController::default_interval(Topology::Flagellar),
            1,
        )
        .unwrap()
    }

    #[test]
    fn the_adjustment_shifts_the_pick_cyclically() {
        let mut c = chain();
        let m = c.library().len();
        c.pick = 0;
        assert_eq!(
            c.adjusted(0.0),
            m - 1,
            "-1 from the first wraps to the last"
        );
        assert_eq!(c.adjusted(1.0), 0);
        c.pick = m - 1;
        assert_eq!(c.adjusted(2.0), 0, "+1 from the last wraps to the first");
    }

    #[test]
    fn bad_intervals_and_policies_are_refused() {
        let lib = pretrained::library(Topology::Flagellar, 9).unwrap();
        for t in [0, MAX_INTERVAL + 1] {
            assert!(HighController::new(lib.clone(), 11, t, 1).is_err());
        }
        let mut c = chain();
        let low = pretrained::load("flagellar9-propel").unwrap();
        let e = c
            .set_policy(Some(low), "\"flagellar9-propel\"")
            .unwrap_err();
        assert!(
            e.to_string().contains("is not a higher-level policy"),
            "{e}"
        );
        let high = pretrained::load("flagellar9-static").unwrap();
        c.set_policy(Some(high), "\"flagellar9-static\"").unwrap();
    }

    #[test]
    fn without_a_policy_there_is_no_adjustment() {
        let mut c = chain();
        let mut rng = Rng::new(3);
        let before = rng.clone();
        assert_eq!(c.sample_adjustment(&[0.0; 9], &mut rng), 1.0);
        assert_eq!(rng, before, "the bare coarse selection draws nothing");
    }
}
