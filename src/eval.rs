//! Chemotaxis trials in the paper's scenarios (`chemoswim eval high`, `chemoswim repro`).
//!
//! A trial starts the robot at the origin with a random heading (from the trial's seed), runs the
//! higher-level controller (a shipped or given policy, sampled with the trial's seed, or the bare
//! coarse selection) and stops when
//! the centroid comes within `success_radius` of the target or at `max_time`. For a moving target the
//! trial runs to `max_time` and also reports when the robot first intercepted the source and the mean
//! distance to it afterwards (the tracking error).

use crate::control::pretrained;
use crate::dynamics::WallStroke;
use crate::env::high::{HighEnvConfig, HighLevelEnv};
use crate::error::{Error, Result};
use crate::field::BackgroundFlow;
use crate::rl::env::ContinuingEnv;
use crate::rl::policy::Policy;
use crate::rng::Rng;
use crate::robot::{RingBox, Topology};
use crate::stokes::PointLayout;
use serde::{Deserialize, Serialize};

pub use crate::scenario::Scenario;

/// The trial-side settings of a scenario: its shipped policy and its training environment.
impl Scenario {
    /// The shipped higher-level policy for this scenario: the one trained for it
    /// ([`Scenario::training`]), else the general-purpose `<robot><N>-chemotaxis` (trained with a
    /// disturbing source).
    pub fn default_policy(&self, robot: Topology, hinges: usize) -> String {
        pretrained::chemotaxis_policy(robot, hinges, self.training())
    }

    /// The training condition of this scenario's policy: a quiescent fluid with one source (static
    /// and moving sources, which are not a training scenario), a disturbing source, vortices or the
    /// constricted channel.
    pub fn training(&self) -> pretrained::ChemotaxisTraining {
        use pretrained::ChemotaxisTraining as T;
        match self {
            Scenario::Static | Scenario::Circle { .. } | Scenario::FigureEight { .. } => {
                T::Quiescent
            }
            Scenario::Disturbed { .. } => T::Disturbed,
            Scenario::Vortex { .. } => T::Vortex,
            Scenario::Constriction { .. } => T::Constriction,
        }
    }

    /// The higher-level training environment of this scenario (`train high --scenario`): a
    /// disturbing source of strength `qd`, cellular vortices, or the constricted channel; moving
    /// sources are not a training scenario (reset-free training relocates a fixed source).
    pub fn training_config(&self, robot: Topology, hinges: usize) -> Result<HighEnvConfig> {
        let mut env = HighEnvConfig::new(robot, hinges);
        match *self {
            Scenario::Static => {}
            Scenario::Disturbed { qd } => env.disturbance = qd,
            Scenario::Vortex { .. } => {
                env.flow = self.flow();
                env.flow.validate()?;
            }
            Scenario::Constriction { gap } => {
                crate::scenario::Constriction::geometry_for(robot, gap)
                    .validate()
                    .map_err(|e| e.context(&format!("scenario constriction, gap {gap}")))?;
                env.constriction = Some(gap);
            }
            Scenario::Circle { .. } | Scenario::FigureEight { .. } => {
                return Err(Error::invalid(
                    "moving sources are not a training scenario (reset-free training relocates a \
                     fixed source; the shipped pursuit policy is trained in the static scenario)",
                ))
            }
        }
        Ok(env)
    }
}

/// Time limit of a ring's trial in the constricted channel.
pub const RING_CHANNEL_TIME: f64 = 2000.0;

/// Settings of a set of trials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialConfig {
    /// Robot (required).
    pub robot: Topology,
    /// Hinges (required).
    pub hinges: usize,
    /// Scenario (required).
    pub scenario: Scenario,
    /// `"coarse"` or the name of a shipped higher-level policy (default: the scenario's,
    /// [`Scenario::default_policy`]).
    pub controller: String,
    /// Success: centroid within this distance of the target; the channel's is its source patch
    /// (default: 0.3, the paper's criterion).
    pub success_radius: f64,
    /// Time limit (default: 1000 chain, 5000 ring, [`RING_CHANNEL_TIME`] ring in the channel).
    pub max_time: f64,
    /// How the stroke meets the walls (the channel) (default: rigid).
    #[serde(default)]
    pub wall_stroke: WallStroke,
    /// The learned policies the primitives derive from, shipped names or files (chain `[propel,
    /// reorient]`, ring `[propel]`); empty: the shipped ones (default: empty).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub primitives: Vec<String>,
    /// The point layout of the Stokes discretisation (missing: the default `centres`, not
    /// written out); the primitives and the controller run in it whatever layout they were
    /// trained in.
    #[serde(default, skip_serializing_if = "PointLayout::is_default")]
    pub layout: PointLayout,
    /// The ring's admissible box its primitives run in (`--ring-box`; missing: the box their policy
    /// was trained in, not written out). Ameboid only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ring_box: Option<RingBox>,
    /// Force points per link of the Stokes discretisation (missing: the robot's default, not
    /// written out); the authors' discretisation is `nodes` at 4 / 8.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_points_per_link: Option<usize>,
    /// Quadrature points per link, a positive multiple of the force points (missing: the default
    /// for the force points).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quadrature_points_per_link: Option<usize>,
}

/// No field of a trial config was renamed (its scenario's old kind, `channel`, is a serde alias).
impl crate::renamed::RenamedKeys for TrialConfig {
    const RENAMED: &'static [(&'static str, &'static str)] = &[];
}

impl TrialConfig {
    /// The defaults of this robot and scenario (the field docs say each).
    pub fn new(robot: Topology, hinges: usize, scenario: Scenario) -> Self {
        TrialConfig {
            robot,
            hinges,
            scenario,
            controller: scenario.default_policy(robot, hinges),
            success_radius: 0.3,
            max_time: match (robot, scenario) {
                (Topology::Flagellar, _) => 1000.0,
                // the ring's channel is half the chain's: 1.85 L to the patch, ~1000 time units at
                // its static-source drift of 0.0018
                (Topology::Ameboid, Scenario::Constriction { .. }) => RING_CHANNEL_TIME,
                (Topology::Ameboid, _) => 5000.0,
            },
            wall_stroke: WallStroke::default(),
            primitives: Vec::new(),
            layout: PointLayout::Centres,
            ring_box: None,
            force_points_per_link: None,
            quadrature_points_per_link: None,
        }
    }
}

/// What one trial did.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrialResult {
    /// Seed of the trial.
    pub seed: u64,
    /// Reached the target (moving target: intercepted it) within the time limit.
    pub success: bool,
    /// Time of the first arrival, if any.
    pub time_to_target: Option<f64>,
    /// Length of the centroid path until arrival (or the end).
    pub path_length: f64,
    /// Distance to the target at the end.
    pub final_distance: f64,
    /// Moving target: mean distance after the first interception.
    pub tracking_error: Option<f64>,
    /// Centroid after every decision.
    pub trajectory: Vec<[f64; 2]>,
    /// Target position after every decision.
    pub target: Vec<[f64; 2]>,
    /// Vortices: whether the centroid ever left its start cell ([`StartCell`]); `None` without
    /// vortices (and in results from before the field, which read without it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub left_start_cell: Option<bool>,
}

/// Whether a centroid path left the vortex cell it started in ([`BackgroundFlow::vortex_cell`]),
/// fed the centroid after every decision. The first point fed sets the start cell: a trial starts
/// at the origin, a corner of four cells, so its start cell is the one its first decision takes it
/// into. A path that crosses into another cell and comes back has left it.
#[derive(Debug, Clone)]
pub struct StartCell {
    flow: BackgroundFlow,
    start: Option<[i64; 2]>,
    left: bool,
}

impl StartCell {
    /// Watches a path in `flow` (without vortices, [`StartCell::left`] is `None`).
    pub fn new(flow: BackgroundFlow) -> Self {
        StartCell {
            flow,
            start: None,
            left: false,
        }
    }

    /// The next point of the path.
    pub fn visit(&mut self, p: [f64; 2]) {
        if let Some(cell) = self.flow.vortex_cell(p) {
            match self.start {
                None => self.start = Some(cell),
                Some(s) => self.left |= s != cell,
            }
        }
    }

    /// Whether the path has left its start cell (`None`: no vortices, or no point yet).
    pub fn left(&self) -> Option<bool> {
        self.start.map(|_| self.left)
    }
}

/// The adjustment policy of `cfg.controller` (`None`: the bare coarse selection).
fn controller(cfg: &TrialConfig) -> Result<Option<Policy>> {
    if cfg.controller == "coarse" {
        return Ok(None);
    }
    pretrained::load_or_file(&cfg.controller)
        .map(Some)
        .map_err(|e| e.context("controller (\"coarse\", a shipped policy or a file)"))
}

/// Runs one trial.
pub fn run_trial(cfg: &TrialConfig, seed: u64) -> Result<TrialResult> {
    if !(cfg.success_radius > 0.0 && cfg.max_time > 0.0 && cfg.max_time.is_finite()) {
        return Err(Error::invalid("success_radius and max_time must be > 0"));
    }
    let mut env_cfg = HighEnvConfig::new(cfg.robot, cfg.hinges);
    env_cfg.relocate = false;
    env_cfg.flow = cfg.scenario.flow();
    env_cfg.success_radius = cfg.success_radius;
    env_cfg.wall_stroke = cfg.wall_stroke;
    env_cfg.layout = cfg.layout;
    env_cfg.ring_box = cfg.ring_box;
    env_cfg.force_points_per_link = cfg.force_points_per_link;
    env_cfg.quadrature_points_per_link = cfg.quadrature_points_per_link;
    let lib = pretrained::library_from(cfg.robot, cfg.hinges, &cfg.primitives)?;
    let mut rng = Rng::new(seed);
    let mut env = HighLevelEnv::new(env_cfg, lib, rng.next_u64())?;
    env.set_policy(controller(cfg)?, &format!("\"{}\"", cfg.controller))?;
    let heading = 2.0 * std::f64::consts::PI * rng.uniform();
    match cfg.scenario.constriction(cfg.robot) {
        Some(g) => {
            env.swimmer_mut().place(g.start, heading);
            env.set_constriction(g)?;
        }
        None => {
            env.swimmer_mut().place(cfg.scenario.start(), heading);
            env.set_sources(cfg.scenario.sources())?;
        }
    }
    let success_radius = env.success_radius();
    let mut metrics = [0.0; 3];
    let mut trajectory = vec![env.swimmer_mut().centroid_and_heading().0];
    let mut target = vec![env.concentration().sources[0].position_at(0.0)];
    let (mut path, mut arrival, mut track_sum, mut track_n) = (0.0, None, 0.0, 0usize);
    let mut start_cell = StartCell::new(cfg.scenario.flow());
    loop {
        let t = env.swimmer().state().time;
        if t >= cfg.max_time {
            break;
        }
        let action = [env.sample_adjustment(&mut rng)];
        env.step(&action, &mut metrics);
        let c = env.swimmer_mut().centroid_and_heading().0;
        let last = trajectory[trajectory.len() - 1];
        path += ((c[0] - last[0]).powi(2) + (c[1] - last[1]).powi(2)).sqrt();
        start_cell.visit(c);
        trajectory.push(c);
        let now = env.swimmer().state().time;
        target.push(env.concentration().sources[0].position_at(now));
        let d = metrics[0];
        if arrival.is_some() {
            track_sum += d;
            track_n += 1;
        }
        if arrival.is_none() && d < success_radius {
            arrival = Some((now, path));
            if !cfg.scenario.moving() {
                break;
            }
        }
    }
    let final_distance = env.distance_to_target();
    Ok(TrialResult {
        seed,
        success: arrival.is_some(),
        time_to_target: arrival.map(|a| a.0),
        path_length: arrival.map(|a| a.1).unwrap_or(path),
        final_distance,
        tracking_error: (track_n > 0).then(|| track_sum / track_n as f64),
        trajectory,
        target,
        left_start_cell: start_cell.left(),
    })
}

/// Runs `n` trials with seeds `seed0 .. seed0 + n` (on all cores natively; same results either way).
pub fn run_trials(cfg: &TrialConfig, n: usize, seed0: u64) -> Result<Vec<TrialResult>> {
    Ok(run_trial_sets(std::slice::from_ref(cfg), n, seed0)?.remove(0))
}

/// [`run_trials`] for several configurations at once: every (configuration, trial) pair goes to one
/// pool, so the cores stay busy when one configuration's trials take much longer than another's
/// (natively; the results are the same as running the sets one by one).
pub fn run_trial_sets(cfgs: &[TrialConfig], n: usize, seed0: u64) -> Result<Vec<Vec<TrialResult>>> {
    run_trial_sets_reporting(cfgs, n, seed0, &|_, _| {})
}

/// A finished trial, for progress reports: the index of its configuration and its result.
pub type TrialDone<'a> = dyn Fn(usize, &TrialResult) + Sync + 'a;

/// [`run_trial_sets`], calling `done` as each trial finishes (in the order they finish), so that a
/// long run can report, and keep, its trials one by one.
pub fn run_trial_sets_reporting(
    cfgs: &[TrialConfig],
    n: usize,
    seed0: u64,
    done: &TrialDone,
) -> Result<Vec<Vec<TrialResult>>> {
    run_trial_counts_reporting(cfgs, &vec![n; cfgs.len()], seed0, done)
}

/// [`run_trial_sets_reporting`] with a number of trials per configuration (`counts[c]` trials of
/// `cfgs[c]`, seeds `seed0 ..`), all in one pool.
pub fn run_trial_counts_reporting(
    cfgs: &[TrialConfig],
    counts: &[usize],
    seed0: u64,
    done: &TrialDone,
) -> Result<Vec<Vec<TrialResult>>> {
    if counts.len() != cfgs.len() {
        return Err(Error::invalid(format!(
            "{} trial counts for {} configurations",
            counts.len(),
            cfgs.len()
        )));
    }
    let jobs: Vec<(usize, u64)> = (0..cfgs.len())
        .flat_map(|c| (0..counts[c]).map(move |i| (c, seed0 + i as u64)))
        .collect();
    let run = |&(c, seed): &(usize, u64)| {
        let r = run_trial(&cfgs[c], seed)?;
        done(c, &r);
        Ok(r)
    };
    #[cfg(not(target_arch = "wasm32"))]
    let done: Vec<TrialResult> = {
        use rayon::prelude::*;
        jobs.par_iter().map(run).collect::<Result<_>>()?
    };
    #[cfg(target_arch = "wasm32")]
    let done: Vec<TrialResult> = jobs.iter().map(run).collect::<Result<_>>()?;
    let mut sets: Vec<Vec<TrialResult>> = counts.iter().map(|&n| Vec::with_capacity(n)).collect();
    for ((c, _), r) in jobs.iter().zip(done) {
        sets[*c].push(r);
    }
    Ok(sets)
}

/// Summary of a set of trials.
#[derive(Debug, Clone, Serialize)]
pub struct TrialSummary {
    /// Trials.
    pub trials: usize,
    /// Fraction that succeeded.
    pub success_rate: f64,
    /// Mean time to target over the successful trials.
    pub mean_time_to_target: Option<f64>,
    /// Mean path length over the successful trials.
    pub mean_path_length: Option<f64>,
    /// Mean tracking error over trials that intercepted a moving target.
    pub mean_tracking_error: Option<f64>,
}

/// Number of `results` in vortices whose centroid never left its start cell ([`StartCell`]);
/// `None` when none of them ran in vortices.
pub fn never_left_start_cell(results: &[TrialResult]) -> Option<usize> {
    let flags: Vec<bool> = results.iter().filter_map(|r| r.left_start_cell).collect();
    (!flags.is_empty()).then(|| flags.iter().filter(|&&left| !left).count())
}

/// Summarises trial results.
pub fn summarize(results: &[TrialResult]) -> TrialSummary {
    let ok: Vec<&TrialResult> = results.iter().filter(|r| r.success).collect();
    let mean = |v: Vec<f64>| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    TrialSummary {
        trials: results.len(),
        success_rate: ok.len() as f64 / results.len().max(1) as f64,
        mean_time_to_target: mean(ok.iter().filter_map(|r| r.time_to_target).collect()),
        mean_path_length: mean(ok.iter().map(|r| r.path_length).collect()),
        mean_tracking_error: mean(results.iter().filter_map(|r| r.tracking_error).collect()),
    }
}

/// The document `chemoswim eval high --json` prints: the configuration, the [`summarize`] summary
/// and the figures of every trial (without the trajectories). The Python package's Ray runner
/// builds the same document from trials run elsewhere.
pub fn eval_high_document(cfg: &TrialConfig, results: &[TrialResult]) -> serde_json::Value {
    let per: Vec<_> = results
        .iter()
        .map(|r| {
            let mut t = serde_json::json!({"seed": r.seed, "success": r.success, "time_to_target": r.time_to_target,
            "path_length": r.path_length, "final_distance": r.final_distance, "tracking_error": r.tracking_error});
            if let Some(left) = r.left_start_cell {
                t["left_start_cell"] = left.into();
            }
            t
        })
        .collect();
    serde_json::json!({"config": cfg, "summary": summarize(results), "trials": per})
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether the path `points` in unit vortex cells left its start cell.
    fn left(points: &[[f64; 2]]) -> Option<bool> {
        let mut s = StartCell::new(BackgroundFlow::cellular_vortex(0.01, 1.0).unwrap());
        for &p in points {
            s.visit(p);
        }
        s.left()
    }

    #[test]
    fn the_start_cell_is_left_by_a_crossing_even_one_that_comes_back() {
        // circling inside the cell it entered from the corner at the origin
        let stays = [
            [0.02, 0.01],
            [0.5, 0.1],
            [0.9, 0.5],
            [0.5, 0.95],
            [0.05, 0.5],
        ];
        assert_eq!(left(&stays), Some(false));
        // on to the next cell
        assert_eq!(left(&[[0.02, 0.01], [0.6, 0.4], [1.1, 0.5]]), Some(true));
        // across y = 0 and back
        assert_eq!(
            left(&[[0.3, 0.05], [0.4, -0.02], [0.5, 0.2], [0.6, 0.3]]),
            Some(true)
        );
        // the start cell is the first decision's: into the cell left of the origin, then around it
        assert_eq!(
            left(&[[-0.02, 0.01], [-0.5, 0.4], [-0.9, 0.1]]),
            Some(false)
        );
        assert_eq!(left(&[]), None);
        let mut quiescent = StartCell::new(BackgroundFlow::None);
        quiescent.visit([3.0, 3.0]);
        assert_eq!(quiescent.left(), None);
    }

    #[test]
    fn never_left_counts_the_trials_in_vortices_that_stayed() {
        let trial = |left_start_cell| TrialResult {
            seed: 1,
            success: false,
            time_to_target: None,
            path_length: 0.0,
            final_distance: 1.0,
            tracking_error: None,
            trajectory: Vec::new(),
            target: Vec::new(),
            left_start_cell,
        };
        let set = [trial(Some(false)), trial(Some(true)), trial(Some(false))];
        assert_eq!(never_left_start_cell(&set), Some(2));
        assert_eq!(never_left_start_cell(&[trial(None)]), None);
        // a result written before the field reads without it
        let old = r#"{"seed":1,"success":true,"time_to_target":3.0,"path_length":1.0,"final_distance":0.2,"tracking_error":null,"trajectory":[],"target":[]}"#;
        let r: TrialResult = serde_json::from_str(old).unwrap();
        assert_eq!(r.left_start_cell, None);
    }
}
