//! A scene and its live simulation: the robot, the fields, what drives the robot, and the metrics.
//!
//! This is the level the SDK, the demo and the CLI's gallery work at: a [`SceneConfig`] (JSON-able,
//! one preset per paper movie in the `scenes` module) becomes a [`Simulation`] that steps the swimmer
//! under a [`DriverConfig`] and reports [`Metrics`]. The WASM bindings are a thin layer over this type.

use crate::control::{pretrained, HighController, PrimitiveLibrary};
use crate::dynamics::{AtBound, Swimmer, SwimmerConfig, WallStroke, DEFAULT_DT};
use crate::env::high::HighEnvConfig;
use crate::error::{ensure_finite, Error, Result};
use crate::field::{BackgroundFlow, Concentration, PointSource, SourcePath};
use crate::gait::Gait;
use crate::rl::env::ActionSpace;
use crate::rl::policy::Policy;
use crate::robot::{AngleBox, RingBox, Robot, Topology};
use crate::scenario::Constriction;
use crate::stokes::Discretization;
use serde::{Deserialize, Serialize};

/// Most control steps of one [`Simulation::step_checked`] call (the SDK's `MAX_STEPS_PER_CALL`): a
/// call blocks its thread, so a front end makes longer runs of several calls (the worker does).
pub const MAX_STEPS_PER_CALL: usize = 10_000;
/// Most points along one side of a sampled grid (the SDK's `MAX_GRID_SIDE`).
pub const MAX_GRID_SIDE: usize = 1024;

/// A scalar field [`Simulation::sample_checked`] samples on a grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampledField {
    /// The concentration ([`Simulation::sample_concentration`]).
    Concentration,
    /// The background flow's vorticity ([`Simulation::sample_vorticity`]).
    Vorticity,
}

/// What drives the robot's hinges.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriverConfig {
    /// No actuation (the robot only drifts with the background flow).
    Idle,
    /// A held manual action `a in [-1, 1]^N`.
    Action(Vec<f64>),
    /// A prescribed travelling wave, `"sine"` or `"triangle"` (chain only), tracked with held actions.
    Gait(String),
    /// A shipped primitive of this robot: `"F"`, `"LF"`, `"LB"`, `"B"`, `"RB"`, `"RF"` (chain) or
    /// `"1"` .. `"N"` (ring polarity).
    Primitive(String),
    /// A shipped lower-level policy by name (e.g. `"flagellar9-propel"`), acting on the joint angles.
    Policy(String),
    /// An imported lower-level policy (the JSON of `chemoswim train low` or of the browser trainer).
    PolicyJson(serde_json::Value),
    /// Chemotaxis with the shipped primitives: `"coarse"` (the random coarse pick, no adjustment) or a
    /// shipped higher-level policy by name (e.g. `"flagellar9-chemotaxis"`).
    Chemotaxis(String),
    /// Chemotaxis with the shipped primitives and an imported higher-level policy (the JSON of
    /// `chemoswim train high` or of the browser's higher-level trainer).
    ChemotaxisJson(serde_json::Value),
}

/// The live controller behind a [`DriverConfig`].
#[derive(Debug, Clone)]
enum Controller {
    Held,
    Gait(Gait),
    /// A lower-level policy and the box whose angles it observes (the ring's hinge box: the hinge
    /// deviations, [`crate::robot::observe`]).
    Low(Box<Policy>, AngleBox),
    Primitive(Box<PrimitiveLibrary>, usize),
    Chemotaxis(Box<HighController>),
}

impl Controller {
    /// What the swimmer's steps do at the box limit under this controller: as its learned
    /// policies were trained (their `meta`), else the default.
    fn at_bound(&self) -> Result<AtBound> {
        match self {
            Controller::Low(p, _) => crate::control::primitives::policy_at_bound(p),
            Controller::Primitive(lib, _) => Ok(lib.at_bound()),
            Controller::Chemotaxis(c) => Ok(c.library().at_bound()),
            Controller::Held | Controller::Gait(_) => Ok(AtBound::default()),
        }
    }

    /// The chain's box scale its learned policies run in (1 for the prescribed drivers).
    fn box_scale(&self) -> Result<f64> {
        match self {
            Controller::Low(p, _) => crate::control::primitives::policy_box_scale(p),
            Controller::Primitive(lib, _) => Ok(lib.box_scale()),
            Controller::Chemotaxis(c) => Ok(c.library().box_scale()),
            Controller::Held | Controller::Gait(_) => Ok(1.0),
        }
    }

    /// The ring box its learned policies were trained in (none for the prescribed drivers).
    fn ring_box(&self) -> Option<RingBox> {
        match self {
            Controller::Low(_, b) => Some(RingBox::of(*b)),
            Controller::Primitive(lib, _) => Some(lib.ring_box()),
            Controller::Chemotaxis(c) => Some(c.library().ring_box()),
            Controller::Held | Controller::Gait(_) => None,
        }
    }
}

/// Everything that defines a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    /// `"flagellar"` or `"ameboid"` (required; [`SceneConfig::default`]: flagellar).
    pub robot: Topology,
    /// Number of hinges `N` (required; [`SceneConfig::default`]: the paper's, 9).
    pub hinges: usize,
    /// Admissible box (chain: `symmetric` for propulsion, `reorientation` for turning; ring:
    /// `hinges`, the hinge angles, or `symmetric`, the link deviations, docs/model.md section 2).
    /// Missing (not written out): the chain's `symmetric`; the ring runs in the box its learned
    /// driver was trained in (its policy's `meta.ring_box`), else in `hinges`. Given, the robot
    /// runs in it whatever its driver was trained in (its policy's observation unchanged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_box: Option<AngleBox>,
    /// Initial centroid (default: the origin).
    #[serde(default = "scene_default::start")]
    pub start: [f64; 2],
    /// Initial heading (rad) (default: 0).
    #[serde(default = "scene_default::heading")]
    pub heading: f64,
    /// Chemical sources; the first one is the target (default: none).
    #[serde(default = "scene_default::sources")]
    pub sources: Vec<PointSource>,
    /// Background flow (default: none, a quiescent fluid).
    #[serde(default = "scene_default::flow")]
    pub flow: BackgroundFlow,
    /// The driver (default: idle).
    #[serde(default = "scene_default::driver")]
    pub driver: DriverConfig,
    /// Success when the centroid comes within this distance of the target (default: 0.25, the
    /// higher-level environment's, [`HighEnvConfig::success_radius`]).
    #[serde(default = "scene_default::success_radius")]
    pub success_radius: f64,
    /// Stokes discretisation; absent: the robot's of docs/model.md (default: absent).
    #[serde(default)]
    pub discretization: Option<Discretization>,
    /// Control step (default: 0.2, [`DEFAULT_DT`]).
    #[serde(default = "scene_default::dt")]
    pub dt: f64,
    /// The constricted channel of Fig. 6 with this gap `d` ([`Constriction`]):
    /// walls on the flow, the grid concentration, and the target at the source patch. `start` and
    /// `sources` are then taken from the channel (default: none, free space). JSON
    /// `"constriction"`; the old key `"channel_gap"` is still read.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        alias = "channel_gap"
    )]
    pub constriction: Option<f64>,
    /// How the stroke meets the walls of the channel (`"rigid"`, the default, or `"compliant"`;
    /// [`crate::dynamics::WallStroke`]) (default: rigid).
    #[serde(default = "scene_default::wall_stroke")]
    pub wall_stroke: WallStroke,
    /// Seed of the scene's randomness (the chemotaxis driver's coarse pick and its stochastic
    /// policy); 1 when absent. The WebAssembly SDK draws one from the browser's entropy when a scene
    /// is started without it, and `config()` returns it, so that the run can be replayed (default:
    /// absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

/// The paper's chain N = 9 idle in free space (the field docs say each default).
impl Default for SceneConfig {
    fn default() -> Self {
        let robot = Topology::Flagellar;
        SceneConfig {
            robot,
            hinges: robot.paper_hinges(),
            angle_box: None,
            start: [0.0, 0.0],
            heading: 0.0,
            sources: vec![],
            flow: BackgroundFlow::None,
            driver: DriverConfig::Idle,
            success_radius: HighEnvConfig::default().success_radius,
            discretization: None,
            dt: DEFAULT_DT,
            constriction: None,
            wall_stroke: WallStroke::default(),
            seed: None,
        }
    }
}

/// serde's defaults of the optional fields of [`SceneConfig`]: those of [`SceneConfig::default`].
mod scene_default {
    use super::*;
    macro_rules! from_default {
        ($($field:ident: $t:ty),* $(,)?) => {
            $(pub(super) fn $field() -> $t {
                SceneConfig::default().$field
            })*
        };
    }
    from_default!(start: [f64; 2], heading: f64, sources: Vec<PointSource>,
        flow: BackgroundFlow, driver: DriverConfig, success_radius: f64, dt: f64,
        wall_stroke: WallStroke);
}

impl crate::renamed::RenamedKeys for SceneConfig {
    const RENAMED: &'static [(&'static str, &'static str)] = &[("channel_gap", "constriction")];
}

impl SceneConfig {
    /// A free-space scene with the given robot and nothing else ([`SceneConfig::default`] otherwise).
    pub fn free(robot: Topology, hinges: usize) -> Self {
        SceneConfig {
            robot,
            hinges,
            ..SceneConfig::default()
        }
    }

    /// Parses a JSON scene, with errors that name the field.
    pub fn from_json(text: &str) -> Result<Self> {
        serde_json::from_str(text).map_err(|e| Error::Parse(format!("scene config: {e}")))
    }

    /// A scene from a JSON value (a config object handed to the SDK), with errors that name the
    /// field (`invalid scene config: ...`).
    pub fn from_value(v: serde_json::Value) -> Result<Self> {
        serde_json::from_value(v).map_err(|e| Error::refused(format!("invalid scene config: {e}")))
    }

    /// This scene with `overrides` (a JSON object, or null for none) deep-merged into it
    /// ([`crate::json::merge`]): `driver`, and any other tagged choice given as another variant,
    /// replace this scene's whole (a policy is never merged into another).
    pub fn with_overrides(self, overrides: serde_json::Value) -> Result<Self> {
        let mut v = serde_json::to_value(&self).map_err(|e| Error::refused(e.to_string()))?;
        let mut o = overrides;
        if !o.is_null() {
            let Some(fields) = o.as_object_mut() else {
                return Err(Error::refused("invalid overrides: expected an object"));
            };
            // an old key (`channel_gap`) overrides the preset's field of the current name
            crate::renamed::current_keys::<SceneConfig>(fields, "invalid overrides")?;
            // a driver is one choice: the override replaces it whole
            if let Some(d) = fields.remove("driver") {
                v["driver"] = d;
            }
            crate::json::merge(&mut v, o);
        }
        Self::from_value(v)
    }

    /// This scene with a seed: its own, or else the one `draw` gives (the SDK draws it from the
    /// browser's entropy, and `config()` reports it so that the run can be replayed).
    pub fn or_seed(mut self, draw: impl FnOnce() -> Result<u64>) -> Result<Self> {
        if self.seed.is_none() {
            self.seed = Some(draw()?);
        }
        Ok(self)
    }

    /// The box the robot runs in: [`SceneConfig::angle_box`] if given, else the ring's under a
    /// learned driver trained in `trained` (chain: `symmetric`; ring without one: `hinges`).
    fn default_box(&self, trained: Option<RingBox>) -> AngleBox {
        match (self.angle_box, self.robot) {
            (Some(b), _) => b,
            (None, Topology::Flagellar) => AngleBox::Symmetric,
            (None, Topology::Ameboid) => trained.unwrap_or_default().angle_box(),
        }
    }

    /// The swimmer configuration of this scene.
    pub fn swimmer_config(&self) -> Result<SwimmerConfig> {
        let robot = Robot::new(self.robot, self.hinges, self.default_box(None))?;
        let mut c = SwimmerConfig::new(robot);
        if let Some(d) = self.discretization {
            c.discretization = d;
        }
        c.dt = self.dt;
        c.flow = self.flow;
        c.wall_stroke = self.wall_stroke;
        c.validate()?;
        Ok(c)
    }
}

/// Live figures of a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Metrics {
    /// Time.
    pub time: f64,
    /// Centroid.
    pub centroid: [f64; 2],
    /// Heading (mean link orientation).
    pub heading: f64,
    /// Centroid speed averaged over the last [`SPEED_WINDOW`] control steps.
    pub speed: f64,
    /// Distance from the centroid to the target (first source), if there is one.
    pub distance_to_target: Option<f64>,
    /// Whether the target has been reached (ever).
    pub success: bool,
    /// Control steps taken.
    pub steps: u64,
    /// Steps whose action was inadmissible and replaced by the null action.
    pub rejected_steps: u64,
}

/// Control steps over which [`Metrics::speed`] is averaged.
pub const SPEED_WINDOW: usize = 50;

/// A running scene.
#[derive(Debug, Clone)]
pub struct Simulation {
    config: SceneConfig,
    swimmer: Swimmer,
    concentration: Concentration,
    controller: Controller,
    action: Vec<f64>,
    scratch: Vec<f64>,
    history: std::collections::VecDeque<([f64; 2], f64)>,
    nodes_buf: Vec<[f64; 2]>,
    success: bool,
}

impl Simulation {
    /// Builds the scene, validating every field.
    pub fn new(config: SceneConfig) -> Result<Self> {
        let sc = config.swimmer_config()?;
        let mut config = config;
        let channel = match config.constriction {
            Some(gap) => {
                let c = Constriction::new(config.robot, gap)?;
                config.start = c.start();
                config.sources = vec![c.target()];
                config.success_radius = c.radius();
                Some(c)
            }
            None => None,
        };
        let concentration = Concentration {
            sources: config.sources.clone(),
            grid: channel.as_ref().map(Constriction::field),
        };
        concentration.validate()?;
        ensure_finite("start", &[config.start[0], config.start[1], config.heading])?;
        crate::error::ensure_bounded("start", &config.start, crate::error::MAX_COORDINATE)?;
        crate::error::ensure_bounded("heading", &[config.heading], crate::dynamics::MAX_ANGLE)?;
        if !(config.success_radius.is_finite() && config.success_radius > 0.0) {
            return Err(Error::invalid("success_radius must be > 0"));
        }
        let mut swimmer = Swimmer::new(sc)?;
        swimmer.place(config.start, config.heading);
        swimmer.set_walls(channel.map(|c| c.walls()));
        let n = config.hinges;
        let mut sim = Simulation {
            swimmer,
            concentration,
            controller: Controller::Held,
            action: vec![0.0; n],
            scratch: vec![0.0; n],
            history: Default::default(),
            nodes_buf: Vec::new(),
            success: false,
            config: config.clone(),
        };
        sim.set_driver(config.driver)?;
        sim.record();
        Ok(sim)
    }

    /// The scene as configured (parameters changed live are reflected).
    pub fn config(&self) -> &SceneConfig {
        &self.config
    }

    /// The swimmer.
    pub fn swimmer(&self) -> &Swimmer {
        &self.swimmer
    }

    /// The concentration field.
    pub fn concentration(&self) -> &Concentration {
        &self.concentration
    }

    /// Replaces the driver.
    pub fn set_driver(&mut self, driver: DriverConfig) -> Result<()> {
        let n = self.config.hinges;
        let topology = self.config.robot;
        let low_policy = |p: Policy| -> Result<Controller> {
            if p.observation_size() != n || p.action_space() != ActionSpace::Continuous(n) {
                return Err(Error::invalid(format!(
                    "the policy expects {} joint angles and {:?}; this robot has {n} hinges",
                    p.observation_size(),
                    p.action_space()
                )));
            }
            let observed = match topology {
                Topology::Ameboid => crate::control::primitives::policy_ring_box(&p)?.angle_box(),
                Topology::Flagellar => AngleBox::Symmetric,
            };
            Ok(Controller::Low(Box::new(p), observed))
        };
        let controller = match &driver {
            DriverConfig::Idle => {
                self.action.fill(0.0);
                Controller::Held
            }
            DriverConfig::Action(a) => {
                self.swimmer.robot().check_angles("action", a)?;
                self.action.copy_from_slice(a);
                Controller::Held
            }
            DriverConfig::Gait(name) => {
                if topology != Topology::Flagellar {
                    return Err(Error::invalid(
                        "prescribed gaits are defined for the flagellar robot only",
                    ));
                }
                Controller::Gait(Gait::parse(name, n, None)?)
            }
            DriverConfig::Primitive(name) => {
                let lib = pretrained::library(topology, n)?;
                let k = lib.find(name)?;
                Controller::Primitive(Box::new(lib), k)
            }
            DriverConfig::Policy(name) => low_policy(pretrained::load(name)?)?,
            DriverConfig::PolicyJson(v) => low_policy(Policy::from_json(&v.to_string())?)?,
            DriverConfig::Chemotaxis(name) => {
                let policy = match name.as_str() {
                    "coarse" => None,
                    _ => Some(pretrained::load(name)?),
                };
                self.chemotaxis_controller(policy, &format!("\"{name}\""))?
            }
            DriverConfig::ChemotaxisJson(v) => {
                let p = Policy::from_json(&v.to_string())?;
                self.chemotaxis_controller(Some(p), "the imported policy")?
            }
        };
        let at_bound = controller.at_bound()?;
        self.swimmer.set_box(
            self.config.default_box(controller.ring_box()),
            controller.box_scale()?,
        )?;
        self.swimmer.set_at_bound(at_bound);
        self.controller = controller;
        self.config.driver = driver;
        Ok(())
    }

    /// The chemotaxis controller over the shipped primitives with an optional higher-level policy
    /// (`what` names it in errors), seeded by the scene.
    fn chemotaxis_controller(&self, policy: Option<Policy>, what: &str) -> Result<Controller> {
        let robot = self.config.robot;
        let mut c = HighController::new(
            pretrained::library(robot, self.config.hinges)?,
            self.swimmer.robot().nodes(),
            HighController::default_interval(robot),
            self.config.seed.unwrap_or(1),
        )?;
        c.set_policy(policy, what)?;
        Ok(Controller::Chemotaxis(Box::new(c)))
    }

    /// Parses a JSON driver (e.g. `{"gait":"sine"}`, `{"action":[...]}`, `"idle"`) and sets it.
    pub fn set_driver_json(&mut self, json: &str) -> Result<()> {
        let d: DriverConfig =
            serde_json::from_str(json).map_err(|e| Error::Parse(format!("driver: {e}")))?;
        self.set_driver(d)
    }

    /// Switches to a held manual action (finite numbers, one per hinge: a non-finite entry is
    /// named before a wrong length).
    pub fn set_action(&mut self, a: &[f64]) -> Result<()> {
        ensure_finite("action", a)?;
        self.set_driver(DriverConfig::Action(a.to_vec()))
    }

    /// [`Simulation::step`] for a call that blocks its caller: `n` must be in
    /// `[1, MAX_STEPS_PER_CALL]`, else nothing is stepped and the error says so.
    pub fn step_checked(&mut self, n: usize) -> Result<()> {
        if n == 0 || n > MAX_STEPS_PER_CALL {
            return Err(Error::refused(format!(
                "step(n): n must be an integer in [1, {MAX_STEPS_PER_CALL}] (got {n}): at most {MAX_STEPS_PER_CALL} steps per call; call it repeatedly"
            )));
        }
        self.step(n)
    }

    /// Advances `n` control steps under the current driver.
    pub fn step(&mut self, n: usize) -> Result<()> {
        for _ in 0..n {
            let theta = &self.swimmer.state().theta;
            match &mut self.controller {
                Controller::Held => {}
                Controller::Gait(g) => {
                    let t = self.swimmer.state().time;
                    g.held_action(
                        t,
                        self.config.dt,
                        theta,
                        &mut self.action,
                        &mut self.scratch,
                    );
                }
                Controller::Low(p, observed) => {
                    crate::robot::observe(*observed, theta, &mut self.scratch);
                    p.act_deterministic(&self.scratch, &mut self.action)
                }
                Controller::Primitive(lib, k) => lib.act(*k, theta, &mut self.action),
                Controller::Chemotaxis(c) => {
                    c.act(&mut self.swimmer, &self.concentration, &mut self.action)
                }
            }
            self.swimmer.step(&self.action)?;
            self.record();
        }
        Ok(())
    }

    fn record(&mut self) {
        let (c, _) = self.swimmer.centroid_and_heading();
        let t = self.swimmer.state().time;
        self.history.push_back((c, t));
        if self.history.len() > SPEED_WINDOW + 1 {
            self.history.pop_front();
        }
        if let Some(d) = self.distance_to_target_at(c) {
            if d < self.config.success_radius {
                self.success = true;
            }
        }
    }

    fn distance_to_target_at(&self, c: [f64; 2]) -> Option<f64> {
        self.concentration.sources.first().map(|s| {
            let p = s.position_at(self.swimmer.state().time);
            ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)).sqrt()
        })
    }

    /// Node positions, flat `x0, y0, x1, y1, ...`.
    pub fn nodes(&mut self, out: &mut Vec<f64>) {
        self.swimmer.node_positions(&mut self.nodes_buf);
        out.clear();
        out.extend(self.nodes_buf.iter().flat_map(|p| [p[0], p[1]]));
    }

    /// Pressure at every node, averaged over the last control step.
    pub fn node_pressures(&self) -> &[f64] {
        self.swimmer.node_pressures()
    }

    /// Concentration at every node now.
    pub fn node_concentrations(&mut self, out: &mut Vec<f64>) {
        self.swimmer.node_positions(&mut self.nodes_buf);
        let t = self.swimmer.state().time;
        out.clear();
        out.extend(self.nodes_buf.iter().map(|p| self.concentration.at(*p, t)));
    }

    /// Live metrics.
    pub fn metrics(&mut self) -> Metrics {
        let (c, h) = self.swimmer.centroid_and_heading();
        let speed = match (self.history.front(), self.history.back()) {
            (Some(a), Some(b)) if b.1 > a.1 => {
                ((b.0[0] - a.0[0]).powi(2) + (b.0[1] - a.0[1]).powi(2)).sqrt() / (b.1 - a.1)
            }
            _ => 0.0,
        };
        let (steps, rejected) = self.swimmer.step_counts();
        Metrics {
            time: self.swimmer.state().time,
            centroid: c,
            heading: h,
            speed,
            distance_to_target: self.distance_to_target_at(c),
            success: self.success,
            steps,
            rejected_steps: rejected,
        }
    }

    /// Sources now: `[x, y, strength]`.
    pub fn sources(&self) -> Vec<[f64; 3]> {
        let t = self.swimmer.state().time;
        self.concentration
            .sources
            .iter()
            .map(|s| {
                let p = s.position_at(t);
                [p[0], p[1], s.strength]
            })
            .collect()
    }

    /// Moves source `index` (a moving source's path is re-centred so that it passes through `(x, y)` now)
    /// and sets its strength.
    pub fn set_source(&mut self, index: usize, x: f64, y: f64, strength: f64) -> Result<()> {
        ensure_finite("source", &[x, y, strength])?;
        crate::error::ensure_bounded("source position", &[x, y], crate::error::MAX_COORDINATE)?;
        crate::error::ensure_bounded(
            "source strength",
            &[strength],
            crate::field::concentration::MAX_SOURCE_STRENGTH,
        )?;
        let t = self.swimmer.state().time;
        let count = self.concentration.sources.len();
        let s = self.concentration.sources.get_mut(index).ok_or_else(|| {
            Error::invalid(format!(
                "source index {index} out of range (scene has {count})"
            ))
        })?;
        let now = s.position_at(t);
        let (dx, dy) = (x - now[0], y - now[1]);
        s.position = [s.position[0] + dx, s.position[1] + dy];
        match &mut s.path {
            SourcePath::Static => {}
            SourcePath::Circle { center, .. } | SourcePath::FigureEight { center, .. } => {
                center[0] += dx;
                center[1] += dy;
            }
        }
        s.strength = strength;
        self.config.sources = self.concentration.sources.clone();
        Ok(())
    }

    /// Sets a live parameter: `"qd"` (strength of the disturbing source, the second one), `"uv"` (vortex
    /// strength), `"us"` (speed of the moving target).
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<()> {
        ensure_finite(name, &[value])?;
        match name {
            "qd" => {
                crate::error::ensure_bounded(
                    name,
                    &[value],
                    crate::field::concentration::MAX_SOURCE_STRENGTH,
                )?;
                let s =
                    self.concentration.sources.get_mut(1).ok_or_else(|| {
                        Error::invalid("this scene has no disturbing source (qd)")
                    })?;
                s.strength = value;
            }
            "uv" => {
                let cell = match self.config.flow {
                    BackgroundFlow::CellularVortex { cell, .. } => cell,
                    BackgroundFlow::None => 1.0,
                };
                let f = BackgroundFlow::cellular_vortex(value, cell)?;
                self.swimmer.set_flow(f)?;
                self.config.flow = f;
            }
            "gap" => {
                if self.config.constriction.is_none() {
                    return Err(Error::invalid("this scene has no constriction (gap)"));
                }
                let c = Constriction::new(self.config.robot, value)?;
                self.swimmer.set_walls(Some(c.walls()));
                self.concentration.grid = Some(c.field());
                self.config.constriction = Some(value);
            }
            "us" => {
                let t = self.swimmer.state().time;
                let s = self
                    .concentration
                    .sources
                    .get_mut(0)
                    .ok_or_else(|| Error::invalid("this scene has no target source (us)"))?;
                let now = s.position_at(t);
                match &mut s.path {
                    SourcePath::Circle { speed, .. } | SourcePath::FigureEight { speed, .. } => {
                        crate::error::ensure_bounded(
                            "us",
                            &[value],
                            crate::field::concentration::MAX_SOURCE_SPEED,
                        )?;
                        *speed = value
                    }
                    SourcePath::Static => {
                        return Err(Error::invalid(
                            "the target does not move in this scene (us)",
                        ))
                    }
                }
                // keep the source where it is: shift the phase by re-centring the path
                let later = s.position_at(t);
                if let SourcePath::Circle { center, .. } | SourcePath::FigureEight { center, .. } =
                    &mut s.path
                {
                    center[0] += now[0] - later[0];
                    center[1] += now[1] - later[1];
                }
            }
            other => {
                return Err(Error::invalid(format!(
                    "unknown parameter \"{other}\" (expected \"qd\", \"uv\", \"us\" or \"gap\")"
                )))
            }
        }
        self.config.sources = self.concentration.sources.clone();
        Ok(())
    }

    /// Concentration on an `nx x ny` grid over `[x0, x1] x [y0, y1]`, row-major from `y0`.
    #[allow(clippy::too_many_arguments)]
    pub fn sample_concentration(
        &self,
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
        nx: usize,
        ny: usize,
        out: &mut Vec<f64>,
    ) {
        let t = self.swimmer.state().time;
        sample_grid(x0, y0, x1, y1, nx, ny, out, |p, out| {
            out.push(self.concentration.at(p, t))
        });
    }

    /// `field` on a grid checked by [`check_grid`] first ([`Simulation::sample_concentration`],
    /// [`Simulation::sample_vorticity`]).
    #[allow(clippy::too_many_arguments)]
    pub fn sample_checked(
        &self,
        field: SampledField,
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
        nx: usize,
        ny: usize,
        out: &mut Vec<f64>,
    ) -> Result<()> {
        check_grid(x0, y0, x1, y1, nx, ny)?;
        match field {
            SampledField::Concentration => self.sample_concentration(x0, y0, x1, y1, nx, ny, out),
            SampledField::Vorticity => self.sample_vorticity(x0, y0, x1, y1, nx, ny, out),
        }
        Ok(())
    }

    /// Background velocity on a grid, interleaved `u, v` (see [`Simulation::sample_concentration`]).
    #[allow(clippy::too_many_arguments)]
    pub fn sample_velocity(
        &self,
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
        nx: usize,
        ny: usize,
        out: &mut Vec<f64>,
    ) {
        let f = self.config.flow;
        // one flow evaluation per point, pushed as (u, v)
        sample_grid(x0, y0, x1, y1, nx, ny, out, |p, out| {
            out.extend(f.velocity(p))
        });
    }

    /// Background vorticity on a grid (see [`Simulation::sample_concentration`]).
    #[allow(clippy::too_many_arguments)]
    pub fn sample_vorticity(
        &self,
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
        nx: usize,
        ny: usize,
        out: &mut Vec<f64>,
    ) {
        let f = self.config.flow;
        sample_grid(x0, y0, x1, y1, nx, ny, out, |p, out| {
            out.push(f.vorticity(p))
        });
    }

    /// Wall polylines to draw (empty in free space; the channel: top wall, then the bumped bottom).
    pub fn walls(&self) -> Vec<Vec<[f64; 2]>> {
        self.swimmer
            .walls()
            .map(|w| w.geometry().polylines())
            .unwrap_or_default()
    }
}

/// Errors unless the corners of a sampled grid are finite and `nx`, `ny` in `[1, MAX_GRID_SIDE]`
/// (the unchecked samplers clamp the counts instead).
pub fn check_grid(x0: f64, y0: f64, x1: f64, y1: f64, nx: usize, ny: usize) -> Result<()> {
    if ![x0, y0, x1, y1].iter().all(|v| v.is_finite()) {
        return Err(Error::refused(
            "sample grid: the corners must be finite numbers",
        ));
    }
    if !(1..=MAX_GRID_SIDE).contains(&nx) || !(1..=MAX_GRID_SIDE).contains(&ny) {
        return Err(Error::refused(format!(
            "sample grid: nx and ny must be integers in [1, {MAX_GRID_SIDE}] (got {nx} x {ny})"
        )));
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn sample_grid(
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
    nx: usize,
    ny: usize,
    out: &mut Vec<f64>,
    f: impl Fn([f64; 2], &mut Vec<f64>),
) {
    out.clear();
    let (nx, ny) = (nx.clamp(1, MAX_GRID_SIDE), ny.clamp(1, MAX_GRID_SIDE));
    for j in 0..ny {
        let y = if ny > 1 {
            y0 + (y1 - y0) * j as f64 / (ny - 1) as f64
        } else {
            y0
        };
        for i in 0..nx {
            let x = if nx > 1 {
                x0 + (x1 - x0) * i as f64 / (nx - 1) as f64
            } else {
                x0
            };
            f([x, y], out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_defaults_are_the_default_impl() {
        let minimal = SceneConfig::from_json(r#"{"robot": "flagellar", "hinges": 9}"#).unwrap();
        assert_eq!(minimal, SceneConfig::default());
        let ring = SceneConfig::from_json(r#"{"robot": "ameboid", "hinges": 20}"#).unwrap();
        assert_eq!(ring, SceneConfig::free(Topology::Ameboid, 20));
        assert_eq!(
            ring.dt,
            SwimmerConfig::new(Robot::new(Topology::Ameboid, 20, AngleBox::Symmetric).unwrap()).dt
        );
        assert_eq!(ring.success_radius, HighEnvConfig::default().success_radius);
    }

    #[test]
    fn overrides_merge_into_the_scene_and_a_driver_replaces_it_whole() {
        let base = SceneConfig {
            driver: DriverConfig::Policy("flagellar9-propel".into()),
            ..SceneConfig::default()
        };
        let c = base
            .clone()
            .with_overrides(serde_json::json!({"dt": 0.1, "driver": {"gait": "sine"}}))
            .unwrap();
        assert_eq!(c.dt, 0.1);
        assert_eq!(c.driver, DriverConfig::Gait("sine".into()));
        assert_eq!(c.hinges, base.hinges);
        assert_eq!(
            base.clone()
                .with_overrides(serde_json::Value::Null)
                .unwrap(),
            base
        );
        let e = base
            .clone()
            .with_overrides(serde_json::json!([1, 2]))
            .unwrap_err();
        assert_eq!(e.to_string(), "invalid overrides: expected an object");
        let e = base
            .clone()
            .with_overrides(serde_json::json!({"wall_stroke": "stiff"}))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("invalid scene config: ") && e.contains("stiff") && e.contains("rigid"),
            "{e}"
        );
        let e = SceneConfig::from_value(serde_json::json!({"robot": "flagellar"}))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("invalid scene config: ") && e.contains("hinges"),
            "{e}"
        );
    }

    #[test]
    fn a_scene_without_a_seed_takes_the_drawn_one() {
        let drawn = SceneConfig::default().or_seed(|| Ok(42)).unwrap();
        assert_eq!(drawn.seed, Some(42));
        let own = SceneConfig {
            seed: Some(7),
            ..SceneConfig::default()
        };
        let kept = own
            .or_seed(|| panic!("a seeded scene draws nothing"))
            .unwrap();
        assert_eq!(kept.seed, Some(7));
        let e = SceneConfig::default()
            .or_seed(|| Err(Error::refused("no entropy")))
            .unwrap_err();
        assert_eq!(e.to_string(), "no entropy");
    }

    #[test]
    fn checked_calls_refuse_what_the_unchecked_ones_would_clamp() {
        let mut sim = Simulation::new(SceneConfig::free(Topology::Flagellar, 3)).unwrap();
        for n in [0, MAX_STEPS_PER_CALL + 1] {
            let e = sim.step_checked(n).unwrap_err().to_string();
            assert!(
                e.starts_with(&format!(
                    "step(n): n must be an integer in [1, 10000] (got {n})"
                )),
                "{e}"
            );
        }
        assert_eq!(sim.swimmer().state().time, 0.0, "nothing was stepped");
        sim.step_checked(2).unwrap();
        assert!(sim.swimmer().state().time > 0.0);
        let mut out = Vec::new();
        let (c, v) = (SampledField::Concentration, SampledField::Vorticity);
        sim.sample_checked(c, -1.0, -1.0, 1.0, 1.0, 4, 3, &mut out)
            .unwrap();
        let mut direct = Vec::new();
        sim.sample_concentration(-1.0, -1.0, 1.0, 1.0, 4, 3, &mut direct);
        assert_eq!(out, direct);
        sim.sample_checked(v, -1.0, -1.0, 1.0, 1.0, 2, 2, &mut out)
            .unwrap();
        assert_eq!(out.len(), 4);
        let e = sim
            .sample_checked(v, 0.0, 0.0, 1.0, 1.0, 0, 1, &mut out)
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "sample grid: nx and ny must be integers in [1, 1024] (got 0 x 1)"
        );
        let e = sim
            .sample_checked(c, f64::NAN, 0.0, 1.0, 1.0, 2, 2, &mut out)
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "sample grid: the corners must be finite numbers"
        );
        assert!(check_grid(0.0, 0.0, 1.0, 1.0, MAX_GRID_SIDE, 1).is_ok());
        assert!(check_grid(0.0, 0.0, 1.0, 1.0, 1, MAX_GRID_SIDE + 1).is_err());
        assert!(check_grid(0.0, 0.0, f64::INFINITY, 1.0, 1, 1).is_err());
        // an action: a non-finite entry is named first, then the length
        let e = sim.set_action(&[f64::NAN]).unwrap_err().to_string();
        assert!(e.contains("action[0] is NaN"), "{e}");
        let e = sim.set_action(&[0.0]).unwrap_err().to_string();
        assert!(
            e.contains("action has 1 entries but the robot has 3 hinges"),
            "{e}"
        );
    }
}
