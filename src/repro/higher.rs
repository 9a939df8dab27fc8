//! `repro --figure higher`: what the higher level adds. For both robots and every scenario (static
//! and disturbed sources, cellular vortices, a source on a circle and on a figure-eight, the
//! constricted channel), the same seeded trials run twice: with the learned adjustment (the
//! scenario's shipped policy, as `eval high` runs it) and with the coarse pick alone
//! (`--controller coarse`). Each case adds a row per controller to the report (`README.md`,
//! `results.json` with every trial) and rewrites `higher.csv` and `higher.md`: success rate, mean and
//! median time to success, side by side, and which policy ran, saying where none was trained for
//! the scenario.

use super::report::{trial_count, write, Report, Row};
use super::{limited, robots, ReproOptions};
use crate::control::pretrained;
use crate::error::Result;
use crate::eval::{summarize, Scenario, TrialConfig, TrialResult};
use crate::robot::Topology;
use std::fmt::Write as _;

/// Trials per controller in a scenario (`channel`: the constricted channel): 30 (or `--trials`, 4
/// with `--quick`), in the channel too (1 with `--quick`: a channel trial solves the walls at every
/// step; lab/higher-level/README.md has the measured cost per trial).
fn trials(opts: &ReproOptions, channel: bool) -> usize {
    match (channel, opts.trials, opts.quick) {
        (true, None, true) => 1,
        _ => trial_count(opts),
    }
}

fn robot_index(topo: Topology) -> usize {
    match topo {
        Topology::Flagellar => 0,
        Topology::Ameboid => 1,
    }
}

/// One robot in one scenario.
struct Case {
    topo: Topology,
    hinges: usize,
    name: &'static str,
    /// The scenario's name (`eval high --scenario`).
    kind: &'static str,
    scenario: Scenario,
    label: String,
    /// The time limit, where it is not the robot's default (the chain's moving sources: 2000, as
    /// in Fig. 4).
    max_time: Option<f64>,
}

impl Case {
    fn is_channel(&self) -> bool {
        matches!(self.scenario, Scenario::Constriction { .. })
    }
}

/// The cases of `opts`'s robots: every scenario at the value of the paper's figure for that robot
/// (disturbed: the source that makes it fail at times; vortices: where its success falls, with
/// `speed` its forward speed; moving sources: the paper's source speed, both paths; the channel:
/// the gap the paper's robot passes).
fn cases(opts: &ReproOptions, speed: [f64; 2]) -> Vec<Case> {
    let mut out = Vec::new();
    let mut channels = Vec::new();
    for (topo, hinges, name) in robots(opts) {
        let chain = topo == Topology::Flagellar;
        let (qd, ratio, us, gap, gap_label) = if chain {
            (0.6, 3.0, 1e-3, 0.3, "d = 0.3 L".to_string())
        } else {
            (
                0.8,
                0.35,
                3e-4,
                0.5 / std::f64::consts::PI,
                "d = 0.5 L/pi".into(),
            )
        };
        let uv = ratio * speed[robot_index(topo)];
        let moving_limit = chain.then_some(2000.0);
        let mut case = |kind, scenario, label: String, max_time| {
            out.push(Case {
                topo,
                hinges,
                name,
                kind,
                scenario,
                label,
                max_time,
            })
        };
        case(
            "static",
            Scenario::Static,
            "static source at (4,0)".into(),
            None,
        );
        case(
            "disturbed",
            Scenario::Disturbed { qd },
            format!("disturbance Q_d = {qd} Q at (0,4)"),
            None,
        );
        case(
            "vortex",
            Scenario::vortex(uv),
            format!("vortices U_v/U = {ratio} (U_v = {uv:.4})"),
            None,
        );
        case(
            "circle",
            Scenario::Circle { us },
            format!("source on a circle, U_s = {us}"),
            moving_limit,
        );
        case(
            "figure-eight",
            Scenario::FigureEight { us },
            format!("source on a figure-eight, U_s = {us}"),
            moving_limit,
        );
        channels.push(Case {
            topo,
            hinges,
            name,
            kind: "channel",
            scenario: Scenario::Constriction { gap },
            label: format!("constricted channel {gap_label}"),
            max_time: None,
        });
    }
    // the channels last: their trials are the longest, and a stopped run keeps the rest
    out.extend(channels);
    out
}

/// The learned policy of `case` and what it was trained for: the scenario's own, or the fallback
/// where no policy was trained for it (then the note says so).
fn learned(case: &Case) -> (String, String) {
    let policy = case.scenario.default_policy(case.topo, case.hinges);
    let training = case.scenario.training();
    let own = pretrained::trained_chemotaxis_policy(case.topo, case.hinges, training);
    let robot = case.topo.name();
    let note = match (own, case.scenario.moving()) {
        (Some(_), true) => "trained on a static source; moving sources are not a training \
             scenario (as in Fig. 4)"
            .to_string(),
        (Some(_), false) => "trained in this scenario".to_string(),
        (None, _) => format!(
            "no {robot} policy trained {}: the fallback, trained with a disturbing source, runs \
             instead, as in eval high",
            match case.scenario {
                Scenario::Static | Scenario::Circle { .. } | Scenario::FigureEight { .. } => {
                    "on a single static source"
                }
                Scenario::Vortex { .. } => "in vortices",
                Scenario::Constriction { .. } => "in the channel",
                Scenario::Disturbed { .. } => "with a disturbing source",
            }
        ),
    };
    (policy, note)
}

/// Success and times of one controller's trials.
struct Outcome {
    controller: String,
    /// The times to success of the successful trials.
    times: Vec<f64>,
    trials: usize,
    successes: usize,
    mean_time: Option<f64>,
    median_time: Option<f64>,
    tracking_error: Option<f64>,
}

/// The median of `v` (`None` if empty).
fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

impl Outcome {
    fn of(controller: &str, r: &[TrialResult]) -> Self {
        let s = summarize(r);
        let times: Vec<f64> = r
            .iter()
            .filter(|t| t.success)
            .filter_map(|t| t.time_to_target)
            .collect();
        Outcome {
            controller: controller.into(),
            median_time: median(times.clone()),
            times,
            trials: s.trials,
            successes: r.iter().filter(|t| t.success).count(),
            mean_time: s.mean_time_to_target,
            tracking_error: s.mean_tracking_error,
        }
    }

    /// `27/30 (90%), time 412 / 398` (mean / median).
    fn cell(&self) -> String {
        let t = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.0}"));
        format!(
            "{}/{} ({:.0}%), time {} / {}",
            self.successes,
            self.trials,
            100.0 * self.successes as f64 / self.trials.max(1) as f64,
            t(self.mean_time),
            t(self.median_time)
        )
    }
}

/// A finished case: both controllers' outcomes.
struct Line {
    robot: &'static str,
    kind: &'static str,
    label: String,
    note: String,
    learned: Outcome,
    coarse: Outcome,
}

/// A difference `delta` measured with standard error `se`: +1 / -1 if it is beyond two standard
/// errors either way, 0 within them; and the words for it.
fn beyond_two_se(delta: f64, se: f64) -> (i32, &'static str) {
    if delta.abs() > 2.0 * se && delta != 0.0 {
        (delta.signum() as i32, "beyond 2 s.e.")
    } else {
        (0, "within 2 s.e.")
    }
}

/// The comparison in words: the learned adjustment's success and mean time against the coarse pick
/// alone's, each difference beside whether it is beyond two standard errors (success: the pooled
/// binomial error; time: Welch's, over the successful trials), and the conclusion: learned better,
/// worse, or no clear difference.
fn verdict(l: &Line) -> String {
    let (a, b) = (&l.learned, &l.coarse);
    let (na, nb) = (a.trials.max(1) as f64, b.trials.max(1) as f64);
    let (ra, rb) = (a.successes as f64 / na, b.successes as f64 / nb);
    if a.successes == 0 && b.successes == 0 {
        return "neither reaches the target".into();
    }
    let p = (a.successes + b.successes) as f64 / (na + nb);
    let (success, words) = beyond_two_se(ra - rb, (p * (1.0 - p) * (1.0 / na + 1.0 / nb)).sqrt());
    let mut v = if a.successes * b.trials == b.successes * a.trials {
        "same success".to_string()
    } else {
        format!("success {:+.0} points ({words})", 100.0 * (ra - rb))
    };
    let mut time = 0;
    if let (Some(x), Some(y)) = (a.mean_time, b.mean_time) {
        let var = |o: &Outcome, m: f64| {
            let n = o.times.len();
            let ss: f64 = o.times.iter().map(|t| (t - m).powi(2)).sum();
            (n > 1).then(|| ss / (n - 1) as f64 / n as f64)
        };
        let _ = write!(v, ", mean time {:+.0}%", 100.0 * (x - y) / y);
        if let (Some(va), Some(vb)) = (var(a, x), var(b, y)) {
            let (t, words) = beyond_two_se(x - y, (va + vb).sqrt());
            time = t;
            let _ = write!(v, " ({words})");
        }
    }
    let conclusion = match (success, time) {
        (1, _) | (0, -1) => "learned better",
        (-1, _) | (0, 1) => "learned worse",
        _ => "no clear difference",
    };
    let _ = write!(v, ": {conclusion}");
    v
}

/// Writes `higher.csv` and `higher.md` for the `lines` so far (`complete: false`: a partial run).
fn write_tables(
    opts: &ReproOptions,
    report: &Report,
    lines: &[Line],
    complete: bool,
) -> Result<()> {
    let mut csv = String::from(
        "robot,scenario,case,controller,trials,successes,success_rate,mean_time,median_time,mean_tracking_error,learned_policy_note\n",
    );
    let num = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.3}"));
    for l in lines {
        for o in [&l.learned, &l.coarse] {
            let _ = writeln!(
                csv,
                "{},{},\"{}\",{},{},{},{:.4},{},{},{},\"{}\"",
                l.robot,
                l.kind,
                l.label,
                o.controller,
                o.trials,
                o.successes,
                o.successes as f64 / o.trials.max(1) as f64,
                num(o.mean_time),
                num(o.median_time),
                num(o.tracking_error),
                l.note
            );
        }
    }
    write(report.dir(), "higher.csv", &csv)?;
    let mut md = String::from(
        "# What the higher level adds: learned adjustment vs the coarse pick alone\n\n",
    );
    if !complete {
        let _ = writeln!(
            md,
            "**Partial**: {} of the cases finished so far.\n",
            lines.len()
        );
    }
    let _ = writeln!(
        md,
        "The same seeded trials (seeds 1 ..) with the learned adjustment (the scenario's shipped policy, as `eval high` runs it) and with the coarse pick alone (`--controller coarse`). {} trials per controller{}. Cells: successes, then mean / median time to success (moving sources: to the first interception).{}\n",
        trial_count(opts),
        if opts.quick { " (`--quick`)" } else { "" },
        match trials(opts, true) {
            n if n == trial_count(opts) => String::new(),
            n => format!(" Channel: {n} per controller."),
        }
    );
    md.push_str("| robot | scenario | learned policy | learned | coarse pick alone | learned vs coarse |\n|---|---|---|---|---|---|\n");
    for l in lines {
        let _ = writeln!(
            md,
            "| {} | {} | {} ({}) | {} | {} | {} |",
            l.robot,
            l.label,
            l.learned.controller,
            l.note,
            l.learned.cell(),
            l.coarse.cell(),
            verdict(l)
        );
    }
    write(report.dir(), "higher.md", &md)
}

/// Runs the comparison (if `opts` wants it), with the robots' forward speeds `speed` (for the
/// vortices' `U_v / U`): per case both controllers' trials in one call of the pool, then a row per
/// controller and the tables rewritten.
pub(super) fn run(
    opts: &ReproOptions,
    report: &Report,
    speed: [f64; 2],
    progress: &dyn super::Progress,
    pool: &dyn super::TrialPool,
) -> Result<()> {
    if !opts.wants_part(super::Figure::Higher) {
        return Ok(());
    }
    let mut lines = Vec::new();
    for case in cases(opts, speed) {
        report.go_on()?;
        let note = learned(&case).1;
        let mut cfg = TrialConfig::new(case.topo, case.hinges, case.scenario);
        if let Some(t) = case.max_time {
            cfg.max_time = t;
        }
        if case.is_channel() {
            cfg.wall_stroke = opts.wall_stroke;
        }
        let learned_cfg = limited(opts, &cfg);
        // the policy that runs (with --authors, the counterpart of the shipped one)
        let policy = learned_cfg.controller.clone();
        let coarse_cfg = TrialConfig {
            controller: "coarse".into(),
            ..learned_cfg.clone()
        };
        let n = trials(opts, case.is_channel());
        let title = format!("higher {}: {}", case.name, case.label);
        let set = progress.set_started(&title, 2 * n);
        let done = |_: usize, r: &TrialResult| progress.trial_done(set, r, report.elapsed());
        let t0 = report.elapsed();
        let mut sets = pool.run(&[learned_cfg, coarse_cfg], &[n, n], 1, &done)?;
        let coarse = sets.pop().unwrap_or_default();
        let learned = sets.pop().unwrap_or_default();
        let paper = "not reported (the paper shows the learned adjustment only)";
        for (who, r) in [
            (format!("learned ({policy})"), &learned),
            ("coarse pick alone".into(), &coarse),
        ] {
            let label = format!("{}: {who}", case.label);
            report.publish(Row::trials("higher", case.name, &label, paper, r))?;
        }
        lines.push(Line {
            robot: case.name,
            kind: case.kind,
            label: case.label.clone(),
            note,
            learned: Outcome::of(&policy, &learned),
            coarse: Outcome::of("coarse", &coarse),
        });
        write_tables(opts, report, &lines, false)?;
        progress.log(&format!(
            "higher {} {}: done ({:.0} s, this case {:.0} s)",
            case.name,
            case.label,
            report.elapsed(),
            report.elapsed() - t0
        ));
    }
    write_tables(opts, report, &lines, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_of_odd_even_and_no_times() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(Vec::new()), None);
    }

    fn outcome(controller: &str, trials: usize, times: &[f64]) -> Outcome {
        let mean = (!times.is_empty()).then(|| times.iter().sum::<f64>() / times.len() as f64);
        Outcome {
            controller: controller.into(),
            times: times.to_vec(),
            trials,
            successes: times.len(),
            mean_time: mean,
            median_time: median(times.to_vec()),
            tracking_error: None,
        }
    }

    fn line(learned: Outcome, coarse: Outcome) -> Line {
        Line {
            robot: "r",
            kind: "static",
            label: "l".into(),
            note: "n".into(),
            learned,
            coarse,
        }
    }

    #[test]
    fn the_verdict_counts_a_difference_only_beyond_two_standard_errors() {
        let fast = [90.0, 100.0, 110.0, 95.0, 105.0];
        let slow = [190.0, 200.0, 210.0, 195.0, 205.0];
        let v = verdict(&line(outcome("p", 5, &fast), outcome("coarse", 5, &slow)));
        assert_eq!(
            v,
            "same success, mean time -50% (beyond 2 s.e.): learned better"
        );
        let v = verdict(&line(outcome("p", 5, &slow), outcome("coarse", 5, &fast)));
        assert!(v.ends_with("learned worse"), "{v}");
        let noisy = [50.0, 150.0, 100.0, 60.0, 140.0];
        let v = verdict(&line(outcome("p", 5, &noisy), outcome("coarse", 5, &fast)));
        assert!(
            v.contains("(within 2 s.e.)") && v.ends_with("no clear difference"),
            "{v}"
        );
        // 10/10 against 2/10 is beyond two standard errors, 10/10 against 9/10 is not
        let ten = [100.0; 10];
        let v = verdict(&line(
            outcome("p", 10, &ten),
            outcome("coarse", 10, &ten[..2]),
        ));
        assert!(
            v.starts_with("success +80 points (beyond 2 s.e.)") && v.ends_with("learned better"),
            "{v}"
        );
        let v = verdict(&line(
            outcome("p", 10, &ten[..9]),
            outcome("coarse", 10, &ten),
        ));
        assert!(v.starts_with("success -10 points (within 2 s.e.)"), "{v}");
        let v = verdict(&line(outcome("p", 4, &[]), outcome("coarse", 4, &[])));
        assert_eq!(v, "neither reaches the target");
    }

    #[test]
    fn every_scenario_of_both_robots_is_a_case_and_the_missing_policies_are_named() {
        let opts = ReproOptions {
            quick: false,
            figures: vec![super::super::Figure::Higher],
            trials: None,
            robot: None,
            max_time: None,
            commit: "abc".into(),
            ..Default::default()
        };
        let cs = cases(&opts, [0.05, 0.005]);
        let kinds: Vec<&str> = cs.iter().map(|c| c.kind).collect();
        let five = ["static", "disturbed", "vortex", "circle", "figure-eight"];
        assert_eq!(kinds, [&five[..], &five, &["channel"; 2]].concat());
        assert_eq!(cs[10].topo, Topology::Flagellar);
        for c in &cs {
            let (policy, note) = learned(c);
            let own = c.topo == Topology::Flagellar;
            assert_eq!(policy.starts_with("flagellar9-"), own, "{policy}");
            // the chain has a policy for every training scenario; the ring only the disturbed one
            let fallback = note.starts_with("no ");
            assert_eq!(
                fallback,
                !own && c.kind != "disturbed",
                "{}: {note}",
                c.kind
            );
            assert_eq!(trials(&opts, c.is_channel()), 30, "{}", c.kind);
            let quick = ReproOptions {
                quick: true,
                ..opts.clone()
            };
            let n = if c.is_channel() { 1 } else { 4 };
            assert_eq!(trials(&quick, c.is_channel()), n, "{}", c.kind);
        }
        assert_eq!(learned(&cs[11]).0, "ameboid20-chemotaxis");
        assert!(learned(&cs[11]).1.contains("in the channel"));
    }
}
