//! The report of a `repro` run: one row per case (our numbers beside the paper's), written to
//! `README.md` (a Markdown table) and `results.json` after every finished case, so a long run that
//! is stopped keeps what it finished.

use super::figures::BAND;
use super::ReproOptions;
use crate::error::{Error, Result};
use crate::eval::{summarize, TrialResult, TrialSummary};
use crate::robot::Topology;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// One case of the report.
#[derive(Serialize)]
pub(super) struct Row {
    pub figure: String,
    pub robot: String,
    pub case: String,
    pub ours: String,
    pub paper: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub summary: Option<TrialSummary>,
    /// Vortices: fraction of decisions with the centroid within 0.1 L of a cell boundary.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub near_cell_boundaries: Option<f64>,
    /// Vortices: trials whose centroid never left its start cell (trapped, against slow).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub never_left_start_cell: Option<usize>,
    /// Every trial's outcome (so other success criteria can be applied to the same runs).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub trials: Vec<Outcome>,
}

impl Row {
    /// A row of measured numbers only (no trials), e.g. a forward speed.
    pub fn value(figure: &str, robot: &str, case: &str, ours: String, paper: &str) -> Self {
        Row {
            figure: figure.into(),
            robot: robot.into(),
            case: case.into(),
            ours,
            paper: paper.into(),
            summary: None,
            near_cell_boundaries: None,
            never_left_start_cell: None,
            trials: Vec::new(),
        }
    }

    /// The row of a case's trials: success rate, mean time and tracking error, every outcome.
    pub fn trials(figure: &str, robot: &str, case: &str, paper: &str, r: &[TrialResult]) -> Self {
        let s = summarize(r);
        Row {
            ours: pct(&s),
            summary: Some(s),
            trials: r.iter().map(Outcome::from).collect(),
            ..Row::value(figure, robot, case, String::new(), paper)
        }
    }
}

/// One trial's outcome, without its trajectory.
#[derive(Serialize)]
pub(super) struct Outcome {
    seed: u64,
    success: bool,
    time_to_target: Option<f64>,
    path_length: f64,
    final_distance: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    left_start_cell: Option<bool>,
}

impl From<&TrialResult> for Outcome {
    fn from(r: &TrialResult) -> Self {
        Outcome {
            seed: r.seed,
            success: r.success,
            time_to_target: r.time_to_target,
            path_length: r.path_length,
            final_distance: r.final_distance,
            left_start_cell: r.left_start_cell,
        }
    }
}

fn pct(s: &TrialSummary) -> String {
    format!(
        "{:.0}% of {}{}{}",
        100.0 * s.success_rate,
        s.trials,
        s.mean_time_to_target
            .map(|t| format!(", mean time {t:.0}"))
            .unwrap_or_default(),
        s.mean_tracking_error
            .map(|e| format!(", tracking error {e:.3} L"))
            .unwrap_or_default()
    )
}

/// Writes `text` to `dir/name`.
pub(super) fn write(dir: &Path, name: &str, text: &str) -> Result<()> {
    std::fs::write(dir.join(name), text)
        .map_err(|e| Error::Io(format!("{}: {e}", dir.join(name).display())))
}

/// The command that reproduces a run with `opts` into `dir`.
fn command_line(opts: &ReproOptions, dir: &Path) -> String {
    let mut c = String::from("chemoswim repro");
    if opts.quick {
        c.push_str(" --quick");
    }
    for f in &opts.figures {
        let _ = write!(c, " --figure {f}");
    }
    if let Some(t) = opts.trials {
        let _ = write!(c, " --trials {t}");
    }
    if let Some(r) = opts.robot {
        let _ = write!(c, " --robot {}", r.name());
    }
    if let Some(t) = opts.max_time {
        let _ = write!(c, " --max-time {t}");
    }
    for g in &opts.gaps {
        let _ = write!(c, " --gap {g}");
    }
    if !opts.wall_stroke.is_default() {
        let _ = write!(c, " --wall-stroke {}", opts.wall_stroke.name());
    }
    if opts.authors {
        c.push_str(" --authors");
    }
    if let Some(s) = opts.slow {
        let _ = write!(c, " --slow {}", s.name());
    }
    if !opts.layout.is_default() {
        let _ = write!(c, " --layout {}", opts.layout.name());
    }
    if let Some(nf) = opts.force_points_per_link {
        let _ = write!(c, " --nf {nf}");
    }
    if let Some(nq) = opts.quadrature_points_per_link {
        let _ = write!(c, " --nq {nq}");
    }
    if let Some(b) = opts.ring_box {
        let _ = write!(c, " --ring-box {b}");
    }
    let _ = write!(c, " --out {}", dir.display());
    c
}

/// Trials per case (30, or 4 with `--quick`).
pub(super) fn trial_count(opts: &ReproOptions) -> usize {
    opts.trials.unwrap_or(if opts.quick { 4 } else { 30 })
}

/// Trials per gap in Fig. 6: fewer, as every step solves the walls too. The chain gets 10, since at
/// d = 0.2 L about half of its trials pass and 4 cannot show that; the ring, whose trials run to
/// t = 2000 when blocked, gets 4.
pub(super) fn fig6_trial_count(opts: &ReproOptions, topo: Topology) -> usize {
    opts.trials.unwrap_or(match (opts.quick, topo) {
        (true, _) => 1,
        (false, Topology::Flagellar) => 10,
        (false, _) => 4,
    })
}

/// The rows finished so far, shared by the figures that run at the same time. Every new row
/// rewrites the report, with the rows in figure order (in the order they finished within a figure).
pub(super) struct Report<'a> {
    opts: &'a ReproOptions,
    dir: &'a Path,
    t0: Instant,
    rows: Mutex<Vec<Row>>,
    stopped: AtomicBool,
}

impl<'a> Report<'a> {
    /// An empty report for a run with `opts` into `dir`, timed from now.
    pub fn new(opts: &'a ReproOptions, dir: &'a Path) -> Self {
        Report {
            opts,
            dir,
            t0: Instant::now(),
            rows: Mutex::new(Vec::new()),
            stopped: AtomicBool::new(false),
        }
    }

    /// The output folder.
    pub fn dir(&self) -> &'a Path {
        self.dir
    }

    /// Seconds since the run started.
    pub fn elapsed(&self) -> f64 {
        self.t0.elapsed().as_secs_f64()
    }

    /// Marks the run as failed, so that the figures running beside the one that failed stop before
    /// their next case instead of running to their end.
    pub fn stop(&self) {
        self.stopped.store(true, Ordering::Relaxed);
    }

    /// Whether [`Report::stop`] was called.
    pub fn stopped(&self) -> bool {
        self.stopped.load(Ordering::Relaxed)
    }

    /// An error if [`Report::stop`] was called: a figure checks before its next case.
    pub fn go_on(&self) -> Result<()> {
        if self.stopped() {
            return Err(Error::invalid(
                "repro stopped: Fig. 6 failed (its error follows)",
            ));
        }
        Ok(())
    }

    /// Adds a finished case and rewrites the (partial) report.
    pub fn publish(&self, row: Row) -> Result<()> {
        let mut rows = self.rows.lock().unwrap_or_else(|e| e.into_inner());
        rows.push(row);
        // figures are "2" to "6"; a stable sort keeps each figure's rows in their order
        rows.sort_by(|a, b| a.figure.cmp(&b.figure));
        write_report(self.opts, self.dir, &rows, self.elapsed(), false)
    }

    /// Writes the complete report.
    pub fn finish(self) -> Result<()> {
        let wall = self.elapsed();
        let rows = self.rows.into_inner().unwrap_or_else(|e| e.into_inner());
        write_report(self.opts, self.dir, &rows, wall, true)
    }
}

/// Writes `README.md` and `results.json` for the `rows` so far. Called after every case, so a long
/// run that is stopped keeps what it finished (`complete: false` marks the report as partial).
fn write_report(
    opts: &ReproOptions,
    dir: &Path,
    rows: &[Row],
    wall: f64,
    complete: bool,
) -> Result<()> {
    let trials = trial_count(opts);
    let (n6f, n6a) = (
        fig6_trial_count(opts, Topology::Flagellar),
        fig6_trial_count(opts, Topology::Ameboid),
    );
    let mut md = String::new();
    let _ = writeln!(md, "# chemoswim: reproduction of the paper's results\n");
    if !complete {
        let _ = writeln!(
            md,
            "**Partial**: the run is still going or was stopped; these are the {} cases finished after {wall:.0} s.\n",
            rows.len()
        );
    }
    let _ = writeln!(
        md,
        "Generated by `{}` at commit {} in {wall:.0} s on this machine ({} trials per case{}). Success: the centroid comes within 0.3 L of the target within t = 1000 (flagellar) or 5000 (ameboid; 2000 in the channel) unless `--max-time` says otherwise; moving sources: intercepted within the run, tracking error = mean distance afterwards; constricted channel (Fig. 6): the centroid reaches the C = 1 source patch past the constriction (chain channel H = 2 L, ring channel scaled by 1/2).\n",
        command_line(opts, dir),
        opts.commit,
        trials,
        if opts.wants(6) && (n6f != trials || n6a != trials) {
            match opts.robot {
                Some(Topology::Flagellar) => format!("; {n6f} per gap in Fig. 6"),
                Some(_) => format!("; {n6a} per gap in Fig. 6"),
                None if n6f == n6a => format!("; {n6f} per gap in Fig. 6"),
                None => format!("; {n6f} (chain) and {n6a} (ring) per gap in Fig. 6"),
            }
        } else {
            String::new()
        }
    );
    if let Some(slow) = opts.slow {
        let what = match slow {
            crate::repro::SlowChain::Scaled => "both primitives trained with every box of the chain scaled by 0.4 and the higher level over them (`flagellar9-propel-slow`, `-reorient-slow`, `-chemotaxis-slow`)",
            crate::repro::SlowChain::Stroke => "the slow propulsion (`flagellar9-propel-slow`, trained with every box of the chain scaled by 0.4) beside the shipped turn (`flagellar9-reorient`), in the shipped box, and the higher level over the pair (`flagellar9-chemotaxis-slowstroke`)",
        };
        let _ = writeln!(
            md,
            "`--slow {}`: the chain as slow as the paper's instead of the shipped one: {what} (assets/slow/). Every higher-level policy of the run is that one; Fig. 5's vortex strengths are in units of the paper's chain speed, {}, so they are the paper's in absolute terms.\n",
            slow.name(),
            crate::repro::PAPER_CHAIN_SPEED
        );
    }
    if opts.wants(5) {
        let _ = writeln!(
            md,
            "Vortices: \"on cell boundaries\" is the fraction of decisions with the centroid within {BAND} L of a separatrix of the unit cells (a uniformly spread centroid: 36%); \"never left the start cell\" counts the trials whose centroid, after every decision of the whole trial, stayed in the cell its first decision took it into from the start at the corner (0, 0) (a crossing that came back counts as leaving): trapped, where a failure that left it was slow (`--max-time` gives them longer).\n"
        );
    }
    let _ = writeln!(
        md,
        "| Fig. | robot | case | ours | paper |\n|---|---|---|---|---|"
    );
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            r.figure, r.robot, r.case, r.ours, r.paper
        );
    }
    write(dir, "README.md", &md)?;
    write(
        dir,
        "results.json",
        &serde_json::to_string_pretty(
            &serde_json::json!({"wall_time_s": wall, "complete": complete, "quick": opts.quick, "rows": rows}),
        )?,
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts() -> ReproOptions {
        ReproOptions {
            quick: true,
            figures: vec![super::super::Figure::Paper(6)],
            trials: None,
            robot: None,
            max_time: None,
            commit: "abc".into(),
            ..Default::default()
        }
    }

    #[test]
    fn a_report_written_mid_run_says_it_is_partial_and_the_final_one_does_not() {
        let dir = std::env::temp_dir().join(format!("chemoswim-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let row = Row::value(
            "6",
            "flagellar N=9",
            "constricted channel d = 0.3 L",
            "100% of 1".into(),
            "passes",
        );
        let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
        write_report(&opts(), &dir, std::slice::from_ref(&row), 12.0, false).unwrap();
        assert!(read("README.md").contains("**Partial**"));
        assert!(read("README.md").contains("| 6 | flagellar N=9 | constricted channel d = 0.3 L"));
        let json: serde_json::Value = serde_json::from_str(&read("results.json")).unwrap();
        assert_eq!(json["complete"], false);
        assert_eq!(json["rows"].as_array().unwrap().len(), 1);
        write_report(&opts(), &dir, &[row], 20.0, true).unwrap();
        assert!(!read("README.md").contains("Partial"));
        let json: serde_json::Value = serde_json::from_str(&read("results.json")).unwrap();
        assert_eq!(json["complete"], true);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn rows_published_from_figures_running_at_once_are_reported_in_figure_order() {
        let dir = std::env::temp_dir().join(format!("chemoswim-order-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let o = ReproOptions {
            figures: Vec::new(),
            ..opts()
        };
        let report = Report::new(&o, &dir);
        let row = |fig: &str, case: &str| Row::value(fig, "r", case, "x".into(), "p");
        std::thread::scope(|s| {
            s.spawn(|| report.publish(row("6", "gap a")).unwrap())
                .join()
                .unwrap();
            report.publish(row("3", "static")).unwrap();
            report.publish(row("2", "speed")).unwrap();
            report.publish(row("6", "gap b")).unwrap();
            report.publish(row("3", "disturbed")).unwrap();
        });
        let md = std::fs::read_to_string(dir.join("README.md")).unwrap();
        assert!(md.contains("**Partial**"));
        report.finish().unwrap();
        let md = std::fs::read_to_string(dir.join("README.md")).unwrap();
        assert!(!md.contains("Partial"));
        let cases: Vec<&str> = md
            .lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| Fig."))
            .map(|l| l.split(" | ").nth(2).unwrap())
            .collect();
        assert_eq!(cases, ["speed", "static", "disturbed", "gap a", "gap b"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
