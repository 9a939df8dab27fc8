//! The higher level: chemotaxis by sequencing primitives (paper: "Higher-level RL"; docs/model.md section 5).
//!
//! The decision is the [`HighController`]'s (sense, coarse pick, adjust, hold for `T`); here the
//! adjustment `a_adj in {-1, 0, +1}` is the action of the discrete PPO policy being trained. The observation holds local scalars only, never positions or headings. Reward: `scale * (ln C_after - ln C_before)` of the node-averaged
//! concentration over the interval: proportional to its relative change, which keeps the reward's
//! size independent of the source strength and comparable far from and near the source.
//!
//! Reset-free: the robot is never moved by the environment. When it reaches the target the
//! environment relocates the sources (as an experimenter would) at the training distance in a random
//! direction, keeping the scene's geometry (disturbance at a right angle, same distance); likewise
//! when it is caught at the disturbing source. In the constricted channel
//! ([`HighEnvConfig::constriction`]) the source patch moves to the other end, so the robot is sent back
//! through the gap.

use crate::math::Elementary;

use crate::control::{HighController, PrimitiveLibrary};
use crate::dynamics::{Swimmer, SwimmerConfig, WallStroke};
use crate::error::{Error, Result};
use crate::field::{BackgroundFlow, Concentration, PointSource};
use crate::rl::env::{ActionSpace, ContinuingEnv};
use crate::rng::Rng;
use crate::robot::{RingBox, Robot, Topology};
use crate::scenario::Constriction;
use crate::stokes::{ChannelGeometry, PointLayout};
use serde::{Deserialize, Serialize};

/// Settings of the higher-level environment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HighEnvConfig {
    /// Robot topology (default: flagellar).
    pub robot: Topology,
    /// Hinges (default: the paper's, [`Topology::paper_hinges`]: 9).
    pub hinges: usize,
    /// Control steps per higher-level decision `T` (default: the robot's,
    /// [`HighController::default_interval`]: chain 5, ring 20).
    pub interval: usize,
    /// Distance at which a relocated target is placed (default: 4).
    pub source_distance: f64,
    /// Strength of a disturbing source placed at a right angle, 0: none (default: 0).
    pub disturbance: f64,
    /// Background flow during training (default: none, a quiescent fluid).
    pub flow: BackgroundFlow,
    /// The target counts as reached within this distance of the centroid (default: 0.25).
    pub success_radius: f64,
    /// Reward scale (default: 100).
    pub reward_scale: f64,
    /// Relocate the sources when the target is reached (training); off for evaluation trials
    /// (default: true).
    #[serde(default = "relocate_default")]
    pub relocate: bool,
    /// Train in the constricted channel of Fig. 6 with this gap `d`
    /// ([`Constriction::geometry_for`](crate::scenario::Constriction::geometry_for)): the robot starts
    /// left of the constriction; once it reaches the source patch the experimenter moves the patch
    /// to the other end ([`ChannelGeometry::mirrored`](crate::stokes::ChannelGeometry::mirrored)), so
    /// the robot is sent back through the gap. The target counts as reached within the patch
    /// (default: none, free space). JSON `"constriction"`; the old key `"channel"` is still read.
    #[serde(default, skip_serializing_if = "Option::is_none", alias = "channel")]
    pub constriction: Option<f64>,
    /// How the stroke meets the channel's walls (default: rigid).
    #[serde(default)]
    pub wall_stroke: WallStroke,
    /// The learned policies the primitives derive from, shipped names or files (chain `[propel,
    /// reorient]`, ring `[propel]`); empty: the shipped ones. Training reads them when it builds
    /// its environments (a file must stay where it was) (default: empty).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub primitives: Vec<String>,
    /// The point layout of the Stokes discretisation (docs/model.md section 3; missing: the default
    /// `centres`, not written out). Primitives trained in another layout run in this one.
    #[serde(default, skip_serializing_if = "PointLayout::is_default")]
    pub layout: PointLayout,
    /// The ring's admissible box its primitives run in (`--ring-box`; missing: the box their policy
    /// was trained in, not written out); what they observe stays as trained. Ameboid only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ring_box: Option<RingBox>,
    /// Force points per link of the Stokes discretisation (missing: the robot's default, 4 chain,
    /// 2 ring, not written out); with [`HighEnvConfig::quadrature_points_per_link`] and
    /// [`HighEnvConfig::layout`], the authors' discretisation is `nodes` at 4 / 8.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_points_per_link: Option<usize>,
    /// Quadrature points per link, a positive multiple of the force points (missing: the default
    /// for the force points).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quadrature_points_per_link: Option<usize>,
}

fn relocate_default() -> bool {
    HighEnvConfig::default().relocate
}

/// The paper's chain N = 9 in free space (the field docs say each default).
impl Default for HighEnvConfig {
    fn default() -> Self {
        let robot = Topology::Flagellar;
        HighEnvConfig {
            robot,
            hinges: robot.paper_hinges(),
            interval: HighController::default_interval(robot),
            source_distance: 4.0,
            disturbance: 0.0,
            flow: BackgroundFlow::None,
            success_radius: 0.25,
            reward_scale: 100.0,
            relocate: true,
            constriction: None,
            wall_stroke: WallStroke::default(),
            primitives: Vec::new(),
            layout: PointLayout::Centres,
            ring_box: None,
            force_points_per_link: None,
            quadrature_points_per_link: None,
        }
    }
}

impl crate::renamed::RenamedKeys for HighEnvConfig {
    const RENAMED: &'static [(&'static str, &'static str)] = &[("channel", "constriction")];
}

impl HighEnvConfig {
    /// The defaults ([`HighEnvConfig::default`]) for this robot: its decision interval
    /// ([`HighController::default_interval`]).
    pub fn new(robot: Topology, hinges: usize) -> Self {
        HighEnvConfig {
            robot,
            hinges,
            interval: HighController::default_interval(robot),
            ..HighEnvConfig::default()
        }
    }
}

/// What a checkpoint keeps of a [`HighLevelEnv`] (the rest is rebuilt from its config).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HighEnvState {
    /// The swimmer's kinematic state.
    pub swimmer: crate::dynamics::SwimmerState,
    /// The swimmer's stall rung near the walls ([`Swimmer::wall_rung`]); 0 in older checkpoints.
    #[serde(default)]
    pub wall_rung: usize,
    /// The sources (target first; the channel: a marker at the source patch's centre).
    pub sources: Vec<PointSource>,
    /// The controller's random stream (of the coarse pick).
    pub rng: Rng,
    /// The current primitive.
    pub pick: usize,
    /// Times the target was reached.
    pub reached: u64,
}

/// Number of metrics reported per higher-level step.
pub const HIGH_METRICS: [&str; 3] = ["distance_to_target", "reached", "log_concentration"];

/// The higher-level environment over a live swimmer.
#[derive(Debug, Clone)]
pub struct HighLevelEnv {
    config: HighEnvConfig,
    swimmer: Swimmer,
    controller: HighController,
    concentration: Concentration,
    rng: Rng,
    reached: u64,
    /// The constriction the robot is in (its current source end), if any.
    constriction: Option<Constriction>,
}

impl HighLevelEnv {
    /// A new environment: robot at the origin, target at `source_distance` in a random direction.
    pub fn new(config: HighEnvConfig, mut library: PrimitiveLibrary, seed: u64) -> Result<Self> {
        if library.topology() != config.robot || library.hinges() != config.hinges {
            return Err(Error::invalid("the primitive library is for another robot"));
        }
        if let Some(b) = config.ring_box {
            library.set_ring_box(b)?;
        }
        // the ring runs in the box its primitives were trained in, or the one asked for
        let angle_box = match config.robot {
            Topology::Ameboid => library.running_ring_box().angle_box(),
            Topology::Flagellar => crate::robot::AngleBox::Symmetric,
        };
        let robot = Robot::new(config.robot, config.hinges, angle_box)?
            .with_box_scale(library.box_scale())?;
        let mut rng = Rng::new(seed);
        let controller =
            HighController::new(library, robot.nodes(), config.interval, rng.next_u64())?;
        let mut sc = SwimmerConfig::new(robot);
        sc.flow = config.flow;
        sc.wall_stroke = config.wall_stroke;
        sc.at_bound = controller.library().at_bound();
        let (nf, nq) = (
            config.force_points_per_link,
            config.quadrature_points_per_link,
        );
        let sc = sc
            .with_points(config.layout, nf, nq)
            .map_err(|e| e.context("force_points_per_link / quadrature_points_per_link"))?;
        let swimmer = Swimmer::new(sc)?;
        let constriction = config.constriction;
        let mut env = HighLevelEnv {
            rng,
            reached: 0,
            concentration: Concentration::default(),
            swimmer,
            controller,
            config,
            constriction: None,
        };
        match constriction {
            Some(gap) => {
                let c = Constriction::new(env.config.robot, gap)?;
                let heading = 2.0 * std::f64::consts::PI * env.rng.uniform();
                env.swimmer.place(c.start(), heading);
                env.enter(c)?;
            }
            None => {
                env.relocate_sources();
                env.sense();
                env.controller.coarse_pick();
            }
        }
        Ok(env)
    }

    /// Replaces the sources (evaluation: the scenes of the paper).
    pub fn set_sources(&mut self, sources: Vec<PointSource>) -> Result<()> {
        let c = Concentration {
            sources,
            grid: self.concentration.grid.clone(),
        };
        c.validate()?;
        self.concentration = c;
        self.sense();
        self.controller.coarse_pick();
        Ok(())
    }

    /// Puts the robot in the constricted channel of this geometry ([`Constriction`]): walls on the
    /// flow, the channel's grid concentration and the marker of the source patch as the target.
    pub fn set_constriction(&mut self, geometry: ChannelGeometry) -> Result<()> {
        self.enter(Constriction::from_geometry(geometry)?)
    }

    /// [`HighLevelEnv::set_constriction`] of a built constriction.
    fn enter(&mut self, channel: Constriction) -> Result<()> {
        self.swimmer.set_walls(Some(channel.walls()));
        if self.config.relocate {
            // where the patch goes once it is reached: solved now, so relocating cannot fail
            channel.mirrored()?;
        }
        self.set_channel_source(channel);
        self.controller.coarse_pick();
        Ok(())
    }

    /// The channel's concentration with its source patch (the walls stay).
    fn set_channel_source(&mut self, channel: Constriction) {
        self.concentration = channel.concentration();
        self.constriction = Some(channel);
        self.sense();
    }

    /// The target counts as reached within this distance: the source patch's in the channel, else
    /// [`HighEnvConfig::success_radius`].
    pub fn success_radius(&self) -> f64 {
        self.constriction
            .as_ref()
            .map_or(self.config.success_radius, Constriction::radius)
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
            [c[0] + d * a.dcos(), c[1] + d * a.dsin()],
            1.0,
        )];
        if self.config.disturbance > 0.0 {
            let b = a + if self.rng.uniform() < 0.5 { 0.5 } else { -0.5 } * std::f64::consts::PI;
            sources.push(PointSource::fixed(
                [c[0] + d * b.dcos(), c[1] + d * b.dsin()],
                self.config.disturbance,
            ));
        }
        self.concentration = Concentration::from_sources(sources);
    }

    fn sense(&mut self) -> f64 {
        self.controller
            .sense(&mut self.swimmer, &self.concentration)
    }

    fn near_disturbance(&mut self) -> bool {
        let (c, _) = self.swimmer.centroid_and_heading();
        let t = self.swimmer.state().time;
        self.concentration.sources.iter().skip(1).any(|s| {
            let p = s.position_at(t);
            ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)).sqrt() < self.config.success_radius
        })
    }

    /// Distance from the centroid to the target.
    pub fn distance_to_target(&mut self) -> f64 {
        let (c, _) = self.swimmer.centroid_and_heading();
        let p = self.concentration.sources[0].position_at(self.swimmer.state().time);
        ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)).sqrt()
    }

    /// The parts of the state a checkpoint saves.
    pub fn parts(&self) -> HighEnvState {
        HighEnvState {
            swimmer: self.swimmer.state().clone(),
            wall_rung: self.swimmer.wall_rung(),
            sources: self.concentration.sources.clone(),
            rng: self.controller.rng.clone(),
            pick: self.controller.pick,
            reached: self.reached,
        }
    }

    /// Restores the parts saved by [`HighLevelEnv::parts`].
    pub fn restore_parts(&mut self, s: &HighEnvState) -> Result<()> {
        self.swimmer.set_state(s.swimmer.clone())?;
        self.swimmer.set_wall_rung(s.wall_rung)?;
        let sources = &s.sources;
        match &self.constriction {
            // the saved marker says which end the source patch is at
            Some(c) => {
                let at = |g: &ChannelGeometry| {
                    sources
                        .first()
                        .is_some_and(|s| (s.position[0] - g.source[0]).abs() < 1e-9)
                };
                let c = if at(c.geometry()) {
                    c.clone()
                } else if at(&c.geometry().mirrored()) {
                    c.mirrored()?
                } else {
                    return Err(Error::invalid(
                        "checkpoint: the saved source is at neither end of the channel",
                    ));
                };
                self.set_channel_source(c);
            }
            None => {
                self.concentration = Concentration::from_sources(sources.clone());
                self.concentration.validate()?;
            }
        }
        self.controller.rng = s.rng.clone();
        self.controller.pick = s.pick % self.controller.library().len();
        self.reached = s.reached;
        self.sense();
        Ok(())
    }

    /// Runs primitive `k` for the interval.
    pub fn run_primitive(&mut self, k: usize) -> Result<()> {
        self.controller.hold(k, &mut self.swimmer)
    }

    /// The higher-level controller (sensing, coarse pick, adjustment, interval).
    pub fn controller(&self) -> &HighController {
        &self.controller
    }

    /// Sets the adjustment policy of the controller (evaluation trials; `what` names it in errors).
    pub fn set_policy(
        &mut self,
        policy: Option<crate::rl::policy::Policy>,
        what: &str,
    ) -> Result<()> {
        self.controller.set_policy(policy, what)
    }

    /// The controller's adjustment action for the current shape, its policy sampled with `rng`
    /// ([`HighController::sample_adjustment`]).
    pub fn sample_adjustment(&mut self, rng: &mut Rng) -> f64 {
        self.controller
            .sample_adjustment(&self.swimmer.state().theta, rng)
    }
}

impl ContinuingEnv for HighLevelEnv {
    fn observation_size(&self) -> usize {
        self.controller.observation_size()
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete(3)
    }

    fn metric_names(&self) -> &'static [&'static str] {
        &HIGH_METRICS
    }

    fn observe(&self, out: &mut [f64]) {
        self.controller.observe(&self.swimmer.state().theta, out);
    }

    fn step(&mut self, action: &[f64], metrics: &mut [f64]) -> f64 {
        let before = self.sense();
        let k = self.controller.adjusted(action[0]);
        let ok = self.run_primitive(k).is_ok();
        let after = self.sense();
        let reward = if ok {
            self.config.reward_scale * (after - before)
        } else {
            0.0
        };
        let d = self.distance_to_target();
        let reached = d < self.success_radius();
        // A robot sitting at the disturbing source would see no reward ever again (reset-free): the
        // experimenter moves the sources then too.
        let trapped = self.config.relocate && self.near_disturbance();
        if trapped {
            self.relocate_sources();
            self.sense();
        }
        if reached && self.config.relocate {
            self.reached += 1;
            match self.constriction.as_ref().map(Constriction::mirrored) {
                // the patch moves to the other end: back through the constriction
                Some(mirrored) => {
                    // Cannot fail: set_constriction solved this very field already (shared, cached);
                    // were it to, the patch would stay where it is.
                    if let Ok(c) = mirrored {
                        self.set_channel_source(c);
                    }
                }
                None => {
                    self.relocate_sources();
                    self.sense();
                }
            }
        }
        self.controller.coarse_pick();
        metrics[0] = d;
        metrics[1] = reached as u8 as f64;
        metrics[2] = after;
        reward
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_defaults_are_the_default_impl() {
        let mut v = serde_json::to_value(HighEnvConfig::new(Topology::Ameboid, 20)).unwrap();
        for optional in ["relocate", "wall_stroke", "primitives", "constriction"] {
            v.as_object_mut().unwrap().remove(optional);
        }
        let back: HighEnvConfig = serde_json::from_value(v).unwrap();
        assert_eq!(back, HighEnvConfig::new(Topology::Ameboid, 20));
        assert_eq!(back.interval, 20);
        assert_eq!(HighEnvConfig::default().hinges, 9);
    }
}
