//! `chemoswim repro`: the paper's experiments, with our numbers beside the paper's (results/).
//!
//! Writes `results/README.md` (a Markdown table), `results/results.json` and SVG figures: the learned
//! primitives (Fig. 2), trajectories to static and disturbed sources (Fig. 3), pursuit of moving
//! sources and tracking error versus source speed (Fig. 4), and success rate versus `U_v/U` in
//! cellular vortices (Fig. 5), and trajectories through the constricted channel (Fig. 6: chain at
//! d = 0.3 and 0.2, ring at d = 0.5/pi and 0.4/pi). Trials run on all cores, in one pool of
//! threads: Fig. 6 (every gap of both robots at once) is handed to it first from a thread of its
//! own, so its trials, the longest (a blocked one runs to the time limit at several solves per
//! step), start first, and the cases of Figs. 2-5 take every core that Fig. 6's last trials leave
//! free. Every trial is seeded, so a run is reproducible, and its numbers do not depend on the
//! schedule.

mod channel;
mod figures;
mod report;

use crate::chemotaxis::{TrialConfig, TrialResult};
use crate::dynamics::WallStroke;
use crate::error::{Error, Result};
use crate::robot::Topology;
use report::Report;
use std::path::Path;

/// Options of a reproduction run.
#[derive(Debug, Clone)]
pub struct ReproOptions {
    /// Few trials per case (a few minutes) instead of the full 30.
    pub quick: bool,
    /// Figures to run (2..=6); empty: all.
    pub figures: Vec<u32>,
    /// Trials per case instead of 30 (or 4 with `quick`).
    pub trials: Option<usize>,
    /// Only this robot (default: both).
    pub robot: Option<Topology>,
    /// Time limit of every trial instead of the defaults (1000 flagellar, 5000 ameboid).
    pub max_time: Option<f64>,
    /// Fig. 6 gaps `d` (in L, for every robot; the ring's are not scaled with its channel) instead of
    /// the paper's (chain 0.3 and 0.2, ring 0.5/pi and 0.4/pi); empty: the paper's.
    pub gaps: Vec<f64>,
    /// Fig. 6: how the stroke meets the walls.
    pub wall_stroke: WallStroke,
    /// The commit of the code that ran, written at the top of the report.
    pub commit: String,
}

impl ReproOptions {
    /// Whether figure `f` is to run (every figure when none is named).
    fn wants(&self, f: u32) -> bool {
        self.figures.is_empty() || self.figures.contains(&f)
    }
}

const COLORS: [&str; 6] = [
    "#2471a3", "#c0392b", "#117a65", "#8e44ad", "#b9770e", "#566573",
];

/// The robots `opts` asks for: (topology, hinges, name).
fn robots(opts: &ReproOptions) -> impl Iterator<Item = (Topology, usize, &'static str)> + '_ {
    [
        (Topology::Flagellar, "flagellar N=9"),
        (Topology::Ameboid, "ameboid N=20"),
    ]
    .into_iter()
    .map(|(t, name)| (t, t.paper_hinges(), name))
    .filter(|r| opts.robot.is_none_or(|t| t == r.0))
}

/// `cfg` with the time limit of `--max-time`, if given.
fn limited(opts: &ReproOptions, cfg: &TrialConfig) -> TrialConfig {
    let mut cfg = cfg.clone();
    if let Some(t) = opts.max_time {
        cfg.max_time = t;
    }
    cfg
}

/// What a run reports as it goes (the CLI prints the lines and draws a progress bar per set of
/// trials). Called from the trials' threads.
pub trait Progress: Sync {
    /// A line of log: a case done, the robots' speeds.
    fn log(&self, line: &str);
    /// A set of `trials` trials named `name` starts (one case, or all of Fig. 6); the number
    /// returned names the set in [`Progress::trial_done`].
    fn set_started(&self, name: &str, trials: usize) -> usize;
    /// A trial of set `set` finished, `seconds` into the run.
    fn trial_done(&self, set: usize, trial: &TrialResult, seconds: f64);
}

/// Runs the experiments and writes `dir` (the tables after every case, the figures as they are
/// made). Fig. 6 is run from a thread of its own, beside Figs. 2-5; their trials share the pool of
/// all cores (see the module docs).
pub fn run(opts: &ReproOptions, dir: &Path, progress: &dyn Progress) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Io(format!("{}: {e}", dir.display())))?;
    if opts.wants(6) {
        for (topo, _, name) in robots(opts) {
            for &g in &opts.gaps {
                crate::stokes::ChannelGeometry::for_robot(topo, g)
                    .validate()
                    .map_err(|e| e.context(&format!("--gap {g} ({name})")))?;
            }
        }
    }
    let report = Report::new(opts, dir);
    std::thread::scope(|s| {
        let fig6 = opts.wants(6).then(|| {
            s.spawn(|| {
                let r = channel::run(opts, &report, progress);
                if r.is_err() {
                    report.stop();
                }
                r
            })
        });
        let free = figures::speeds(opts, &report).and_then(|speed| {
            progress.log(&format!(
                "speeds U: flagellar {:.4}, ameboid {:.5}",
                speed[0], speed[1]
            ));
            figures::run(opts, &report, speed, progress)
        });
        // Fig. 6's error first: Figs. 2-5 stop with a pointer to it when it fails
        if let Some(h) = fig6 {
            h.join().unwrap_or_else(|p| std::panic::resume_unwind(p))?;
        }
        free
    })?;
    report.finish()
}
