//! Lower-level environments: learn propulsion or reorientation from locally sensed pressure.
//!
//! Observation: the joint angles only. Action: `a in [-1, 1]^N` (hinge rates `Omega = B a`). Reward:
//! `lambda (p_f - p_r)`, the front-minus-rear pressure averaged over the control step, at the tips
//! (chain) or over the front and rear halves (ring; a half's pressure is the mean over its links of the
//! mean of the link's two end-node pressures, so every hinge counts once and the halves of every
//! polarity are alike), less an optional width term (`width_penalty` per L of width across the
//! direction of motion above `width_limit`: a narrow gait for the Fig. 6 constriction). Training is
//! reset-free: the robot is never moved by the environment (in the optional straight channel,
//! `straight_channel`, it is moved back along the channel's length, which changes nothing else
//! there).

use crate::math::Elementary;

use crate::dynamics::{AtBound, Swimmer, SwimmerConfig, SwimmerState};
use crate::error::{Error, Result};
use crate::rl::env::{ActionSpace, ContinuingEnv};
use crate::robot::ring::{front_half_links, ring_polarity};
use crate::robot::{AngleBox, RingBox, Robot, Topology};
use crate::stokes::PointLayout;
use serde::{Deserialize, Serialize};

/// The skill to learn.
#[cfg_attr(not(target_arch = "wasm32"), derive(clap::ValueEnum))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Skill {
    /// Swim forward (symmetric box).
    Propel,
    /// Turn (chain: asymmetric box `[-theta_hat/2, theta_hat]`).
    Reorient,
}

impl Skill {
    /// Parses `"propel"` or `"reorient"`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "propel" => Ok(Skill::Propel),
            "reorient" => Ok(Skill::Reorient),
            o => Err(Error::invalid(format!(
                "unknown skill \"{o}\" (expected \"propel\" or \"reorient\")"
            ))),
        }
    }
}

/// Configuration of a lower-level environment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LowEnvConfig {
    /// Robot topology.
    pub robot: Topology,
    /// Hinges.
    pub hinges: usize,
    /// Skill.
    pub skill: Skill,
    /// Reward scale `lambda`.
    pub lambda: f64,
    /// Reward subtracted when a step is rejected (the null action replaced an inadmissible one).
    /// Proprioceptive, like the joint angles: the robot knows when it hits its own limits. Zero for the
    /// chain; the ring needs it (docs/training.md): with 20 hinges a random walk reaches the box within
    /// ~30 steps and then almost every exploratory action is rejected, so without a penalty the pressure
    /// reward alone gives no signal to move away from the limits. In the straight channel a stroke
    /// that stalls against the walls (done slowed or not at all, [`StepReport::stalled`]) costs the
    /// same: the robot feels its motors stall. Without that, a ring pressed between the walls whose
    /// every stroke is declined stands still at zero reward, and learning gets no signal at all.
    ///
    /// [`StepReport::stalled`]: crate::dynamics::StepReport::stalled
    #[serde(default)]
    pub rejection_penalty: f64,
    /// Width (L) the body may take across its direction of motion without penalty: the extent of the
    /// nodes perpendicular to the heading (chain) or polarity (ring) after each step. Used to learn a
    /// narrow gait for a constriction (Fig. 6); `width_penalty = 0` (the default) turns it off.
    #[serde(default)]
    pub width_limit: f64,
    /// Reward subtracted per L of width above `width_limit`, every step.
    #[serde(default)]
    pub width_penalty: f64,
    /// What a step that would take a hinge out of its box does (default: rejected, docs/model.md
    /// section 2; `hold`: those hinges hold and the others go on, so a gait can live at the box
    /// limit). A policy trained with `hold` records it, and its primitives run with it.
    #[serde(default)]
    pub at_bound: AtBound,
    /// Train inside a straight channel of this width `d` (in L) instead of free space: no-slip
    /// walls at `y = 0` and `y = d` ([`STRAIGHT_CHANNEL_HALF_LENGTH`] either side of the start) with
    /// the steric force, the chain started straight and the ring flat
    /// ([`crate::robot::ring::flat_loop`]) along the channel. Every step solves the walls (~25x a
    /// free step). `None` (the default): free space. JSON `"straight_channel"`; the old key
    /// `"channel"` is still read.
    #[serde(default, alias = "channel")]
    pub straight_channel: Option<f64>,
    /// The point layout of the Stokes discretisation (docs/model.md section 3; missing: the default
    /// `centres`, which is not written out, so configs and checkpoints read and write as before).
    #[serde(default, skip_serializing_if = "PointLayout::is_default")]
    pub layout: PointLayout,
    /// The ring's admissible box (docs/model.md section 2; missing: the default,
    /// [`RingBox::Hinge`], not written out). Under the hinge box the ring observes its hinge
    /// deviations ([`Robot::observe`]); a ring policy records its box (`meta.ring_box`). The chain
    /// has one box per skill, and refuses this field.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ring_box: Option<RingBox>,
    /// The chain's boxes scaled by this ([`Robot::with_box_scale`]: a smaller stroke; missing: 1,
    /// not written out). A policy trained with it records it (`meta.box_scale`), and its
    /// primitives run in the scaled boxes. The ring refuses it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub box_scale: Option<f64>,
    /// Force points per link of the Stokes discretisation (missing: the robot's default, 4 chain,
    /// 2 ring; given alone, with its default quadrature, as `chemoswim eval low --nf`). With
    /// [`LowEnvConfig::quadrature_points_per_link`] and [`LowEnvConfig::layout`], how a primitive is
    /// trained in the authors' discretisation (`nodes` at 4/8, docs/model.md section 3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_points_per_link: Option<usize>,
    /// Quadrature points per link, a positive multiple of the force points (missing: the default
    /// for the force points).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quadrature_points_per_link: Option<usize>,
    /// Reward subtracted every step per boxed angle (what the robot observes: the joint angles,
    /// the ring's hinge deviations under [`RingBox::Hinge`]) beyond `stop_margin` of its bound,
    /// rising quadratically from 0 at the margin to this at the stop (default 0: none, not written
    /// out; [`LowEnvConfig::new`] gives the ring [`RING_STOP_PENALTY`]). A barrier before the
    /// stops: under the hinge box the ring's policy otherwise learns to drive into a stop, where
    /// every step is rejected and the rejection penalty alone gives no gradient back
    /// (lab/ring-hinge/).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub stop_penalty: f64,
    /// The fraction of each bound, in `[0, 1)`, from which `stop_penalty` starts (default
    /// [`STOP_MARGIN`], not written out).
    #[serde(
        default = "stop_margin_default",
        skip_serializing_if = "is_default_margin"
    )]
    pub stop_margin: f64,
    /// Reward subtracted every step per rad/time of the body's rotation rate, `|omega|` (default 0:
    /// none, not written out). The pressure reward is indifferent to turning (lab/ring-mirror/):
    /// without this the ring's propulsion turns on a circle of ~1 L. Fine-tuning a swimming ring
    /// with it (`--init`) straightens its course (lab/ring-straight/); from fresh networks it hides
    /// the stop barrier's gradient and the ring locks at its stops (lab/ring-hinge/).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub rotation_penalty: f64,
}

/// The default [`LowEnvConfig::stop_margin`]: the barrier starts at 3/4 of each bound.
pub const STOP_MARGIN: f64 = 0.75;

/// The ring's default [`LowEnvConfig::stop_penalty`]: with it the ring learns to swim in the hinge
/// box (lab/ring-hinge/, "With a barrier").
pub const RING_STOP_PENALTY: f64 = 1.0;

fn stop_margin_default() -> f64 {
    STOP_MARGIN
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn is_default_margin(x: &f64) -> bool {
    *x == STOP_MARGIN
}

/// Half-length (L) of the straight channel of [`LowEnvConfig::straight_channel`]: the walls run from
/// `x = -1.5` to `1.5`, and a robot whose centroid passes `|x| >` [`RECENTRE_AFTER`] is moved back
/// by that much along the channel, which changes nothing else there (the walls are ten or more
/// gaps longer than its reach on either side). The robot is never reset.
pub const STRAIGHT_CHANNEL_HALF_LENGTH: f64 = 1.5;

/// How far (L) the centroid may get from the middle of the straight channel before it is moved back.
pub const RECENTRE_AFTER: f64 = 0.25;

/// Wall point spacing (L) of the straight channel (that of the ring's Fig. 6 channel at its throat).
pub const STRAIGHT_CHANNEL_SPACING: f64 = 0.025;

impl crate::renamed::RenamedKeys for LowEnvConfig {
    const RENAMED: &'static [(&'static str, &'static str)] = &[("channel", "straight_channel")];
}

impl LowEnvConfig {
    /// The defaults of this crate: `lambda = 10`; rejection penalty 0 (chain) or 1 (ring); stop
    /// penalty 0 (chain) or [`RING_STOP_PENALTY`] (ring); the ring in the hinge box.
    pub fn new(robot: Topology, hinges: usize, skill: Skill) -> Self {
        LowEnvConfig {
            robot,
            hinges,
            skill,
            lambda: 10.0,
            rejection_penalty: if robot == Topology::Ameboid { 1.0 } else { 0.0 },
            width_limit: 0.0,
            width_penalty: 0.0,
            at_bound: AtBound::Reject,
            straight_channel: None,
            layout: PointLayout::Centres,
            ring_box: None,
            box_scale: None,
            force_points_per_link: None,
            quadrature_points_per_link: None,
            stop_penalty: if robot == Topology::Ameboid {
                RING_STOP_PENALTY
            } else {
                0.0
            },
            stop_margin: STOP_MARGIN,
            rotation_penalty: 0.0,
        }
    }

    /// The Stokes discretisation the robot is trained in: the robot's default with the layout and
    /// the point counts of this config (a bad combination is an error; [`LowEnvConfig::validate`]
    /// names the fields).
    pub fn discretization(&self, robot: &Robot) -> Result<crate::stokes::Discretization> {
        let (nf, nq) = (self.force_points_per_link, self.quadrature_points_per_link);
        Ok(SwimmerConfig::new(*robot)
            .with_points(self.layout, nf, nq)?
            .discretization)
    }
}

impl LowEnvConfig {
    /// Checks every field (the robot and skill, `lambda`, the penalties and the width limit).
    pub fn validate(&self) -> Result<()> {
        if !(self.lambda.is_finite() && self.lambda > 0.0) {
            return Err(Error::invalid("lambda must be > 0"));
        }
        if !(self.rejection_penalty.is_finite() && self.rejection_penalty >= 0.0) {
            return Err(Error::invalid("rejection_penalty must be >= 0"));
        }
        if !(self.width_limit.is_finite() && self.width_limit >= 0.0) {
            return Err(Error::invalid("width_limit must be >= 0 (L)"));
        }
        if !(self.width_penalty.is_finite() && self.width_penalty >= 0.0) {
            return Err(Error::invalid("width_penalty must be >= 0"));
        }
        if !(self.stop_penalty.is_finite() && self.stop_penalty >= 0.0) {
            return Err(Error::invalid("stop_penalty must be >= 0"));
        }
        if !(self.rotation_penalty.is_finite() && self.rotation_penalty >= 0.0) {
            return Err(Error::invalid("rotation_penalty must be >= 0"));
        }
        if !(self.stop_margin.is_finite() && (0.0..1.0).contains(&self.stop_margin)) {
            return Err(Error::invalid(format!(
                "stop_margin must be in [0, 1) (a fraction of each bound; got {})",
                self.stop_margin
            )));
        }
        if let Some(d) = self.straight_channel {
            if !(d.is_finite() && (0.05..=2.0).contains(&d)) {
                return Err(Error::invalid(format!(
                    "straight_channel (its width) must be in [0.05, 2] L (got {d})"
                )));
            }
        }
        let robot = self.robot()?;
        self.discretization(&robot)
            .map(|_| ())
            .map_err(|e| e.context("force_points_per_link / quadrature_points_per_link"))
    }

    /// The robot with the box of the skill.
    pub fn robot(&self) -> Result<Robot> {
        let bx = match (self.robot, self.skill) {
            (Topology::Flagellar, Skill::Reorient) => AngleBox::Reorientation,
            (Topology::Ameboid, Skill::Reorient) => return Err(Error::invalid(
                "the ameboid robot learns propulsion only; its turns come from cyclic permutation",
            )),
            (Topology::Flagellar, _) if self.ring_box.is_some() => return Err(Error::invalid(
                "ring_box (--ring-box) is the ameboid robot's; the chain's box follows its skill",
            )),
            (Topology::Ameboid, _) => self.ring_box.unwrap_or_default().angle_box(),
            _ => AngleBox::Symmetric,
        };
        let robot = Robot::new(self.robot, self.hinges, bx)?;
        match self.box_scale {
            Some(s) => robot.with_box_scale(s),
            None => Ok(robot),
        }
    }
}

/// Front and rear pressure of the robot for its base polarity.
pub fn front_rear_pressure(robot: &Robot, node_pressure: &[f64]) -> (f64, f64) {
    match robot.topology {
        Topology::Flagellar => (node_pressure[robot.hinges + 1], node_pressure[0]),
        Topology::Ameboid => ring_half_pressures(node_pressure, 0),
    }
}

/// Ring: pressure of the front half (links `k .. k + n_f - 1`) and of the rear half for polarity `k`.
pub fn ring_half_pressures(p: &[f64], k: usize) -> (f64, f64) {
    let n = p.len();
    let front = front_half_links(n);
    let link = |j: usize| 0.5 * (p[(k + j) % n] + p[(k + j + 1) % n]);
    let f: f64 = (0..front).map(link).sum::<f64>() / front as f64;
    let r: f64 = (front..n).map(link).sum::<f64>() / (n - front) as f64;
    (f, r)
}

/// The lower-level environment.
#[derive(Debug, Clone)]
pub struct LowLevelEnv {
    config: LowEnvConfig,
    swimmer: Swimmer,
    nodes: Vec<[f64; 2]>,
    /// The observed (boxed) angles, for the stop barrier.
    boxed: Vec<f64>,
    failures: u64,
}

/// Saved state of a [`LowLevelEnv`] (for bit-for-bit resume).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LowEnvState {
    /// Swimmer kinematic state.
    pub swimmer: SwimmerState,
    /// The wall-ladder rung of the last step (in a channel; 0 in free space).
    #[serde(default)]
    pub wall_rung: usize,
}

/// Puts the swimmer into the straight channel of width `d`: walls, and the robot straight (chain) or
/// flat (ring) along `+x` with its centroid at `(0, d/2)`. Errors if the shape does not fit.
fn enter_straight_channel(swimmer: &mut Swimmer, d: f64) -> Result<()> {
    let robot = *swimmer.robot();
    let theta = match robot.topology {
        Topology::Flagellar => vec![0.0; robot.hinges],
        Topology::Ameboid => crate::robot::ring::flat_loop(robot.hinges).ok_or_else(|| {
            Error::invalid(format!(
                "a ring trained in a channel starts flat, which needs an even N >= 10 (got {})",
                robot.hinges
            ))
        })?,
    };
    swimmer
        .set_state(SwimmerState {
            origin: [0.0, 0.0],
            angle: 0.0,
            theta,
            time: 0.0,
        })
        .map_err(|e| e.context("the flat start of the ring"))?;
    let (c, _) = swimmer.centroid_and_heading();
    swimmer.shift([-c[0], 0.5 * d - c[1]]);
    let mut nodes = Vec::new();
    swimmer.node_positions(&mut nodes);
    let (lo, hi) = nodes
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p[1]), hi.max(p[1]))
        });
    let margin = crate::dynamics::WALL_MIN_CLEARANCE;
    if lo < margin || hi > d - margin {
        return Err(Error::invalid(format!(
            "straight channel of width {d} L: the robot's start ({:.3} L thick) does not fit with {margin} L to spare at each wall",
            hi - lo
        )));
    }
    swimmer.set_walls(Some(std::sync::Arc::new(straight_channel_walls(d)?)));
    Ok(())
}

/// The walls of the straight channel of width `d` (`y = 0` and `y = d`, `|x| <` the half-length
/// [`STRAIGHT_CHANNEL_HALF_LENGTH`], spacing [`STRAIGHT_CHANNEL_SPACING`]) that
/// [`LowEnvConfig::straight_channel`] trains in.
pub fn straight_channel_walls(d: f64) -> Result<crate::stokes::Walls> {
    let h = STRAIGHT_CHANNEL_HALF_LENGTH;
    let geometry = crate::stokes::ChannelGeometry {
        height: d,
        gap: d,
        bump_half_width: 0.5 * h,
        x_min: -h,
        x_max: h,
        start: [0.0, 0.5 * d],
        source: [h, 0.5 * d],
        source_radius: 0.5 * d,
    };
    crate::stokes::Walls::new(geometry, STRAIGHT_CHANNEL_SPACING, STRAIGHT_CHANNEL_SPACING)
}

impl LowLevelEnv {
    /// A new environment; the robot starts straight (chain) or regular (ring) at the origin.
    pub fn new(config: LowEnvConfig) -> Result<Self> {
        config.validate()?;
        let robot = config.robot()?;
        let mut sc = SwimmerConfig::new(robot);
        sc.at_bound = config.at_bound;
        sc.discretization = config.discretization(&robot)?;
        let mut swimmer = Swimmer::new(sc)?;
        if let Some(d) = config.straight_channel {
            enter_straight_channel(&mut swimmer, d)?;
        }
        Ok(LowLevelEnv {
            swimmer,
            nodes: Vec::new(),
            boxed: Vec::new(),
            failures: 0,
            config,
        })
    }

    /// How near the stops the shape is: the sum over the boxed angles of
    /// `(max(0, u - m) / (1 - m))^2`, `u` the fraction of its bound an angle uses (on its side)
    /// and `m` the [`LowEnvConfig::stop_margin`]; 0 without a stop penalty.
    pub fn near_stops(&mut self) -> f64 {
        if self.config.stop_penalty == 0.0 {
            return 0.0;
        }
        let robot = *self.swimmer.robot();
        let (lo, hi) = robot.bounds();
        self.boxed.resize(robot.hinges, 0.0);
        robot.observe(&self.swimmer.state().theta, &mut self.boxed);
        let m = self.config.stop_margin;
        self.boxed
            .iter()
            .map(|&a| {
                let used = if a >= 0.0 { a / hi } else { a / lo };
                ((used - m).max(0.0) / (1.0 - m)).powi(2)
            })
            .sum()
    }

    /// The swimmer.
    pub fn swimmer(&self) -> &Swimmer {
        &self.swimmer
    }

    /// Mutable swimmer (node positions and the centroid are computed on a cached body).
    pub fn swimmer_mut(&mut self) -> &mut Swimmer {
        &mut self.swimmer
    }

    /// Saved state.
    pub fn save(&self) -> LowEnvState {
        LowEnvState {
            swimmer: self.swimmer.state().clone(),
            wall_rung: self.swimmer.wall_rung(),
        }
    }

    /// Restores a saved state.
    pub fn restore(&mut self, s: &LowEnvState) -> Result<()> {
        self.swimmer.set_state(s.swimmer.clone())?;
        self.swimmer.set_wall_rung(s.wall_rung)
    }

    /// Solver failures so far (treated as null steps with zero reward).
    pub fn failures(&self) -> u64 {
        self.failures
    }

    /// The unit direction of motion (chain: heading; ring: polarity of primitive 1), with the node
    /// positions left in `self.nodes`.
    fn direction(&mut self) -> [f64; 2] {
        self.swimmer.node_positions(&mut self.nodes);
        match self.config.robot {
            Topology::Flagellar => {
                let (_, h) = self.swimmer.centroid_and_heading();
                [h.dcos(), h.dsin()]
            }
            Topology::Ameboid => ring_polarity(&self.nodes, 0),
        }
    }
}

/// Metric names of the lower-level environments.
pub const LOW_METRICS: [&str; 7] = [
    "pressure_difference",
    "rotation_rate",
    "forward_velocity",
    "rejected",
    "width",
    "held",
    "stalled",
];

/// Extent of `nodes` perpendicular to the unit direction `dir`.
pub fn width_across(nodes: &[[f64; 2]], dir: [f64; 2]) -> f64 {
    let (lo, hi) = nodes
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let y = p[1] * dir[0] - p[0] * dir[1];
            (lo.min(y), hi.max(y))
        });
    (hi - lo).max(0.0)
}

impl ContinuingEnv for LowLevelEnv {
    fn observation_size(&self) -> usize {
        self.config.hinges
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Continuous(self.config.hinges)
    }

    fn metric_names(&self) -> &'static [&'static str] {
        &LOW_METRICS
    }

    fn observe(&self, out: &mut [f64]) {
        self.swimmer
            .robot()
            .observe(&self.swimmer.state().theta, out);
    }

    fn step(&mut self, action: &[f64], metrics: &mut [f64]) -> f64 {
        let dir = self.direction();
        let (c0, h0) = self.swimmer.centroid_and_heading();
        let (rejected, held, stalled) = match self.swimmer.step(action) {
            Ok(r) => (r.rejected, r.held, r.stalled),
            Err(_) => {
                self.failures += 1;
                (true, 0, false)
            }
        };
        let (c1, h1) = self.swimmer.centroid_and_heading();
        let dt = self.swimmer.config().dt;
        let (pf, pr) = front_rear_pressure(self.swimmer.robot(), self.swimmer.node_pressures());
        let pd = pf - pr;
        metrics[0] = pd;
        metrics[1] = (h1 - h0) / dt;
        metrics[2] = ((c1[0] - c0[0]) * dir[0] + (c1[1] - c0[1]) * dir[1]) / dt;
        metrics[3] = rejected as u8 as f64;
        let across = self.direction();
        let width = width_across(&self.nodes, across);
        metrics[4] = width;
        metrics[5] = held as f64;
        metrics[6] = stalled as u8 as f64;
        if self.config.straight_channel.is_some() && c1[0].abs() > RECENTRE_AFTER {
            self.swimmer.shift([-c1[0], 0.0]);
        }
        self.config.lambda * pd
            - self.config.rotation_penalty * metrics[1].abs()
            - self.config.stop_penalty * self.near_stops()
            - self.config.width_penalty * (width - self.config.width_limit).max(0.0)
            - if rejected || stalled {
                self.config.rejection_penalty
            } else {
                0.0
            }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn width_across_measures_the_extent_perpendicular_to_the_direction() {
        let square = [[0.0, 0.0], [0.2, 0.0], [0.2, 0.1], [0.0, 0.1]];
        assert!((width_across(&square, [1.0, 0.0]) - 0.1).abs() < 1e-12);
        assert!((width_across(&square, [0.0, 1.0]) - 0.2).abs() < 1e-12);
        let d = std::f64::consts::FRAC_1_SQRT_2;
        assert!((width_across(&square, [d, d]) - 0.3 * d).abs() < 1e-12);
    }

    #[test]
    fn the_width_term_cuts_the_reward_by_the_excess_width_only() {
        let base = LowEnvConfig::new(Topology::Ameboid, 20, Skill::Propel);
        let narrow = LowEnvConfig {
            width_limit: 0.1,
            width_penalty: 5.0,
            ..base
        };
        let loose = LowEnvConfig {
            width_limit: 1.0,
            ..narrow
        };
        let action: Vec<f64> = (0..20).map(|i| (i as f64 * 0.7).dsin()).collect();
        let mut m = [[0.0; LOW_METRICS.len()]; 3];
        let r: Vec<f64> = [base, narrow, loose]
            .iter()
            .zip(&mut m)
            .map(|(c, m)| LowLevelEnv::new(*c).unwrap().step(&action, m))
            .collect();
        // one step from the regular ring, ~1/pi wide in every direction
        let w = m[0][4];
        assert!((0.25..0.4).contains(&w), "width {w}");
        assert_eq!(m[1][4], w);
        assert!((r[0] - r[1] - 5.0 * (w - 0.1)).abs() < 1e-9, "{r:?}");
        assert_eq!(r[2], r[0], "no penalty below the limit");
        for bad in [-0.1, f64::NAN] {
            let c = LowEnvConfig {
                width_limit: bad,
                ..base
            };
            let e = LowLevelEnv::new(c).unwrap_err().to_string();
            assert!(e.contains("width_limit"), "{e}");
            let c = LowEnvConfig {
                width_penalty: bad,
                ..base
            };
            let e = LowLevelEnv::new(c).unwrap_err().to_string();
            assert!(e.contains("width_penalty"), "{e}");
        }
    }

    #[test]
    fn the_stop_barrier_costs_the_boxed_angles_past_the_margin() {
        let base = LowEnvConfig {
            ring_box: Some(RingBox::Hinge),
            stop_penalty: 0.0,
            ..LowEnvConfig::new(Topology::Ameboid, 20, Skill::Propel)
        };
        let barrier = LowEnvConfig {
            stop_penalty: 2.0,
            stop_margin: 0.5,
            ..base
        };
        let mut env = LowLevelEnv::new(barrier).unwrap();
        assert_eq!(
            env.near_stops(),
            0.0,
            "the regular ring is far from every stop"
        );
        // hinge deviations theta_i - theta_{i-1}: hinge 1 at 3/4 of its bound, hinge 2 at -3/4
        let bound = env.swimmer().robot().bounds().1;
        let mut state = env.swimmer().state().clone();
        state.theta.iter_mut().for_each(|t| *t = 0.0);
        state.theta[1] = 0.75 * bound;
        env.swimmer_mut().set_state(state).unwrap();
        // ((0.75 - 0.5) / 0.5)^2 for each of the two hinges (set_state closes the ring, which
        // moves the angles by a little)
        let want = 2.0 * 0.25;
        assert!(
            (env.near_stops() - want).abs() < 0.01,
            "{}",
            env.near_stops()
        );
        // the reward of a step is the plain one less the penalty times the barrier after it
        let action = [0.0; 20];
        let (mut m0, mut m1) = ([0.0; LOW_METRICS.len()], [0.0; LOW_METRICS.len()]);
        let mut plain = LowLevelEnv::new(base).unwrap();
        let s = env.swimmer().state().clone();
        plain.swimmer_mut().set_state(s).unwrap();
        let r0 = plain.step(&action, &mut m0);
        let r1 = env.step(&action, &mut m1);
        let after = env.near_stops();
        assert!((r0 - r1 - 2.0 * after).abs() < 1e-9, "{r0} {r1} {after}");
        assert!(after > 0.0);
        // off at 0 and then not written out (the chain's default; the ring's is
        // RING_STOP_PENALTY); bad values are refused by name
        let json = serde_json::to_value(base).unwrap();
        assert!(json.get("stop_penalty").is_none() && json.get("stop_margin").is_none());
        let chain = LowEnvConfig::new(Topology::Flagellar, 9, Skill::Propel);
        assert_eq!(chain.stop_penalty, 0.0);
        let ring = LowEnvConfig::new(Topology::Ameboid, 20, Skill::Propel);
        assert_eq!(ring.stop_penalty, RING_STOP_PENALTY);
        assert_eq!(ring.robot().unwrap().angle_box, AngleBox::Hinges);
        assert_eq!(LowLevelEnv::new(base).unwrap().near_stops(), 0.0);
        for (penalty, margin, field) in [(-1.0, 0.5, "stop_penalty"), (1.0, 1.0, "stop_margin")] {
            let c = LowEnvConfig {
                stop_penalty: penalty,
                stop_margin: margin,
                ..base
            };
            let e = LowLevelEnv::new(c).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }

    #[test]
    fn the_rotation_penalty_costs_the_rotation_rate() {
        let base = LowEnvConfig::new(Topology::Ameboid, 20, Skill::Propel);
        let turning = LowEnvConfig {
            rotation_penalty: 50.0,
            ..base
        };
        let (mut plain, mut env) = (
            LowLevelEnv::new(base).unwrap(),
            LowLevelEnv::new(turning).unwrap(),
        );
        let mut rng = crate::rng::Rng::new(3);
        let (mut m0, mut m1) = ([0.0; LOW_METRICS.len()], [0.0; LOW_METRICS.len()]);
        let mut turned = 0.0;
        for _ in 0..5 {
            let a: Vec<f64> = (0..20).map(|_| 0.5 * (2.0 * rng.uniform() - 1.0)).collect();
            let (r0, r1) = (plain.step(&a, &mut m0), env.step(&a, &mut m1));
            assert_eq!(m0, m1);
            assert!(
                (r0 - r1 - 50.0 * m1[1].abs()).abs() < 1e-9,
                "{r0} {r1} {m1:?}"
            );
            turned += m1[1].abs();
        }
        assert!(turned > 0.0);
        // off by default and then not written out; a bad value is refused by name
        let json = serde_json::to_value(base).unwrap();
        assert!(json.get("rotation_penalty").is_none());
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            let c = LowEnvConfig {
                rotation_penalty: bad,
                ..base
            };
            let e = LowLevelEnv::new(c).unwrap_err().to_string();
            assert!(e.contains("rotation_penalty"), "{e}");
        }
    }

    #[test]
    fn a_stroke_that_stalls_against_the_walls_costs_the_rejection_penalty() {
        let mut rng = crate::rng::Rng::new(5);
        let mut m = [0.0; LOW_METRICS.len()];
        for channel in [None, Some(0.11)] {
            let config = LowEnvConfig {
                straight_channel: channel,
                stop_penalty: 0.0,
                ..LowEnvConfig::new(Topology::Ameboid, 20, Skill::Propel)
            };
            let (lambda, penalty) = (config.lambda, config.rejection_penalty);
            assert!(penalty > 0.0);
            let mut env = LowLevelEnv::new(config).unwrap();
            let mut stalled = 0;
            for _ in 0..10 {
                let a: Vec<f64> = (0..20).map(|_| 2.0 * rng.uniform() - 1.0).collect();
                let r = env.step(&a, &mut m);
                let cost = if m[3] == 1.0 || m[6] == 1.0 {
                    penalty
                } else {
                    0.0
                };
                assert!((r - (lambda * m[0] - cost)).abs() < 1e-12, "{r} {m:?}");
                stalled += m[6] as usize;
            }
            match channel {
                // far from any wall nothing stalls
                None => assert_eq!(stalled, 0),
                // 0.013 L to spare at each wall: random strokes mostly do not fit
                Some(_) => assert!(stalled >= 5, "{stalled} of 10 stalled"),
            }
        }
    }

    #[test]
    fn robots_start_inside_a_straight_channel_and_stay_in_it() {
        use crate::robot::ring;
        // the flat ring: closed, admissible, 0.084 L thick, polarity of primitive 1 along +x
        let theta = ring::flat_loop(20).unwrap();
        assert!(ring::closure_gap(&theta).iter().all(|g| g.abs() < 1e-12));
        assert!(ring::flat_loop(9).is_none() && ring::flat_loop(8).is_none());
        for (robot, hinges) in [(Topology::Ameboid, 20), (Topology::Flagellar, 9)] {
            let config = LowEnvConfig {
                straight_channel: Some(0.159),
                at_bound: AtBound::Hold,
                ..LowEnvConfig::new(robot, hinges, Skill::Propel)
            };
            let mut env = LowLevelEnv::new(config).unwrap();
            let walls = env.swimmer().walls().expect("walls are set");
            assert_eq!(walls.geometry().height, 0.159);
            let dir = env.direction();
            assert!(dir[0] > 0.99, "moves along +x: {dir:?}");
            if robot == Topology::Ameboid {
                let w = width_across(&env.nodes, [1.0, 0.0]);
                assert!((w - 0.0842).abs() < 1e-3, "flat start {w}");
            }
            let mut m = [0.0; LOW_METRICS.len()];
            let mut rng = crate::rng::Rng::new(3);
            // past the recentring distance: the next step moves it back along the channel
            env.swimmer.shift([0.3, 0.0]);
            for k in 0..12 {
                let a: Vec<f64> = (0..hinges).map(|_| 2.0 * rng.uniform() - 1.0).collect();
                let r = env.step(&a, &mut m);
                assert!(r.is_finite());
                let mut nodes = Vec::new();
                env.swimmer.node_positions(&mut nodes);
                assert!(
                    nodes.iter().all(|p| p[1] > 0.0 && p[1] < 0.159),
                    "{robot:?} step {k}: a node left the channel"
                );
                let (c, _) = env.swimmer.centroid_and_heading();
                assert!(c[0].abs() <= RECENTRE_AFTER, "recentred: {c:?}");
            }
            // a saved state comes back with its wall rung
            let saved = env.save();
            let mut again = LowLevelEnv::new(config).unwrap();
            again.restore(&saved).unwrap();
            assert_eq!(again.save(), saved);
        }
        // bad gaps are refused by name, and a gap the start does not fit says so
        for bad in [0.0, -1.0, f64::NAN, 3.0] {
            let c = LowEnvConfig {
                straight_channel: Some(bad),
                ..LowEnvConfig::new(Topology::Ameboid, 20, Skill::Propel)
            };
            let e = LowLevelEnv::new(c).unwrap_err().to_string();
            assert!(e.contains("straight_channel (its width) must be in"), "{e}");
        }
        let tight = LowEnvConfig {
            straight_channel: Some(0.09),
            ..LowEnvConfig::new(Topology::Ameboid, 20, Skill::Propel)
        };
        let e = LowLevelEnv::new(tight).unwrap_err().to_string();
        assert!(e.contains("does not fit"), "{e}");
    }
}
