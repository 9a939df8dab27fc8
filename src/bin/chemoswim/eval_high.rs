//! `chemoswim eval high`: chemotaxis trials in one scenario.

use chemoswim::chemotaxis::{
    eval_high_document, run_trial_sets_reporting, summarize, Scenario, TrialConfig,
};
use chemoswim::dynamics::WallStroke;
use chemoswim::{Error, Topology};

/// Arguments of `eval high`.
pub struct EvalHighArgs {
    pub robot: String,
    pub hinges: usize,
    pub scenario: String,
    pub value: Option<f64>,
    pub cell: Option<f64>,
    pub controller: Option<String>,
    pub trials: usize,
    pub seed: u64,
    pub max_time: Option<f64>,
    pub wall_stroke: WallStroke,
    pub primitives: Vec<String>,
    pub json: bool,
}

/// Runs `eval high`.
pub fn run(a: EvalHighArgs) -> Result<(), Error> {
    let robot = Topology::parse(&a.robot)?;
    let mut scenario = Scenario::parse(&a.scenario, a.value)?;
    if let Some(c) = a.cell {
        scenario = scenario.with_cell(c).map_err(|e| e.context("--cell"))?;
    }
    if a.trials == 0 || a.trials > 10_000 {
        return Err(Error::invalid("--trials must be in 1..=10000"));
    }
    let mut cfg = TrialConfig::new(robot, a.hinges, scenario);
    if let Some(c) = a.controller {
        cfg.controller = c;
    }
    if let Some(t) = a.max_time {
        cfg.max_time = t;
    }
    cfg.wall_stroke = a.wall_stroke;
    cfg.primitives = a.primitives;
    // one line per finished trial on stderr: a long run (a blocked channel trial takes minutes)
    // shows its progress, and its trials survive an interrupted run
    let start = std::time::Instant::now();
    let finished = std::sync::atomic::AtomicUsize::new(0);
    let report = |_: usize, r: &chemoswim::chemotaxis::TrialResult| {
        let k = finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        eprintln!(
            "trial seed {}: {} (final distance {:.2}, path {:.2}) [{k} of {} done, {:.0} s]",
            r.seed,
            match r.time_to_target {
                Some(t) if r.success => format!("reached at t = {t:.0}"),
                _ => "not reached".into(),
            },
            r.final_distance,
            r.path_length,
            a.trials,
            start.elapsed().as_secs_f64()
        );
    };
    let results =
        run_trial_sets_reporting(std::slice::from_ref(&cfg), a.trials, a.seed, &report)?.remove(0);
    let s = summarize(&results);
    if a.json {
        println!("{}", eval_high_document(&cfg, &results));
    } else {
        println!(
            "{} N={} {:?} with {}: success {:.0}% of {} (within {} L by t = {}), mean time {}, mean path {}{}",
            a.robot,
            a.hinges,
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
