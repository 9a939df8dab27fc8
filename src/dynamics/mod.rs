//! Time integration of a swimmer: one control step of `dt` with the action held.
//!
//! Two integrators:
//! - [`Integrator::Midpoint`], the reference RK2 midpoint rule with substeps (the authors' scheme). It
//!   handles everything: background flows, and anything else that makes the motion depend on where
//!   the body is.
//! - [`Integrator::Gauss`], for free space and background flows. In free space the body-frame
//!   velocity depends on the shape path only,
//!   which is known before any solve (linear in time for the chain, a cheap shape ODE for the ring), so
//!   the body-frame velocity is sampled at `K` Gauss nodes of the step and the rigid motion is integrated
//!   from its Lagrange interpolant with a finer Gauss rule (the heading exactly, the position by
//!   quadrature). `K = 3` matches RK2 with 40 substeps to better than 1e-7 per step at 3 solves instead
//!   of 80 (test `gauss_matches_midpoint`). In a background flow the velocity also depends on the
//!   pose, which a Picard iteration predicts at the samples; the flow only changes the right-hand
//!   side, so each sample is factorised once in the body frame and every pass is a back-substitution
//!   (the cost of a free-space step; test `gauss_in_flow_matches_midpoint`). With walls the frame is
//!   fixed and each pass is a full solve: two passes, or three where the first two say the pose
//!   error left would exceed [`PICARD_TOLERANCE`]. The Gauss scheme runs with walls wherever the
//!   steric force cannot reach the body within the step (far from the walls, and near them where every
//!   sampled shape is farther than the force's cutoff plus [`WALL_MAX_SHIFT`]); within its reach, the
//!   stiff force is integrated on RK2 midpoint substeps and the wall ladder (test
//!   `gauss_steps_with_walls_match_fine_midpoint`), except where the shape is held (a stalled, null
//!   or rejected step): the rigid velocity is then the mobility times the steric force, and three
//!   solves give the mobility and its change along the way while the stiff force is integrated on
//!   steric evaluations alone (`Swimmer::integrate_held`, test `held_steps_match_fine_midpoint`);
//!   a stroke retried after the first rung overshot is split the same way, the mobility and the
//!   rest of the velocity sampled by seven solves along the step (`Swimmer::integrate_split`, test
//!   `split_steps_match_fine_midpoint`).
//!
//! A step whose end shape is inadmissible is replaced by the null action (`Omega = 0`); in free space
//! the body then does not move at all, in a background flow it is carried rigidly.

use crate::error::{Error, Result, MAX_COORDINATE};
use crate::field::BackgroundFlow;
use crate::quadrature::StepRule;
use crate::robot::{ring, AngleBox, Robot, Stops, Topology};
use crate::stokes::{Discretization, LinkBody, StokesSolver, Walls};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

mod contact;
mod guard;
mod integrate;
mod options;

pub use options::{
    AtBound, Integrator, WallStroke, FLOW_PASSES, HOLD_HALVINGS, HOLD_MAX_PAIRS, PICARD_TOLERANCE,
    RIGID_WALL_LADDER, WALL_LADDER, WALL_MAX_SHIFT, WALL_MIN_CLEARANCE, WALL_PASSES, WALL_SUBSTEPS,
    WALL_SUBSTEPS_FINEST,
};

/// A prescribed shape path: `shape(t, theta, rates)` writes the joint angles and hinge rates at time `t`.
pub type ShapePath<'a> = dyn Fn(f64, &mut [f64], &mut [f64]) + 'a;
/// The kinematic state of a swimmer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwimmerState {
    /// Position of node `X_0`.
    pub origin: [f64; 2],
    /// Frame angle: `psi_0` (chain) or `phi` (ring).
    pub angle: f64,
    /// Joint angles `theta`.
    pub theta: Vec<f64>,
    /// Time.
    pub time: f64,
}

/// Largest frame angle (rad) a restored state may have (a heading that turned for ages is still
/// far below it).
pub const MAX_ANGLE: f64 = 1e9;
/// Largest time a restored state may have.
pub const MAX_TIME: f64 = 1e12;

/// What one control step did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// The requested action was inadmissible and the null action was applied instead.
    pub rejected: bool,
    /// Hinges held at their stops this step ([`AtBound::Hold`]; 0 with [`AtBound::Reject`]).
    pub held: usize,
    /// Near the walls: the stroke did not fit and was done slowed or not at all (the step ended on a
    /// rung of the wall ladder whose rate scale is below 1). Always false far from the walls.
    pub stalled: bool,
}

/// The control step `dt` of docs/model.md (the default of [`SwimmerConfig::new`] and of a scene).
pub const DEFAULT_DT: f64 = 0.2;

/// Settings of a swimmer simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwimmerConfig {
    /// The robot.
    pub robot: Robot,
    /// The Stokes discretisation.
    pub discretization: Discretization,
    /// Control step `dt` (action held).
    pub dt: f64,
    /// The integrator.
    pub integrator: Integrator,
    /// Background flow.
    pub flow: BackgroundFlow,
    /// How the stroke meets the walls (only used with walls).
    #[serde(default)]
    pub wall_stroke: WallStroke,
    /// What a step that would take a hinge out of its box does (missing: [`AtBound::Reject`]).
    #[serde(default, skip_serializing_if = "AtBound::is_default")]
    pub at_bound: AtBound,
}

impl SwimmerConfig {
    /// Defaults of docs/model.md: `dt = 0.2` ([`DEFAULT_DT`]), `eps = 0.0025`, chain `n_f = 4`, ring `n_f = 2`, `n_q` with
    /// spacing at most `eps`, Gauss integrator with 3 samples, quiescent fluid, rigid stroke at
    /// walls.
    pub fn new(robot: Robot) -> Self {
        let nf = match robot.topology {
            Topology::Flagellar => 4,
            Topology::Ameboid => 2,
        };
        SwimmerConfig {
            robot,
            discretization: Discretization::default_for(robot.links(), nf),
            dt: DEFAULT_DT,
            integrator: Integrator::default(),
            flow: BackgroundFlow::None,
            wall_stroke: WallStroke::default(),
            at_bound: AtBound::default(),
        }
    }

    /// This config with the discretisation's point layout and, when given, its point counts per
    /// link (`n_f` alone takes its default `n_q`; [`Discretization::with_overrides`]), checked: how
    /// the configs of the environments and trials choose a discretisation (the authors' is
    /// `nodes` with 4 / 8).
    pub fn with_points(
        mut self,
        layout: crate::stokes::PointLayout,
        nf: Option<usize>,
        nq: Option<usize>,
    ) -> Result<Self> {
        let links = self.robot.links();
        self.discretization =
            self.discretization
                .with_overrides(links, nf, nq, None, Some(layout))?;
        Ok(self)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        Robot::new(self.robot.topology, self.robot.hinges, self.robot.angle_box)?
            .with_box_scale(self.robot.box_scale)?;
        self.discretization.validate(self.robot.links())?;
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= 10.0) {
            return Err(Error::invalid(format!(
                "dt must be in (0, 10] (got {})",
                self.dt
            )));
        }
        match self.integrator {
            Integrator::Gauss { samples } if !(1..=8).contains(&samples) => {
                return Err(Error::invalid(format!(
                    "gauss samples must be 1..=8 (got {samples})"
                )))
            }
            Integrator::Midpoint { substeps } if !(1..=10_000).contains(&substeps) => {
                return Err(Error::invalid(format!(
                    "midpoint substeps must be 1..=10000 (got {substeps})"
                )))
            }
            _ => {}
        }
        self.flow.validate()
    }
}

/// A swimmer: robot, state, solver and scratch buffers (no allocation per step).
#[derive(Debug, Clone)]
pub struct Swimmer {
    config: SwimmerConfig,
    solver: StokesSolver,
    rule: StepRule,
    state: SwimmerState,
    body: LinkBody,
    psi: Vec<f64>,
    nodes: Vec<[f64; 2]>,
    rates: Vec<f64>,
    action: Vec<f64>,
    theta_end: Vec<f64>,
    node_theta: Vec<f64>,
    node_rates: Vec<f64>,
    samples_v: Vec<[f64; 3]>,
    prev_v: Vec<[f64; 3]>,
    mid_a: Vec<f64>,
    rk: Vec<f64>,
    mid_b: Vec<f64>,
    pressure: Vec<f64>,
    pressure_acc: Vec<f64>,
    steps: u64,
    rejected: u64,
    /// Retries of near-wall steps (finer substeps or stalled hinges).
    refined: u64,
    /// The wall-ladder rung the last near-wall step was taken on: a stalled motor recovers one
    /// rung per step, so the next step starts one rung lower (0 far from the walls).
    stall: usize,
    /// The clamped action of the current step, before any stall scaling.
    action_full: Vec<f64>,
    /// The joint angles before the current step (to undo a step whose result is not finite).
    theta_before: Vec<f64>,
    /// What holds still this step ([`AtBound::Hold`]: hinges at their stops, ring vertex pairs).
    stops: Stops,
    walls: Option<Arc<Walls>>,
    /// One solver per Gauss sample, each keeping its body-frame factorisation (flows without walls).
    sample_solvers: Vec<StokesSolver>,
    /// A split contact step's shape path (joint angles) on its RK4 grid.
    contact_theta: Vec<f64>,
    /// A split contact step's node pressures at its three solves.
    contact_pressure: Vec<f64>,
}

impl Swimmer {
    /// A swimmer with `X_0` at the origin, frame angle 0 and all joint angles 0 (ring: regular polygon).
    pub fn new(config: SwimmerConfig) -> Result<Self> {
        config.validate()?;
        let r = config.robot;
        let n = r.hinges;
        let samples = match config.integrator {
            Integrator::Gauss { samples } => samples,
            Integrator::Midpoint { .. } => 1,
        };
        Ok(Swimmer {
            solver: StokesSolver::new(r.links(), config.discretization)?,
            rule: StepRule::new(samples, 12),
            state: SwimmerState {
                origin: [0.0, 0.0],
                angle: 0.0,
                theta: vec![0.0; n],
                time: 0.0,
            },
            body: LinkBody::default(),
            psi: vec![0.0; r.links()],
            nodes: Vec::with_capacity(r.links() + 2),
            rates: vec![0.0; n],
            action: vec![0.0; n],
            theta_end: vec![0.0; n],
            node_theta: vec![0.0; n * samples],
            node_rates: vec![0.0; n * samples],
            samples_v: vec![[0.0; 3]; samples],
            prev_v: vec![[0.0; 3]; samples],
            mid_a: vec![0.0; n],
            rk: vec![0.0; 5 * n],
            mid_b: vec![0.0; n],
            pressure: vec![0.0; r.nodes()],
            pressure_acc: vec![0.0; r.nodes()],
            steps: 0,
            rejected: 0,
            refined: 0,
            stall: 0,
            action_full: vec![0.0; n],
            theta_before: vec![0.0; n],
            stops: Stops::hinges(vec![false; n]),
            walls: None,
            sample_solvers: Vec::new(),
            contact_theta: Vec::new(),
            contact_pressure: Vec::new(),
            config,
        })
    }

    /// Puts fixed no-slip walls (with steric repulsion) around the swimmer, or removes them. With walls
    /// and the Gauss integrator, a step that starts farther than `max(0.1 H, 2 cutoff)` from the walls
    /// uses the flow-style Gauss scheme (position-dependent, 2-3 Picard passes; no steric force
    /// there), and so does a nearer step whose sampled shapes all stay farther than the steric
    /// cutoff plus [`WALL_MAX_SHIFT`] (redone on substeps if it ends within the cutoff after all); a
    /// step within the steric force's reach uses RK2 midpoint with [`WALL_SUBSTEPS`] substeps (a
    /// configured midpoint integrator is always used as configured). A step that would bring a body point nearer a wall than
    /// [`WALL_MIN_CLEARANCE`], or moves the centroid by more than [`WALL_MAX_SHIFT`], climbs the
    /// wall ladder of the configured [`WallStroke`] ([`RIGID_WALL_LADDER`] by default: the full
    /// stroke on 4x finer substeps or none, stalled on 20 then 80 substeps; [`WALL_LADDER`]: 4x finer
    /// midpoint substeps, then the hinge rates scaled by 1/2, 1/4 and 0, the hinges stalling where
    /// the shape does not fit, then 80 substeps stalled; a stalled rung below the last takes the
    /// three-solve held-shape step instead of its substeps, a finer rung whose hinges move the
    /// seven-solve split step), and is undone
    /// (reported as rejected) if even that cannot keep it off the walls: the robot never passes
    /// through a wall. A body that starts a step nearer than [`WALL_MIN_CLEARANCE`] (placed or
    /// restored there) is first translated off the walls. A stalled motor recovers one rung per
    /// step: the next step near the walls starts one rung below the last (so a robot pressed into a
    /// gap pays for two attempts per step, not four or six).
    pub fn set_walls(&mut self, walls: Option<Arc<Walls>>) {
        self.walls = walls;
        self.stall = 0;
    }

    /// The walls, if any.
    pub fn walls(&self) -> Option<&Walls> {
        self.walls.as_deref()
    }

    /// The configuration.
    pub fn config(&self) -> &SwimmerConfig {
        &self.config
    }

    /// Sets what a step does at the box limit (a policy trained with [`AtBound::Hold`] runs so).
    pub fn set_at_bound(&mut self, at_bound: AtBound) {
        self.config.at_bound = at_bound;
    }

    /// Runs the robot in another admissible box (the ring's hinge or link box, as the policy
    /// driving it was trained in). Refused, with the state kept, when the current shape is outside
    /// the new box: the robot is never left in an inadmissible state.
    pub fn set_angle_box(&mut self, angle_box: AngleBox) -> Result<()> {
        self.set_box(angle_box, self.config.robot.box_scale)
    }

    /// [`Swimmer::set_angle_box`] with the chain's box scale too ([`Robot::with_box_scale`]).
    pub fn set_box(&mut self, angle_box: AngleBox, box_scale: f64) -> Result<()> {
        let r = self.config.robot;
        if r.angle_box == angle_box && r.box_scale == box_scale {
            return Ok(());
        }
        let robot = r.with_box(angle_box)?.with_box_scale(box_scale)?;
        if !robot.is_admissible(&self.state.theta, &mut self.psi, &mut self.nodes) {
            return Err(Error::invalid(format!(
                "the robot's shape is outside the {angle_box:?} box (reset the scene, or keep its box)"
            )));
        }
        self.config.robot = robot;
        Ok(())
    }

    /// Sets how the stroke meets the walls; the next near-wall step starts on the first rung.
    pub fn set_wall_stroke(&mut self, stroke: WallStroke) {
        self.config.wall_stroke = stroke;
        self.stall = 0;
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.config.robot
    }

    /// The state.
    pub fn state(&self) -> &SwimmerState {
        &self.state
    }

    /// Replaces the background flow (e.g. a live slider in the demo).
    pub fn set_flow(&mut self, flow: BackgroundFlow) -> Result<()> {
        flow.validate()?;
        self.config.flow = flow;
        Ok(())
    }

    /// Replaces the state, checking lengths, finiteness and admissibility (ring: re-closed first).
    pub fn set_state(&mut self, mut state: SwimmerState) -> Result<()> {
        let r = self.config.robot;
        r.check_angles("theta", &state.theta)?;
        crate::error::ensure_finite(
            "state",
            &[state.origin[0], state.origin[1], state.angle, state.time],
        )?;
        crate::error::ensure_bounded("state.origin", &state.origin, MAX_COORDINATE)?;
        crate::error::ensure_bounded("state.angle", &[state.angle], MAX_ANGLE)?;
        crate::error::ensure_bounded("state.time", &[state.time], MAX_TIME)?;
        if r.topology == Topology::Ameboid {
            ring::close(&mut state.theta);
        }
        if !r.is_admissible(&state.theta, &mut self.psi, &mut self.nodes) {
            return Err(Error::invalid("the joint angles are outside the admissible set (box, crossing links or vertex spacing)"));
        }
        self.state = state;
        self.stall = 0;
        Ok(())
    }

    /// Moves the body rigidly by `d` without any physics or change of state otherwise (the stall
    /// rung is kept): for settings that do not change under the move, such as a straight channel
    /// whose walls are much longer than the robot.
    pub fn shift(&mut self, d: [f64; 2]) {
        self.state.origin[0] += d[0];
        self.state.origin[1] += d[1];
    }

    /// Places the swimmer so that its centroid is at `centroid` and its heading is `heading`.
    pub fn place(&mut self, centroid: [f64; 2], heading: f64) {
        let (_, h) = self.centroid_and_heading();
        self.state.angle += heading - h;
        let (c, _) = self.centroid_and_heading();
        self.state.origin[0] += centroid[0] - c[0];
        self.state.origin[1] += centroid[1] - c[1];
    }

    /// Number of control steps taken and how many were rejected.
    pub fn step_counts(&self) -> (u64, u64) {
        (self.steps, self.rejected)
    }

    /// How many times a step near a wall was redone (with finer substeps or stalled hinges).
    pub fn wall_refinements(&self) -> u64 {
        self.refined
    }

    /// The wall-ladder rung ([`WallStroke::ladder`]) the last step near the walls was taken on (0: a
    /// normal step; compliant: 1 finer substeps, 2-4 hinges stalled to 1/2, 1/4, 0 of their rates; 0
    /// far from the walls).
    pub fn wall_rung(&self) -> usize {
        self.stall
    }

    /// Restores the stall rung of a saved swimmer (a checkpoint: [`Swimmer::set_state`] resets it).
    pub fn set_wall_rung(&mut self, rung: usize) -> Result<()> {
        let ladder = self.config.wall_stroke.ladder();
        if rung >= ladder.len() {
            return Err(Error::invalid(format!(
                "wall_rung {rung}: the {} wall ladder has rungs 0..={}",
                self.config.wall_stroke.name(),
                ladder.len() - 1
            )));
        }
        self.stall = rung;
        Ok(())
    }

    /// Number of Stokes solves so far.
    pub fn solves(&self) -> u64 {
        let kept: u64 = self
            .sample_solvers
            .iter()
            .map(|s| s.counters().solves)
            .sum();
        self.solver.counters().solves + kept
    }

    /// The solver's work counters (solves, wall solves, GMRES iterations).
    pub fn solve_counters(&self) -> crate::stokes::solver::SolveCounters {
        self.solver.counters()
    }

    fn fill_world_body(&mut self) {
        self.config.robot.fill_body(
            self.state.origin,
            self.state.angle,
            &self.state.theta,
            &self.rates,
            &mut self.body,
        );
    }

    /// Centroid (mean link midpoint) and heading (mean link orientation) now.
    pub fn centroid_and_heading(&mut self) -> ([f64; 2], f64) {
        self.rates.fill(0.0);
        self.fill_world_body();
        self.config.robot.centroid_and_heading(&self.body)
    }

    /// Node positions now (chain `X_0 .. X_{N+1}`, ring `X_0 .. X_{N-1}`).
    pub fn node_positions(&mut self, out: &mut Vec<[f64; 2]>) {
        self.rates.fill(0.0);
        self.fill_world_body();
        self.config.robot.body_nodes(&self.body, out);
    }

    /// Pressure at every node averaged over the last control step (zero after a rejected free step).
    pub fn node_pressures(&self) -> &[f64] {
        &self.pressure
    }

    /// Advances one control step holding the action `a in [-1, 1]^N` (clamped), `Omega = B a`.
    /// A step that would leave a number of the state or of the pressures non-finite, or move the
    /// robot beyond `MAX_COORDINATE` (1e6), is undone and fails with an error naming the cause.
    pub fn step(&mut self, action: &[f64]) -> Result<StepReport> {
        let (origin, angle, time) = (self.state.origin, self.state.angle, self.state.time);
        self.theta_before.clear();
        self.theta_before.extend_from_slice(&self.state.theta);
        let report = self.step_unchecked(action)?;
        let s = &self.state;
        let sane = s
            .origin
            .iter()
            .all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE)
            && s.angle.is_finite()
            && s.theta.iter().all(|x| x.is_finite())
            && self.pressure.iter().all(|x| x.is_finite());
        if !sane {
            self.state.origin = origin;
            self.state.angle = angle;
            self.state.time = time;
            self.state.theta.copy_from_slice(&self.theta_before);
            self.pressure.fill(0.0);
            self.steps -= 1;
            self.rejected -= report.rejected as u64;
            return Err(Error::invalid(format!(
                "step at t = {time}: the solve gave a non-finite or runaway state (position beyond \
                 {MAX_COORDINATE:e} L or not a number); the background flow or the time step is too \
                 large for this scene. The step was undone."
            )));
        }
        Ok(report)
    }

    fn step_unchecked(&mut self, action: &[f64]) -> Result<StepReport> {
        let r = self.config.robot;
        r.check_angles("action", action)?;
        for (d, s) in self.action.iter_mut().zip(action) {
            *d = s.clamp(-1.0, 1.0);
        }
        let dt = self.config.dt;
        let k = self.samples_v.len();
        // The shape path is known before any solve: sample it, and check the end state. With
        // `AtBound::Hold`, a hinge the path takes out of the box holds, ring vertices it brings too
        // close keep their distance, and the path is redone.
        self.stops.clear(r.hinges);
        let held = loop {
            self.shape_path();
            if self.config.at_bound == AtBound::Reject {
                break 0;
            }
            let (lo, hi) = r.bounds();
            let mut more = false;
            if r.angle_box == AngleBox::Hinges {
                // the ring's hinge box: a hinge whose angle would leave it keeps its angle
                let (t, n) = (&self.theta_end, r.hinges);
                for i in 0..n {
                    let d = t[i] - t[(i + n - 1) % n];
                    if !(lo..=hi).contains(&d) && !self.stops.angles.contains(&i) {
                        self.stops.angles.push(i);
                        more = true;
                    }
                }
            } else {
                for (h, t) in self.stops.held.iter_mut().zip(&self.theta_end) {
                    if !*h && !(lo..=hi).contains(t) {
                        *h = true;
                        more = true;
                    }
                }
            }
            if !more
                && r.topology == Topology::Ameboid
                && self.stops.pairs.len() < HOLD_MAX_PAIRS
                && !r.is_admissible(&self.theta_end, &mut self.psi, &mut self.nodes)
            {
                more =
                    ring::add_close_pairs(&self.nodes, r.link_length(), &mut self.stops.pairs) > 0;
            }
            if !more {
                break self.stops.held_count();
            }
        };
        let mut rejected = !r.is_admissible(&self.theta_end, &mut self.psi, &mut self.nodes);
        if self.config.at_bound == AtBound::Hold {
            // a shape that would cross itself (or bring two vertices too close): the step is
            // shortened, by halves, before it is given up
            for _ in 0..HOLD_HALVINGS {
                if !rejected {
                    break;
                }
                self.action.iter_mut().for_each(|a| *a *= 0.5);
                self.shape_path();
                rejected = !r.is_admissible(&self.theta_end, &mut self.psi, &mut self.nodes);
            }
        }
        if rejected {
            self.action.fill(0.0);
            self.theta_end.copy_from_slice(&self.state.theta);
            let n = r.hinges;
            for s in 0..k {
                self.node_theta[s * n..(s + 1) * n].copy_from_slice(&self.state.theta);
                self.node_rates[s * n..(s + 1) * n].fill(0.0);
            }
        }
        self.steps += 1;
        let free = self.config.flow.is_none() && self.walls.is_none();
        let far = self.walls.as_deref().map_or(0.0, |w| {
            (0.1 * w.geometry().height).max(2.0 * w.steric.cutoff)
        });
        // the clearance at the start, exact up to `far` (one pass over the guard points serves the
        // floor of this step and the choice of integrator)
        let mut start = self.wall_clearance(far.max(WALL_MIN_CLEARANCE));
        // pose and centroid at the start, to undo or refine a step that meets a wall
        let saved = match self.walls {
            Some(_) => {
                // a body left too close (placed there, or restored from an older checkpoint) is
                // first moved off the walls, as the stiff force would do within a fraction of a step
                let floor = if start >= WALL_MIN_CLEARANCE {
                    WALL_MIN_CLEARANCE
                } else {
                    let c = self.push_off_walls();
                    start = c.min(WALL_MIN_CLEARANCE);
                    if c >= WALL_MIN_CLEARANCE {
                        WALL_MIN_CLEARANCE
                    } else {
                        0.95 * c.max(0.0)
                    }
                };
                Some((
                    self.state.origin,
                    self.state.angle,
                    self.centroid_and_heading().0,
                    floor,
                ))
            }
            None => None,
        };
        // Near the walls but out of the steric force's reach for the whole step (every shape the
        // step samples, placed at the start pose, farther than the cutoff plus the most the rigid
        // motion of a step can bring it nearer), unless a stalled motor is still recovering: the
        // Gauss scheme too. If the step ends within the reach after all, it is redone on substeps.
        let cutoff = self.walls.as_deref().map_or(0.0, |w| w.steric.cutoff);
        let steric_reach = cutoff + WALL_MAX_SHIFT;
        let gauss_near = matches!(self.config.integrator, Integrator::Gauss { .. })
            && saved.is_some()
            && start < far
            && start >= steric_reach
            && self.stall <= 1
            && self.path_clearance(steric_reach) >= steric_reach;
        let integrator = match (self.walls.is_some(), self.config.integrator) {
            // far from the walls (no steric force, smooth wall influence): the flow-style Gauss scheme
            (true, Integrator::Gauss { samples }) if start >= far || gauss_near => {
                Integrator::Gauss { samples }
            }
            (true, Integrator::Gauss { .. }) => Integrator::Midpoint {
                substeps: WALL_SUBSTEPS,
            },
            (_, i) => i,
        };
        // near the walls, a step starts one rung below the last one (a stalled motor recovers)
        if saved.is_some() {
            self.action_full.copy_from_slice(&self.action);
        }
        let floor = match integrator {
            Integrator::Midpoint { substeps } => substeps,
            Integrator::Gauss { .. } => WALL_SUBSTEPS,
        };
        let ladder = self.config.wall_stroke.ladder();
        let mut rung = 0;
        let integrator = match integrator {
            Integrator::Midpoint { .. } if saved.is_some() => {
                rung = self.stall.saturating_sub(1);
                let (finer, scale) = ladder[rung];
                self.action.iter_mut().for_each(|x| *x *= scale);
                Integrator::Midpoint {
                    substeps: finer.max(floor),
                }
            }
            i => i,
        };
        if saved.is_some() {
            self.mid_b.copy_from_slice(&self.state.theta);
        }
        match integrator {
            Integrator::Gauss { .. } if free => {
                if rejected {
                    self.pressure.fill(0.0);
                } else {
                    self.integrate_samples()?;
                }
                self.state.theta.copy_from_slice(&self.theta_end);
            }
            Integrator::Gauss { .. } => {
                if self.walls.is_some() {
                    self.integrate_samples_in_flow()?;
                } else {
                    self.integrate_samples_in_flow_kept()?;
                }
                self.state.theta.copy_from_slice(&self.theta_end);
            }
            Integrator::Midpoint { substeps } => {
                let guard = saved.map(|(_, _, before, floor)| (before, floor));
                self.integrate_near(substeps, guard)?
            }
        }
        if r.topology == Topology::Ameboid {
            ring::close(&mut self.state.theta);
        }
        let mut integrator = integrator;
        if let (true, Some((o, a, before, floor))) = (gauss_near, saved) {
            if self.wall_clearance(cutoff) < cutoff {
                self.state.origin = o;
                self.state.angle = a;
                self.state.theta.copy_from_slice(&self.mid_b);
                self.refined += 1;
                integrator = Integrator::Midpoint {
                    substeps: WALL_SUBSTEPS,
                };
                self.integrate_near(WALL_SUBSTEPS, Some((before, floor)))?;
                if r.topology == Topology::Ameboid {
                    ring::close(&mut self.state.theta);
                }
            }
        }
        let mut stalled = false;
        if let Some((o, a, before, floor_clearance)) = saved {
            // Climb the ladder until the step stays in the fluid and resolves the steric force.
            while self.overshot(before, floor_clearance) {
                self.state.origin = o;
                self.state.angle = a;
                self.state.theta.copy_from_slice(&self.mid_b);
                if rung + 1 == ladder.len() {
                    rejected = true;
                    break;
                }
                rung += 1;
                let (finer, scale) = ladder[rung];
                for (x, f) in self.action.iter_mut().zip(&self.action_full) {
                    *x = f * scale;
                }
                self.refined += 1;
                self.integrate_near(finer.max(floor), Some((before, floor_clearance)))?;
                if r.topology == Topology::Ameboid {
                    ring::close(&mut self.state.theta);
                }
            }
            self.stall = match integrator {
                Integrator::Midpoint { .. } => rung,
                Integrator::Gauss { .. } => 0,
            };
            stalled = rejected || ladder[rung].1 < 1.0;
        }
        self.rejected += rejected as u64;
        self.state.time += dt;
        Ok(StepReport {
            rejected,
            held,
            stalled,
        })
    }

    /// Samples the shape path of this step under `self.action` and `self.stops` (the joint angles and
    /// rates at the time rule's nodes) and leaves its end state in `theta_end` (ring: re-closed).
    fn shape_path(&mut self) {
        let r = self.config.robot;
        let dt = self.config.dt;
        let n = r.hinges;
        self.theta_end.copy_from_slice(&self.state.theta);
        let mut t_prev = 0.0;
        for s in 0..self.samples_v.len() {
            let t = self.rule.nodes[s] * dt;
            advance_shape(
                &r,
                &mut self.theta_end,
                &self.action,
                &self.stops,
                t - t_prev,
                &mut self.rk,
            );
            t_prev = t;
            self.node_theta[s * n..(s + 1) * n].copy_from_slice(&self.theta_end);
            r.actuate(
                &self.theta_end,
                &self.action,
                &self.stops,
                &mut self.node_rates[s * n..(s + 1) * n],
            );
        }
        advance_shape(
            &r,
            &mut self.theta_end,
            &self.action,
            &self.stops,
            dt - t_prev,
            &mut self.rk,
        );
        if r.topology == Topology::Ameboid {
            ring::close(&mut self.theta_end);
        }
    }

    /// Advances one control step along a prescribed shape path `shape(t, theta, rates)` (absolute time),
    /// bypassing admissibility (the caller's gait is responsible). Free space and Gauss integrator use the
    /// sampled scheme; otherwise midpoint substeps are used with the prescribed rates.
    pub fn step_prescribed(&mut self, shape: &ShapePath) -> Result<()> {
        let r = self.config.robot;
        let n = r.hinges;
        let dt = self.config.dt;
        let t0 = self.state.time;
        let k = self.samples_v.len();
        for s in 0..k {
            let t = t0 + self.rule.nodes[s] * dt;
            let (th, ra) = (
                &mut self.node_theta[s * n..(s + 1) * n],
                &mut self.node_rates[s * n..(s + 1) * n],
            );
            shape(t, th, ra);
        }
        shape(t0 + dt, &mut self.theta_end, &mut self.rates);
        self.steps += 1;
        let free = self.config.flow.is_none()
            && self.walls.is_none()
            && matches!(self.config.integrator, Integrator::Gauss { .. });
        if free {
            self.integrate_samples()?;
        } else {
            let substeps = match self.config.integrator {
                Integrator::Midpoint { substeps } => substeps,
                Integrator::Gauss { .. } => 10,
            };
            let h = dt / substeps as f64;
            self.pressure_acc.fill(0.0);
            for i in 0..substeps {
                let ta = t0 + i as f64 * h;
                shape(ta, &mut self.mid_a, &mut self.rates);
                self.state.theta.copy_from_slice(&self.mid_a);
                let (u1, w1) = self.world_motion()?;
                let save = (self.state.origin, self.state.angle);
                self.state.origin = [save.0[0] + 0.5 * h * u1[0], save.0[1] + 0.5 * h * u1[1]];
                self.state.angle = save.1 + 0.5 * h * w1;
                shape(ta + 0.5 * h, &mut self.mid_b, &mut self.rates);
                self.state.theta.copy_from_slice(&self.mid_b);
                let (u2, w2) = self.world_motion()?;
                self.accumulate_pressure(1.0 / substeps as f64);
                self.state.origin = [save.0[0] + h * u2[0], save.0[1] + h * u2[1]];
                self.state.angle = save.1 + h * w2;
            }
            self.pressure.copy_from_slice(&self.pressure_acc);
        }
        self.state.theta.copy_from_slice(&self.theta_end);
        self.state.time += dt;
        Ok(())
    }
}

/// Advances the shape `theta` by `h` under the held action: exact for the chain (`theta += a h`),
/// RK4 on `theta' = (I - C^+ C) a` for the ring (steps of at most 0.01). What `stops` holds stays
/// still ([`Robot::actuate`]). `scratch` holds `5 N`.
pub fn advance_shape(
    robot: &Robot,
    theta: &mut [f64],
    action: &[f64],
    stops: &Stops,
    h: f64,
    scratch: &mut [f64],
) {
    if h <= 0.0 {
        return;
    }
    match robot.topology {
        Topology::Flagellar => {
            for (i, (t, a)) in theta.iter_mut().zip(action).enumerate() {
                if !stops.is_held(i) {
                    *t += a * h;
                }
            }
        }
        Topology::Ameboid => {
            let steps = (h / 0.01).ceil().max(1.0) as usize;
            let hs = h / steps as f64;
            let n = theta.len();
            let (k0, rest) = scratch.split_at_mut(n);
            let (k1, rest) = rest.split_at_mut(n);
            let (k2, rest) = rest.split_at_mut(n);
            let (k3, rest) = rest.split_at_mut(n);
            let y = &mut rest[..n];
            for _ in 0..steps {
                ring::project_rates(theta, action, stops, k0);
                for i in 0..n {
                    y[i] = theta[i] + 0.5 * hs * k0[i];
                }
                ring::project_rates(y, action, stops, k1);
                for i in 0..n {
                    y[i] = theta[i] + 0.5 * hs * k1[i];
                }
                ring::project_rates(y, action, stops, k2);
                for i in 0..n {
                    y[i] = theta[i] + hs * k2[i];
                }
                ring::project_rates(y, action, stops, k3);
                for i in 0..n {
                    theta[i] += hs / 6.0 * (k0[i] + 2.0 * k1[i] + 2.0 * k2[i] + k3[i]);
                }
            }
        }
    }
}
