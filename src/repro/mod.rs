//! `chemoswim repro`: the paper's experiments, with our numbers beside the paper's (results/).
//!
//! Writes `results/README.md` (a Markdown table), `results/results.json` and SVG figures: the learned
//! primitives (Fig. 2: their speeds, and the wave each robot's forward gait sends along its body,
//! `fig2_<robot>_wave.svg`), trajectories to static and disturbed sources (Fig. 3), pursuit of moving
//! sources and tracking error versus source speed (Fig. 4), and success rate versus `U_v/U` in
//! cellular vortices (Fig. 5), and trajectories through the constricted channel (Fig. 6: chain at
//! d = 0.3 and 0.2, ring at d = 0.5/pi and 0.4/pi); and `higher` (`higher.md`, `higher.csv`): every
//! scenario of both robots with the learned adjustment and with the coarse pick alone. Trials run
//! on all cores, in one pool of threads: Fig. 6 (every gap of both robots at once) is handed to it
//! first from a thread of its own, so its trials, the longest (a blocked one runs to the time limit
//! at several solves per step), start first, and the cases of Figs. 2-5, then `higher`, take every
//! core that Fig. 6's last trials leave free. Every trial is seeded, so a run is reproducible, and its numbers do not depend on the
//! schedule, nor on where the trials run: [`run_on`] hands them to any [`TrialPool`] (the Python
//! package's Ray runner is one), [`run`] to this process's threads.

mod channel;
mod figures;
mod higher;
mod report;

use crate::control::{evaluate_primitive_in, pretrained, PrimitiveEval, PrimitiveLibrary};
use crate::dynamics::WallStroke;
use crate::error::{Error, Result};
use crate::eval::{run_trial_counts_reporting, TrialConfig, TrialDone, TrialResult};
use crate::robot::{RingBox, Robot, Topology};
use crate::stokes::PointLayout;
use report::Report;
use std::path::Path;

/// A part of the run that `--figure` selects: one of the paper's Figs. 2-6, or `higher`, what the
/// higher level adds (the learned adjustment against the coarse pick alone).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Figure {
    /// The paper's figure of this number (2 to 6).
    Paper(u32),
    /// The learned adjustment against the coarse pick alone, both robots, every scenario.
    Higher,
}

impl std::str::FromStr for Figure {
    type Err = Error;

    /// `2` to `6`, or `higher`.
    fn from_str(s: &str) -> Result<Self> {
        match s.trim() {
            "higher" => Ok(Figure::Higher),
            n => match n.parse::<u32>() {
                Ok(f @ 2..=6) => Ok(Figure::Paper(f)),
                _ => Err(Error::invalid(format!(
                    "{n:?} is not a part of the reproduction (expected 2, 3, 4, 5, 6 or higher)"
                ))),
            },
        }
    }
}

impl std::fmt::Display for Figure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Figure::Paper(n) => write!(f, "{n}"),
            Figure::Higher => f.write_str("higher"),
        }
    }
}

/// `--slow`: the chain as slow as the paper's (0.017), in the converged discretisation: its
/// propulsion trained with every box of the chain scaled by [`pretrained::SLOW_BOX_SCALE`]
/// (`assets/slow/`). Fig. 5's `U` is then the paper's 0.017, so its vortices are the paper's in
/// absolute terms. The ring's runs are left out.
#[cfg_attr(not(target_arch = "wasm32"), derive(clap::ValueEnum))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SlowChain {
    /// Both primitives trained in the scaled boxes (the turn too is slower), and the higher level
    /// trained over them (`flagellar9-chemotaxis-slow`), in the scaled boxes.
    Scaled,
    /// The slow propulsion beside the shipped turn, in the shipped boxes (where the slow stroke
    /// runs as trained), and the higher level trained over the pair
    /// (`flagellar9-chemotaxis-slowstroke`): which of the two slows the scaled chain.
    Stroke,
}

impl SlowChain {
    /// The policy that stands for the shipped `name`: the slow primitives, and for every
    /// higher-level policy the one trained over them ("coarse" stays the coarse pick).
    fn policy(self, name: &str) -> String {
        let (reorient, controller) = match self {
            SlowChain::Scaled => ("flagellar9-reorient-slow", "flagellar9-chemotaxis-slow"),
            SlowChain::Stroke => ("flagellar9-reorient", "flagellar9-chemotaxis-slowstroke"),
        };
        match name {
            "coarse" => name,
            "flagellar9-propel" => "flagellar9-propel-slow",
            "flagellar9-reorient" => reorient,
            _ => controller,
        }
        .to_string()
    }

    /// The name of the option's value.
    pub fn name(self) -> &'static str {
        match self {
            SlowChain::Scaled => "scaled",
            SlowChain::Stroke => "stroke",
        }
    }
}

/// The paper's chain speed (Fig. 2), the unit of Fig. 5's vortex strengths under `--slow`.
pub const PAPER_CHAIN_SPEED: f64 = 0.017;

/// Options of a reproduction run (the default: every part, 30 trials per case, the shipped
/// policies in the converged discretisation, no commit named).
#[derive(Debug, Clone, Default)]
pub struct ReproOptions {
    /// Few trials per case (a few minutes) instead of the full 30.
    pub quick: bool,
    /// Figures to run (Figs. 2-6 and `higher`); empty: all.
    pub figures: Vec<Figure>,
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
    /// The point layout of the Stokes discretisation of every run (the shipped policies were
    /// trained in the default, `centres`).
    pub layout: PointLayout,
    /// The ring's admissible box every ring run is in (`--ring-box`; `None`: the box its
    /// primitives were trained in); the chain's runs do not take one.
    pub ring_box: Option<RingBox>,
    /// Force points per link of every run (`--nf`; `None`: the robot's default).
    pub force_points_per_link: Option<usize>,
    /// Quadrature points per link of every run (`--nq`; `None`: the default for the force points).
    pub quadrature_points_per_link: Option<usize>,
    /// `--authors`: run in the authors' discretisation (`nodes`, 4 / 8 points per link) with the
    /// primitives and higher-level policies trained there (`<shipped name>-authors`,
    /// `assets/authors/`) instead of the shipped ones; `layout` and the point counts stay unset.
    pub authors: bool,
    /// `--slow`: the chain as slow as the paper's ([`SlowChain`]) instead of the shipped one; the
    /// ring's runs are left out.
    pub slow: Option<SlowChain>,
    /// The commit of the code that ran, written at the top of the report.
    pub commit: String,
}

impl ReproOptions {
    /// The point layout and counts per link every run is in: the authors' with `--authors`,
    /// else those given.
    fn points(&self) -> (PointLayout, Option<usize>, Option<usize>) {
        if self.authors {
            let (nf, nq) = pretrained::AUTHORS_POINTS;
            (PointLayout::Nodes, Some(nf), Some(nq))
        } else {
            (
                self.layout,
                self.force_points_per_link,
                self.quadrature_points_per_link,
            )
        }
    }

    /// The policy that stands for the shipped `name` in this run: its counterpart trained in the
    /// authors' discretisation with `--authors` ("coarse" stays the coarse pick).
    fn policy(&self, name: &str) -> String {
        if let Some(slow) = self.slow {
            slow.policy(name)
        } else if self.authors && name != "coarse" {
            pretrained::authors_name(name)
        } else {
            name.to_string()
        }
    }

    /// Checks what the figures cannot check as they start: `--authors` without a layout or point
    /// counts of its own, the point counts for every robot, and, with `--authors`, that every
    /// policy the run needs was trained in the authors' discretisation.
    fn check(&self) -> Result<()> {
        if self.slow.is_some() && (self.authors || self.robot == Some(Topology::Ameboid)) {
            return Err(Error::invalid(
                "--slow is the chain's, in the converged discretisation: give it without --authors \
                 and --robot ameboid",
            ));
        }
        if self.slow.is_some() && self.ring_box.is_some() {
            return Err(Error::invalid(
                "--slow runs the chain only: --ring-box has no runs",
            ));
        }
        if self.authors
            && (!self.layout.is_default()
                || self.force_points_per_link.is_some()
                || self.quadrature_points_per_link.is_some())
        {
            return Err(Error::invalid(
                "--authors sets the layout and the point counts (nodes, 4 / 8): give it without \
                 --layout, --nf and --nq",
            ));
        }
        let (layout, nf, nq) = self.points();
        for (topo, hinges, name) in robots(self) {
            let robot = Robot::new(topo, hinges, crate::robot::AngleBox::Symmetric)?;
            crate::dynamics::SwimmerConfig::new(robot)
                .with_points(layout, nf, nq)
                .map_err(|e| e.context(&format!("--nf / --nq ({name})")))?;
            if !self.authors {
                continue;
            }
            use pretrained::ChemotaxisTraining as T;
            let trainings = [T::Quiescent, T::Disturbed, T::Vortex, T::Constriction];
            let controllers = trainings
                .into_iter()
                .map(|t| pretrained::chemotaxis_policy(topo, hinges, t));
            for shipped in pretrained::library_names(topo, hinges)
                .into_iter()
                .chain(controllers)
            {
                let wanted = self.policy(&shipped);
                if !pretrained::is_shipped(&wanted) {
                    return Err(Error::invalid(format!(
                        "--authors: no policy \"{wanted}\" trained in the authors' discretisation \
                         (the counterpart of \"{shipped}\"; assets/authors/ has {})",
                        pretrained::AUTHORS.join(", ")
                    )));
                }
            }
        }
        Ok(())
    }

    /// Whether the paper's figure `f` is to run (every figure when none is named).
    fn wants(&self, f: u32) -> bool {
        self.wants_part(Figure::Paper(f))
    }

    /// Whether part `f` is to run (every part when none is named).
    fn wants_part(&self, f: Figure) -> bool {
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
    .filter(|r| opts.slow.is_none() || r.0 == Topology::Flagellar)
}

/// `cfg` with the time limit of `--max-time`, if given, the discretisation of `--layout`, `--nf`
/// and `--nq` (or `--authors`, with the policies trained there) and, for the ring, the box of
/// `--ring-box`.
fn limited(opts: &ReproOptions, cfg: &TrialConfig) -> TrialConfig {
    let mut cfg = cfg.clone();
    if let Some(t) = opts.max_time {
        cfg.max_time = t;
    }
    (
        cfg.layout,
        cfg.force_points_per_link,
        cfg.quadrature_points_per_link,
    ) = opts.points();
    if cfg.robot == Topology::Ameboid {
        cfg.ring_box = opts.ring_box;
    }
    if opts.authors || opts.slow.is_some() {
        cfg.primitives = primitive_names(opts, cfg.robot, cfg.hinges);
        cfg.controller = opts.policy(&cfg.controller);
    }
    cfg
}

/// The learned policies the primitives of `topology` derive from in this run (the shipped ones,
/// or with `--authors` their counterparts).
fn primitive_names(opts: &ReproOptions, topology: Topology, hinges: usize) -> Vec<String> {
    pretrained::library_names(topology, hinges)
        .iter()
        .map(|n| opts.policy(n))
        .collect()
}

/// The primitives of `topology` in this run ([`primitive_names`]), the ring's in the box of
/// `--ring-box`.
fn library(opts: &ReproOptions, topology: Topology, hinges: usize) -> Result<PrimitiveLibrary> {
    let names = primitive_names(opts, topology, hinges);
    let mut lib = pretrained::library_from(topology, hinges, &names)?;
    if let (Some(b), Topology::Ameboid) = (opts.ring_box, topology) {
        lib.set_ring_box(b)?;
    }
    Ok(lib)
}

/// Primitive `k` of `lib` run for `steps` steps from seed `seed` in the discretisation of `opts`
/// ([`ReproOptions::points`] over the robot's default).
fn evaluate(
    opts: &ReproOptions,
    lib: &mut PrimitiveLibrary,
    k: usize,
    steps: usize,
    seed: u64,
) -> Result<PrimitiveEval> {
    let robot = Robot::new(
        lib.topology(),
        lib.hinges(),
        crate::robot::AngleBox::Symmetric,
    )?;
    let (layout, nf, nq) = opts.points();
    let d = crate::dynamics::SwimmerConfig::new(robot)
        .with_points(layout, nf, nq)?
        .discretization;
    evaluate_primitive_in(lib, k, steps, seed, Some(d))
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

/// Where the chemotaxis trials of a run go. Called from two threads at once (Fig. 6 and Figs. 2-5).
pub trait TrialPool: Sync {
    /// Runs `counts[c]` trials of `cfgs[c]` with seeds `seed0 ..` and returns them per
    /// configuration in seed order, calling `done` as each one finishes (or, for a pool that
    /// only learns of them at the end, for each one then).
    fn run(
        &self,
        cfgs: &[TrialConfig],
        counts: &[usize],
        seed0: u64,
        done: &TrialDone,
    ) -> Result<Vec<Vec<TrialResult>>>;
}

/// The threads of this process (rayon's pool; [`run_trial_counts_reporting`]).
pub struct LocalPool;

impl TrialPool for LocalPool {
    fn run(
        &self,
        cfgs: &[TrialConfig],
        counts: &[usize],
        seed0: u64,
        done: &TrialDone,
    ) -> Result<Vec<Vec<TrialResult>>> {
        run_trial_counts_reporting(cfgs, counts, seed0, done)
    }
}

/// A pool whose answers are checked: one set per configuration, `counts[c]` trials in it, seeds in
/// order (a pool run elsewhere, say on a cluster, could return anything).
struct Checked<'a>(&'a dyn TrialPool);

impl TrialPool for Checked<'_> {
    fn run(
        &self,
        cfgs: &[TrialConfig],
        counts: &[usize],
        seed0: u64,
        done: &TrialDone,
    ) -> Result<Vec<Vec<TrialResult>>> {
        let sets = self.0.run(cfgs, counts, seed0, done)?;
        let seeds_ok = |set: &Vec<TrialResult>, n: usize| {
            set.len() == n && set.iter().zip(seed0..).all(|(t, s)| t.seed == s)
        };
        if sets.len() != cfgs.len() || !sets.iter().zip(counts).all(|(s, &n)| seeds_ok(s, n)) {
            return Err(Error::invalid(format!(
                "the trial pool returned {} sets of sizes {:?} for {} configurations of {counts:?} trials (seeds from {seed0})",
                sets.len(),
                sets.iter().map(Vec::len).collect::<Vec<_>>(),
                cfgs.len()
            )));
        }
        Ok(sets)
    }
}

/// Runs the experiments and writes `dir` (the tables after every case, the figures as they are
/// made). Fig. 6 is run from a thread of its own, beside Figs. 2-5; their trials share the pool of
/// all cores (see the module docs).
pub fn run(opts: &ReproOptions, dir: &Path, progress: &dyn Progress) -> Result<()> {
    run_on(opts, dir, progress, &LocalPool)
}

/// [`run`] with the trials handed to `pool`; everything else (Fig. 2's primitives, the tables, the
/// figures) runs here. The output is the same for every pool.
pub fn run_on(
    opts: &ReproOptions,
    dir: &Path,
    progress: &dyn Progress,
    pool: &dyn TrialPool,
) -> Result<()> {
    let checked = Checked(pool);
    let pool = &checked;
    opts.check()?;
    if let (Some(b), Some(robot)) = (opts.ring_box, opts.robot) {
        b.for_robot(robot)?;
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::Io(format!("{}: {e}", dir.display())))?;
    if opts.wants(6) {
        for (topo, _, name) in robots(opts) {
            for &g in &opts.gaps {
                crate::scenario::Constriction::geometry_for(topo, g)
                    .validate()
                    .map_err(|e| e.context(&format!("--gap {g} ({name})")))?;
            }
        }
    }
    let report = Report::new(opts, dir);
    std::thread::scope(|s| {
        let fig6 = opts.wants(6).then(|| {
            s.spawn(|| {
                let r = channel::run(opts, &report, progress, pool);
                if r.is_err() {
                    report.stop();
                }
                r
            })
        });
        let free = figures::speeds(opts, &report).and_then(|speed| {
            let ran: Vec<String> = robots(opts)
                .map(|(t, _, _)| match t {
                    Topology::Flagellar => format!("flagellar {:.4}", speed[0]),
                    Topology::Ameboid => format!("ameboid {:.5}", speed[1]),
                })
                .collect();
            progress.log(&format!("speeds U: {}", ran.join(", ")));
            figures::run(opts, &report, speed, progress, pool)?;
            higher::run(opts, &report, speed, progress, pool)
        });
        // Fig. 6's error first: Figs. 2-5 stop with a pointer to it when it fails
        if let Some(h) = fig6 {
            h.join().unwrap_or_else(|p| std::panic::resume_unwind(p))?;
        }
        free
    })?;
    report.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::Scenario;

    #[test]
    fn authors_runs_every_trial_in_their_discretisation_with_their_policies() {
        let authors = ReproOptions {
            authors: true,
            ..Default::default()
        };
        authors.check().unwrap();
        let chain = limited(
            &authors,
            &TrialConfig::new(Topology::Flagellar, 9, Scenario::Static),
        );
        assert_eq!(chain.layout, PointLayout::Nodes);
        assert_eq!(
            (
                chain.force_points_per_link,
                chain.quadrature_points_per_link
            ),
            (Some(4), Some(8))
        );
        assert_eq!(
            chain.primitives,
            ["flagellar9-propel-authors", "flagellar9-reorient-authors"]
        );
        assert_eq!(chain.controller, "flagellar9-static-authors");
        // the ring falls back to its general policy, as in the converged run
        let ring = limited(
            &authors,
            &TrialConfig::new(Topology::Ameboid, 20, Scenario::vortex(0.001)),
        );
        assert_eq!(ring.controller, "ameboid20-chemotaxis-authors");
        assert_eq!(ring.primitives, ["ameboid20-propel-authors"]);
        let coarse = TrialConfig {
            controller: "coarse".into(),
            ..TrialConfig::new(Topology::Flagellar, 9, Scenario::Static)
        };
        assert_eq!(limited(&authors, &coarse).controller, "coarse");
        // the converged run names nothing of this
        let plain = limited(
            &ReproOptions::default(),
            &TrialConfig::new(Topology::Flagellar, 9, Scenario::Static),
        );
        assert_eq!(
            plain,
            TrialConfig::new(Topology::Flagellar, 9, Scenario::Static)
        );
        // --authors with a discretisation of its own, and bad counts, are refused
        let both = ReproOptions {
            layout: PointLayout::Nodes,
            ..authors.clone()
        };
        let e = both.check().unwrap_err().to_string();
        assert!(e.contains("--authors sets the layout"), "{e}");
        let bad = ReproOptions {
            force_points_per_link: Some(3),
            quadrature_points_per_link: Some(8),
            ..Default::default()
        };
        let e = bad.check().unwrap_err().to_string();
        assert!(e.contains("--nf / --nq") && e.contains("multiple"), "{e}");
    }

    #[test]
    fn slow_runs_the_chain_alone_with_its_slow_policies() {
        let vortex = TrialConfig::new(Topology::Flagellar, 9, Scenario::vortex(0.05));
        for (slow, reorient, controller) in [
            (
                SlowChain::Scaled,
                "flagellar9-reorient-slow",
                "flagellar9-chemotaxis-slow",
            ),
            (
                SlowChain::Stroke,
                "flagellar9-reorient",
                "flagellar9-chemotaxis-slowstroke",
            ),
        ] {
            let opts = ReproOptions {
                slow: Some(slow),
                ..Default::default()
            };
            opts.check().unwrap();
            let cfg = limited(&opts, &vortex);
            assert_eq!(cfg.primitives, ["flagellar9-propel-slow", reorient]);
            assert_eq!(cfg.controller, controller);
            for name in cfg.primitives.iter().chain([&cfg.controller]) {
                assert!(pretrained::is_shipped(name), "{name}");
            }
            let coarse = TrialConfig {
                controller: "coarse".into(),
                ..vortex.clone()
            };
            assert_eq!(limited(&opts, &coarse).controller, "coarse");
            let robots: Vec<_> = robots(&opts).map(|r| r.0).collect();
            assert_eq!(robots, [Topology::Flagellar]);
            for bad in [
                ReproOptions {
                    robot: Some(Topology::Ameboid),
                    ..opts.clone()
                },
                ReproOptions {
                    authors: true,
                    ..opts.clone()
                },
                ReproOptions {
                    ring_box: Some(RingBox::Link),
                    ..opts.clone()
                },
            ] {
                let e = bad.check().unwrap_err().to_string();
                assert!(e.contains("--slow"), "{e}");
            }
        }
    }
}
