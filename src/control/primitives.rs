//! Symmetry-derived primitive policies (paper: "Symmetry-encoded policies"; docs/model.md section 5).
//!
//! Flagellar: two learned policies give six primitives in the cyclic order F, LF, LB, B, RB, RF.
//! The mirror `M: theta -> -theta` (observation and action) swaps left and right; reversing the hinge
//! order `R` (observation and action) maps a policy onto the same motion seen from the other end and
//! mirrored, i.e. swaps fore and aft *and* left and right turning sense, which is exactly what turns a
//! left-forward turn into a left-backward one:
//! `F = P`, `LF = Q`, `LB = R Q R`, `B = R P R`, `RB = R M Q M R`, `RF = M Q M`.
//! Ameboid: one learned policy `P` (polarity 1) gives `N` primitives by cyclic permutation of the
//! joint angles: primitive `k` sees `(theta_k, .., theta_N, theta_1, .., theta_{k-1})`.

use crate::dynamics::AtBound;
use crate::error::{Error, Result};
use crate::rl::env::ActionSpace;
use crate::rl::policy::Policy;
use crate::robot::{AngleBox, RingBox, Topology};
use serde::{Deserialize, Serialize};

/// The six flagellar primitives in the paper's cyclic order (1..6).
pub const FLAGELLAR_PRIMITIVES: [&str; 6] = ["F", "LF", "LB", "B", "RB", "RF"];

/// How a primitive is derived from a learned policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Transform {
    /// Negate observation and action.
    pub mirror: bool,
    /// Reverse the hinge order of observation and action.
    pub reverse: bool,
    /// Cyclic shift (ring): observation index `j` reads hinge `(j + shift) mod N`.
    pub shift: usize,
}

impl Transform {
    fn index(&self, j: usize, n: usize) -> usize {
        let j = if self.reverse { n - 1 - j } else { j };
        (j + self.shift) % n
    }
}

/// A primitive: a learned policy seen through a symmetry transform.
#[derive(Debug, Clone)]
pub struct Primitive {
    /// Name (`"F"`, `"LF"`, ... or `"P3"` for ring polarity 3).
    pub name: String,
    /// Index of the learned policy in the library.
    pub policy: usize,
    /// The transform.
    pub transform: Transform,
    /// The admissible box this primitive was learned in (after the transform).
    pub angle_box: AngleBox,
    /// The chain's box scale its policy was learned with ([`policy_box_scale`]; the ring: 1).
    pub box_scale: f64,
}

/// The primitive library of one robot.
#[derive(Debug, Clone)]
pub struct PrimitiveLibrary {
    topology: Topology,
    hinges: usize,
    policies: Vec<Policy>,
    primitives: Vec<Primitive>,
    at_bound: AtBound,
    /// The box the policies were trained in, which sets what they observe ([`crate::robot::observe`]).
    trained_box: AngleBox,
    obs: Vec<f64>,
    act: Vec<f64>,
}

fn check(p: &Policy, n: usize, what: &str) -> Result<()> {
    if p.observation_size() != n || p.action_space() != ActionSpace::Continuous(n) {
        return Err(Error::invalid(format!(
            "{what} policy has observation size {} and action space {:?}, expected {n} and continuous({n})",
            p.observation_size(),
            p.action_space()
        )));
    }
    Ok(())
}

/// What a lower-level policy's steps do at the box limit: the `at_bound` its training recorded in
/// `meta` (missing: [`AtBound::Reject`]).
pub fn policy_at_bound(p: &Policy) -> Result<AtBound> {
    match p.meta().get("at_bound") {
        None => Ok(AtBound::Reject),
        Some(serde_json::Value::String(s)) => s
            .parse()
            .map_err(|e: Error| e.context("policy meta \"at_bound\"")),
        Some(v) => Err(Error::invalid(format!(
            "policy meta \"at_bound\" is {v}, expected \"reject\" or \"hold\""
        ))),
    }
}

/// The ring box a lower-level policy was trained in: the `ring_box` its training recorded in
/// `meta`. Missing: [`RingBox::Link`], the box of every policy written before ring policies
/// recorded their box (when the link box was the default; the chain's policies never record one).
pub fn policy_ring_box(p: &Policy) -> Result<RingBox> {
    match p.meta().get("ring_box") {
        None => Ok(RingBox::Link),
        Some(serde_json::Value::String(s)) => {
            RingBox::parse(s).map_err(|e| e.context("policy meta \"ring_box\""))
        }
        Some(v) => Err(Error::invalid(format!(
            "policy meta \"ring_box\" is {v}, expected \"link\" or \"hinge\""
        ))),
    }
}

/// The chain's box scale a lower-level policy was trained with: the `box_scale` its training
/// recorded in `meta` (missing: 1, the shipped robot; [`crate::robot::Robot::with_box_scale`]).
pub fn policy_box_scale(p: &Policy) -> Result<f64> {
    match p.meta().get("box_scale") {
        None => Ok(1.0),
        Some(v) => v
            .as_f64()
            .ok_or_else(|| Error::invalid(format!("box_scale is {v}, not a number")))
            .and_then(crate::robot::check_box_scale)
            .map_err(|e| e.context("policy meta")),
    }
}

/// [`policy_at_bound`] of a library's policies, which must agree.
fn at_bound_of(policies: &[&Policy]) -> Result<AtBound> {
    let mut found: Option<AtBound> = None;
    for p in policies {
        let b = policy_at_bound(p)?;
        if found.is_some_and(|f| f != b) {
            return Err(Error::invalid(
                "the policies of a primitive library were trained with different at_bound (reject and hold)",
            ));
        }
        found = Some(b);
    }
    Ok(found.unwrap_or_default())
}

impl PrimitiveLibrary {
    /// The six flagellar primitives from the propulsion policy `propel` and the (left-forward)
    /// reorientation policy `reorient`.
    pub fn flagellar(propel: Policy, reorient: Policy) -> Result<Self> {
        let n = propel.observation_size();
        check(&propel, n, "propulsion")?;
        check(&reorient, n, "reorientation")?;
        let at_bound = at_bound_of(&[&propel, &reorient])?;
        for p in [&propel, &reorient] {
            if policy_ring_box(p)? != RingBox::Link {
                return Err(Error::invalid(
                    "a policy trained with the ring's hinge box is not a flagellar policy",
                ));
            }
        }
        let scales = [policy_box_scale(&propel)?, policy_box_scale(&reorient)?];
        let t = |mirror, reverse| Transform {
            mirror,
            reverse,
            shift: 0,
        };
        let specs = [
            ("F", 0, t(false, false), AngleBox::Symmetric),
            ("LF", 1, t(false, false), AngleBox::Reorientation),
            ("LB", 1, t(false, true), AngleBox::Reorientation),
            ("B", 0, t(false, true), AngleBox::Symmetric),
            ("RB", 1, t(true, true), AngleBox::ReorientationMirrored),
            ("RF", 1, t(true, false), AngleBox::ReorientationMirrored),
        ];
        let primitives = specs
            .iter()
            .map(|&(name, policy, transform, angle_box)| Primitive {
                name: name.into(),
                policy,
                transform,
                angle_box,
                box_scale: scales[policy],
            })
            .collect();
        Ok(PrimitiveLibrary {
            topology: Topology::Flagellar,
            hinges: n,
            policies: vec![propel, reorient],
            primitives,
            at_bound,
            trained_box: AngleBox::Symmetric,
            obs: vec![0.0; n],
            act: vec![0.0; n],
        })
    }

    /// The `N` ameboid primitives from the propulsion policy of polarity 1.
    pub fn ameboid(propel: Policy) -> Result<Self> {
        let n = propel.observation_size();
        check(&propel, n, "propulsion")?;
        let at_bound = at_bound_of(&[&propel])?;
        let trained_box = policy_ring_box(&propel)?.angle_box();
        if policy_box_scale(&propel)? != 1.0 {
            return Err(Error::invalid(
                "a policy trained with the chain's box_scale is not an ameboid policy",
            ));
        }
        let primitives = (0..n)
            .map(|k| Primitive {
                name: format!("P{}", k + 1),
                policy: 0,
                transform: Transform {
                    mirror: false,
                    reverse: false,
                    shift: k,
                },
                angle_box: trained_box,
                box_scale: 1.0,
            })
            .collect();
        Ok(PrimitiveLibrary {
            topology: Topology::Ameboid,
            hinges: n,
            policies: vec![propel],
            primitives,
            at_bound,
            trained_box,
            obs: vec![0.0; n],
            act: vec![0.0; n],
        })
    }

    /// Robot topology.
    pub fn topology(&self) -> Topology {
        self.topology
    }

    /// Hinges.
    pub fn hinges(&self) -> usize {
        self.hinges
    }

    /// What a step of these primitives does at the box limit (as their policies were trained); a
    /// swimmer that runs them is configured with it.
    pub fn at_bound(&self) -> AtBound {
        self.at_bound
    }

    /// The chain's box scale a robot switching among its primitives runs in (the higher level's):
    /// the largest its policies were trained with (1 for the shipped ones and the ring). A policy
    /// trained in a smaller box runs as trained inside a larger one (its strokes lie inside it:
    /// lab/slow-gait/, 0.01807 against 0.01809), while one trained in the larger box would be cut
    /// short in the smaller; so a slow propulsion beside the shipped turn runs in the shipped box.
    /// A primitive evaluated alone runs in its own ([`Primitive::box_scale`]).
    pub fn box_scale(&self) -> f64 {
        self.primitives
            .iter()
            .map(|p| p.box_scale)
            .fold(0.0, f64::max)
    }

    /// The ring's box its policy was trained in (the chain: [`RingBox::Link`]).
    pub fn ring_box(&self) -> RingBox {
        RingBox::of(self.trained_box)
    }

    /// The ring's box its primitives run in: [`PrimitiveLibrary::ring_box`] unless
    /// [`PrimitiveLibrary::set_ring_box`] changed it (the chain: [`RingBox::Link`]).
    pub fn running_ring_box(&self) -> RingBox {
        match self.topology {
            Topology::Ameboid => self
                .primitives
                .first()
                .map_or(self.ring_box(), |p| RingBox::of(p.angle_box)),
            Topology::Flagellar => RingBox::Link,
        }
    }

    /// Runs the ring's primitives in `ring_box` instead of the box their policy was trained in
    /// (what they observe stays as trained). Errors for the chain ([`RingBox::for_robot`]).
    pub fn set_ring_box(&mut self, ring_box: RingBox) -> Result<()> {
        ring_box.for_robot(self.topology)?;
        for p in &mut self.primitives {
            p.angle_box = ring_box.angle_box();
        }
        Ok(())
    }

    /// Number of primitives (6, or `N`).
    pub fn len(&self) -> usize {
        self.primitives.len()
    }

    /// Whether there are none (never, for a constructed library).
    pub fn is_empty(&self) -> bool {
        self.primitives.is_empty()
    }

    /// The primitives.
    pub fn primitives(&self) -> &[Primitive] {
        &self.primitives
    }

    /// Index of the primitive called `name` (`"F"` .. `"RF"`, or `"P1"` .. `"PN"`; also `"1"` .. `"N"`).
    pub fn find(&self, name: &str) -> Result<usize> {
        if let Some(i) = self.primitives.iter().position(|p| p.name == name) {
            return Ok(i);
        }
        if let Ok(k) = name.parse::<usize>() {
            if (1..=self.len()).contains(&k) {
                return Ok(k - 1);
            }
        }
        let names: Vec<&str> = self.primitives.iter().map(|p| p.name.as_str()).collect();
        Err(Error::invalid(format!(
            "unknown primitive \"{name}\" (known: {} or 1..{})",
            names.join(", "),
            self.len()
        )))
    }

    /// Deterministic action of primitive `k` (0-based) at joint angles `theta` (allocation-free).
    pub fn act(&mut self, k: usize, theta: &[f64], action: &mut [f64]) {
        let p = &self.primitives[k];
        let n = self.hinges;
        let sign = if p.transform.mirror { -1.0 } else { 1.0 };
        for j in 0..n {
            self.act[j] = sign * theta[p.transform.index(j, n)];
        }
        crate::robot::observe(self.trained_box, &self.act, &mut self.obs);
        self.policies[p.policy].act_deterministic(&self.obs, &mut self.act);
        for j in 0..n {
            action[p.transform.index(j, n)] = sign * self.act[j];
        }
    }
}
