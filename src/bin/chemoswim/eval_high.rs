//! `chemoswim eval high`: chemotaxis trials in one scenario.

use super::failure::{Failure, Stage};
use super::progress::Progress;
use super::values::{
    positive, PointsArg, PrimitivesArg, RingBoxArg, RobotArgs, ScenarioKind, WallStrokeArg,
};
use chemoswim::eval::{
    eval_high_document, run_trial_sets_reporting, summarize, TrialConfig, TrialResult,
};
use chemoswim::Error;

/// Arguments of `eval high`.
#[derive(clap::Args)]
pub struct EvalHighArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// The scenario.
    #[arg(long, value_enum, default_value_t = ScenarioKind::Static)]
    scenario: ScenarioKind,
    /// The scenario's parameter: Q_d/Q (disturbed), U_s (circle, figure-eight), U_v (vortex),
    /// gap d (constriction); static takes none.
    #[arg(long)]
    value: Option<f64>,
    /// Vortex cell size in L (vortex only; default 1, the paper's).
    #[arg(long)]
    cell: Option<f64>,
    /// "coarse", a shipped higher-level policy name, or a policy file (default: the shipped one).
    #[arg(long)]
    controller: Option<String>,
    /// Number of trials (at most 10000).
    #[arg(long, default_value_t = 10, value_parser = super::values::at_least_one)]
    trials: usize,
    /// Seed of the first trial (trial k has seed SEED + k).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Time limit of a trial (default: the robot's, 1000 flagellar, 5000 ameboid).
    #[arg(long, value_parser = positive)]
    max_time: Option<f64>,
    #[command(flatten)]
    wall_stroke: WallStrokeArg,
    #[command(flatten)]
    primitives: PrimitivesArg,
    #[command(flatten)]
    points: PointsArg,
    #[command(flatten)]
    ring_box: RingBoxArg,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// One line per finished trial.
fn trial_line(r: &TrialResult, k: usize, trials: usize, seconds: f64) -> String {
    format!(
        "trial seed {}: {} (final distance {:.2}, path {:.2}) [{k} of {trials} done, {seconds:.0} s]",
        r.seed,
        match r.time_to_target {
            Some(t) if r.success => format!("reached at t = {t:.0}"),
            _ => "not reached".into(),
        },
        r.final_distance,
        r.path_length,
    )
}

/// Runs `eval high`.
pub fn run(a: EvalHighArgs) -> Result<(), Failure> {
    let RobotArgs { robot, hinges } = a.robot;
    let scenario = a.scenario.scenario(a.value, a.cell).usage()?;
    if a.trials > 10_000 {
        return Err(Error::invalid("--trials must be in 1..=10000").into());
    }
    let mut cfg = TrialConfig::new(robot, hinges, scenario);
    if let Some(c) = a.controller {
        cfg.controller = c;
    }
    if let Some(t) = a.max_time {
        cfg.max_time = t;
    }
    cfg.wall_stroke = a.wall_stroke.wall_stroke;
    cfg.primitives = a.primitives.primitives;
    cfg.layout = a.points.layout.layout;
    cfg.force_points_per_link = a.points.nf;
    cfg.quadrature_points_per_link = a.points.nq;
    a.points
        .check(chemoswim::Robot::new(
            robot,
            hinges,
            chemoswim::AngleBox::Symmetric,
        )?)
        .usage()?;
    cfg.ring_box = a.ring_box.for_robot(robot).usage()?;
    // one line per finished trial: a long run (a blocked channel trial takes minutes) shows its
    // progress, and its trials survive an interrupted run
    let progress = Progress::stderr();
    let bar = progress.bar(a.trials as u64, 0, "trials");
    let start = std::time::Instant::now();
    let finished = std::sync::atomic::AtomicUsize::new(0);
    let report = |_: usize, r: &TrialResult| {
        let k = finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress.line(&trial_line(r, k, a.trials, start.elapsed().as_secs_f64()));
        bar.step(String::new());
    };
    let results =
        run_trial_sets_reporting(std::slice::from_ref(&cfg), a.trials, a.seed, &report)?.remove(0);
    bar.finish();
    let s = summarize(&results);
    if a.json {
        println!("{}", eval_high_document(&cfg, &results));
    } else {
        println!(
            "{} N={hinges} {:?} with {}: success {:.0}% of {} (within {} L by t = {}), mean time {}, mean path {}{}",
            robot.name(),
            scenario,
            cfg.controller,
            100.0 * s.success_rate,
            s.trials,
            cfg.success_radius,
            cfg.max_time,
            s.mean_time_to_target.map(|v| format!("{v:.0}")).unwrap_or("-".into()),
            s.mean_path_length.map(|v| format!("{v:.2}")).unwrap_or("-".into()),
            s.mean_tracking_error.map(|v| format!(", tracking error {v:.3}")).unwrap_or_default()
        );
    }
    Ok(())
}
