//! `chemoswim repro`: the paper's experiments, with a progress bar per set of trials.

use super::failure::Failure;
use super::progress::{Bar, Progress};
use super::values::{positive, PointsArg, WallStrokeArg};
use chemoswim::eval::TrialResult;
use chemoswim::repro::Figure;
use chemoswim::RingBox;
use chemoswim::Topology;
use std::path::PathBuf;
use std::sync::Mutex;

/// Arguments of `repro`.
#[derive(clap::Args)]
pub struct ReproArgs {
    /// A few trials per case (minutes) instead of 30.
    #[arg(long)]
    quick: bool,
    /// Only this part: a figure of the paper (2 to 6) or `higher` (the learned adjustment against
    /// the coarse pick alone); repeat for several (default: all).
    #[arg(long, value_parser = figure)]
    figure: Vec<Figure>,
    /// Output folder.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Trials per case (default 30, or 4 with --quick).
    #[arg(long, value_parser = super::values::at_least_one)]
    trials: Option<usize>,
    /// Only this robot (default: both).
    #[arg(long, value_enum)]
    robot: Option<Topology>,
    /// Time limit of every trial (default 1000 flagellar, 5000 ameboid).
    #[arg(long, value_parser = positive)]
    max_time: Option<f64>,
    /// Fig. 6: this gap d in L (every robot; repeat for several) instead of the paper's.
    #[arg(long)]
    gap: Vec<f64>,
    #[command(flatten)]
    wall_stroke: WallStrokeArg,
    #[command(flatten)]
    points: PointsArg,
    /// Run in the authors' discretisation (the nodes layout, 4 force and 8 quadrature points per
    /// link) with the primitives and higher-level policies trained there (assets/authors/)
    /// instead of the shipped ones.
    #[arg(long, conflicts_with_all = ["layout", "nf", "nq"])]
    authors: bool,
    /// Run the ring's primitives in this admissible box (default: the one their policy was trained
    /// in; what they observe stays as trained): Fig. 2's speeds and every trial of the ring. Its
    /// runs only; refused with --robot flagellar.
    #[arg(long, value_enum)]
    ring_box: Option<RingBox>,
    /// The chain as slow as the paper's (0.017) instead of the shipped one: `scaled`, its
    /// primitives trained with every box scaled by 0.4 (assets/slow/), or `stroke`, the slow
    /// propulsion beside the shipped turn. Fig. 5's U is then the paper's 0.017 (its vortices
    /// the paper's in absolute terms); the ring's runs are left out.
    #[arg(long, value_enum, conflicts_with_all = ["authors", "ring_box"])]
    slow: Option<chemoswim::repro::SlowChain>,
}

/// A value of `--figure`: `2` to `6` or `higher`.
fn figure(s: &str) -> Result<Figure, String> {
    s.parse().map_err(|e: chemoswim::Error| e.to_string())
}

/// The CLI's view of a run: the library's lines on stderr, a bar per set of trials on a terminal
/// (one line per trial otherwise).
struct Reporter {
    progress: Progress,
    bars: Mutex<Vec<Bar>>,
}

impl chemoswim::repro::Progress for Reporter {
    fn log(&self, line: &str) {
        self.progress.line(line);
    }

    fn set_started(&self, name: &str, trials: usize) -> usize {
        let mut bars = self.bars.lock().unwrap_or_else(|p| p.into_inner());
        bars.push(self.progress.bar(trials as u64, 0, name));
        bars.len() - 1
    }

    fn trial_done(&self, set: usize, r: &TrialResult, seconds: f64) {
        let line = format!(
            "  trial seed {}: {} ({seconds:.0} s)",
            r.seed,
            if r.success { "reached" } else { "not reached" },
        );
        if !self.progress.drawn() {
            self.progress.line(&line);
        }
        let bars = self.bars.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(b) = bars.get(set) {
            b.step(line.trim().to_string());
        }
    }
}

/// Runs `repro`.
pub fn run(a: ReproArgs) -> Result<(), Failure> {
    let opts = chemoswim::repro::ReproOptions {
        quick: a.quick,
        figures: a.figure,
        trials: a.trials,
        robot: a.robot,
        max_time: a.max_time,
        gaps: a.gap,
        wall_stroke: a.wall_stroke.wall_stroke,
        layout: a.points.layout.layout,
        ring_box: a.ring_box,
        force_points_per_link: a.points.nf,
        quadrature_points_per_link: a.points.nq,
        authors: a.authors,
        slow: a.slow,
        commit: env!("CHEMOSWIM_COMMIT").into(),
    };
    let reporter = Reporter {
        progress: Progress::stderr(),
        bars: Mutex::new(Vec::new()),
    };
    chemoswim::repro::run(&opts, &a.out, &reporter)?;
    for b in reporter
        .bars
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .iter()
    {
        b.finish();
    }
    println!("wrote {}/README.md", a.out.display());
    Ok(())
}
