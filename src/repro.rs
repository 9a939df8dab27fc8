//! `chemoswim repro`: the paper's experiments, with our numbers beside the paper's (results/).
//!
//! Writes `results/README.md` (a Markdown table), `results/results.json` and SVG figures: the learned
//! primitives (Fig. 2), trajectories to static and disturbed sources (Fig. 3), pursuit of moving
//! sources and tracking error versus source speed (Fig. 4), and success rate versus `U_v/U` in
//! cellular vortices (Fig. 5), and trajectories through the constricted channel (Fig. 6: chain at
//! d = 0.3 and 0.2, ring at d = 0.5/pi and 0.4/pi). Trials run on all cores; every trial is seeded, so
//! a run is reproducible.

use crate::chemotaxis::{
    run_trial_sets_reporting, summarize, Scenario, TrialConfig, TrialResult, TrialSummary,
};
use crate::dynamics::WallStroke;
use crate::error::{Error, Result};
use crate::plot::{plane, stacked, stacked_y, Series};
use crate::policy::{evaluate_primitive, pretrained};
use crate::robot::Topology;
use serde::Serialize;
use std::fmt::Write as _;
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

#[derive(Serialize)]
struct Row {
    figure: String,
    robot: String,
    case: String,
    ours: String,
    paper: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    summary: Option<TrialSummary>,
    /// Vortices: fraction of decisions with the centroid within 0.1 L of a cell boundary.
    #[serde(skip_serializing_if = "Option::is_none")]
    near_cell_boundaries: Option<f64>,
    /// Every trial's outcome (so other success criteria can be applied to the same runs).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    trials: Vec<Outcome>,
}

/// One trial's outcome, without its trajectory.
#[derive(Serialize)]
struct Outcome {
    seed: u64,
    success: bool,
    time_to_target: Option<f64>,
    path_length: f64,
    final_distance: f64,
}

impl From<&TrialResult> for Outcome {
    fn from(r: &TrialResult) -> Self {
        Outcome {
            seed: r.seed,
            success: r.success,
            time_to_target: r.time_to_target,
            path_length: r.path_length,
            final_distance: r.final_distance,
        }
    }
}

/// Fractions of the time limit at which Fig. 5 also reports the success rate: the paper does not
/// state its limit, and a shorter one turns slow arrivals into failures.
const SHORTER_LIMITS: [f64; 2] = [0.5, 0.25];

/// Fraction of `results` that arrived by time `t`.
fn success_by(results: &[TrialResult], t: f64) -> f64 {
    let n = results
        .iter()
        .filter(|r| r.time_to_target.is_some_and(|a| a <= t))
        .count();
    n as f64 / results.len().max(1) as f64
}

/// Half-width of the band around the cell boundaries (the separatrices `x, y` integer) counted by
/// [`near_cell_boundaries`]; a uniformly spread centroid is in the band a fraction
/// `1 - (1 - 2 * BAND)^2 = 0.36` of the time.
const BAND: f64 = 0.1;

/// Fraction of the recorded centroids (before arrival) within [`BAND`] of a boundary of the unit
/// vortex cells, where the flow runs along the separatrix network from one stagnation point to
/// the next.
fn near_cell_boundaries(results: &[TrialResult]) -> f64 {
    let near = |v: f64| (v - v.round()).abs() < BAND;
    let (mut hits, mut all) = (0usize, 0usize);
    for r in results {
        for p in &r.trajectory {
            all += 1;
            hits += (near(p[0]) || near(p[1])) as usize;
        }
    }
    hits as f64 / all.max(1) as f64
}

const COLORS: [&str; 6] = [
    "#2471a3", "#c0392b", "#117a65", "#8e44ad", "#b9770e", "#566573",
];

fn robots() -> [(Topology, usize, &'static str); 2] {
    [
        (Topology::Flagellar, 9, "flagellar N=9"),
        (Topology::Ameboid, 20, "ameboid N=20"),
    ]
}

fn trajectories_svg(title: &str, results: &[TrialResult], sources: &[[f64; 2]]) -> String {
    let mut series: Vec<Series> = results
        .iter()
        .take(6)
        .enumerate()
        .map(|(i, r)| Series {
            label: if r.success { "reached" } else { "failed" },
            points: r.trajectory.clone(),
            color: COLORS[i % COLORS.len()],
        })
        .collect();
    for s in sources {
        let d = 0.08;
        series.push(Series {
            label: "",
            points: vec![
                [s[0] - d, s[1]],
                [s[0] + d, s[1]],
                [s[0], s[1]],
                [s[0], s[1] - d],
                [s[0], s[1] + d],
            ],
            color: "#000",
        });
    }
    if let Some(r) = results.first() {
        if r.target.first() != r.target.last() {
            series.push(Series {
                label: "source path",
                points: r.target.clone(),
                color: "#999",
            });
        }
    }
    plane(title, &series)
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

fn write(dir: &Path, name: &str, text: &str) -> Result<()> {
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
    let _ = write!(c, " --out {}", dir.display());
    c
}

/// Trials per case (30, or 4 with `--quick`).
fn trial_count(opts: &ReproOptions) -> usize {
    opts.trials.unwrap_or(if opts.quick { 4 } else { 30 })
}

/// Trials per gap in Fig. 6: fewer, as every step solves the walls too. The chain gets 10, since at
/// d = 0.2 L about half of its trials pass and 4 cannot show that; the ring, whose trials run to
/// t = 2000 when blocked, gets 4.
fn fig6_trial_count(opts: &ReproOptions, topo: Topology) -> usize {
    opts.trials.unwrap_or(match (opts.quick, topo) {
        (true, _) => 1,
        (false, Topology::Flagellar) => 10,
        (false, _) => 4,
    })
}

/// Runs the experiments and writes `dir` (the tables after every case, the figures as they are made).
pub fn run(opts: &ReproOptions, dir: &Path, log: &(dyn Fn(&str) + Sync)) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Io(format!("{}: {e}", dir.display())))?;
    let trials = trial_count(opts);
    let robots = || {
        robots()
            .into_iter()
            .filter(|r| opts.robot.is_none_or(|t| t == r.0))
    };
    if opts.wants(6) {
        for (topo, _, name) in robots() {
            for &g in &opts.gaps {
                crate::stokes::ChannelGeometry::for_robot(topo, g)
                    .validate()
                    .map_err(|e| e.context(&format!("--gap {g} ({name})")))?;
            }
        }
    }
    let mut rows: Vec<Row> = Vec::new();
    let t0 = std::time::Instant::now();
    // one line per finished trial (a case's pool can take many minutes)
    let trial_done = |r: &TrialResult| {
        log(&format!(
            "  trial seed {}: {} ({:.0} s)",
            r.seed,
            if r.success { "reached" } else { "not reached" },
            t0.elapsed().as_secs_f64()
        ))
    };
    // robot speeds U from the forward primitives (for U_v / U)
    let mut speed = [0.0; 2];
    for (i, (topo, n, name)) in robots().enumerate() {
        let mut lib = pretrained::library(topo, n)?;
        let f = evaluate_primitive(&mut lib, 0, 500, 1)?;
        speed[if topo == Topology::Flagellar { 0 } else { 1 }] = f.forward_speed;
        let _ = i;
        if opts.wants(2) {
            let paper = if topo == Topology::Flagellar {
                "0.017"
            } else {
                "0.0013"
            };
            rows.push(Row {
                figure: "2".into(),
                robot: name.to_string(),
                case: "forward speed U (Omega L)".into(),
                ours: format!("{:.4}", f.forward_speed),
                paper: paper.into(),
                summary: None,
                near_cell_boundaries: None,
                trials: Vec::new(),
            });
            if topo == Topology::Flagellar {
                let k = lib.find("LF")?;
                let lf = evaluate_primitive(&mut lib, k, 500, 1)?;
                rows.push(Row {
                    figure: "2".into(),
                    robot: name.to_string(),
                    case: "LF rotation rate (rad / time)".into(),
                    ours: format!("{:.4}", lf.rotation_rate),
                    paper: "turns (Fig. 2B, E)".into(),
                    summary: None,
                    near_cell_boundaries: None,
                    trials: Vec::new(),
                });
            }
        }
    }
    log(&format!(
        "speeds U: flagellar {:.4}, ameboid {:.5}",
        speed[0], speed[1]
    ));
    let limited = |cfg: &TrialConfig| {
        let mut cfg = cfg.clone();
        if let Some(t) = opts.max_time {
            cfg.max_time = t;
        }
        cfg
    };
    let record = |rows: &mut Vec<Row>,
                  fig: &str,
                  robot: &str,
                  case: &str,
                  paper: &str,
                  r: &[TrialResult]|
     -> Result<()> {
        let s = summarize(r);
        rows.push(Row {
            figure: fig.into(),
            robot: robot.into(),
            case: case.into(),
            ours: pct(&s),
            paper: paper.into(),
            summary: Some(s),
            near_cell_boundaries: None,
            trials: r.iter().map(Outcome::from).collect(),
        });
        write_report(opts, dir, rows, t0.elapsed().as_secs_f64(), false)
    };
    let case = |rows: &mut Vec<Row>,
                fig: &str,
                robot: &str,
                case: &str,
                paper: &str,
                cfg: &TrialConfig,
                n: usize|
     -> Result<Vec<TrialResult>> {
        let r = run_trial_sets_reporting(std::slice::from_ref(&limited(cfg)), n, 1, &|_, r| {
            trial_done(r)
        })?
        .remove(0);
        record(rows, fig, robot, case, paper, &r)?;
        Ok(r)
    };
    if opts.wants(3) {
        for (topo, n, name) in robots() {
            let (qds, papers): (&[f64], [&str; 3]) = if topo == Topology::Flagellar {
                (
                    &[0.0, 0.2, 0.6],
                    ["always reaches", "always reaches", "occasionally fails"],
                )
            } else {
                (
                    &[0.0, 0.6, 0.8],
                    ["always reaches", "always reaches", "~60% succeed"],
                )
            };
            for (q, paper) in qds.iter().zip(papers) {
                let sc = if *q == 0.0 {
                    Scenario::Static
                } else {
                    Scenario::Disturbed { qd: *q }
                };
                let cfg = TrialConfig::new(topo, n, sc);
                let label = if *q == 0.0 {
                    "static source at (4,0)".to_string()
                } else {
                    format!("disturbance Q_d = {q} Q at (0,4)")
                };
                let r = case(&mut rows, "3", name, &label, paper, &cfg, trials)?;
                let srcs: Vec<[f64; 2]> = sc.sources().iter().map(|s| s.position).collect();
                let file = format!("fig3_{}_qd{}.svg", topo.name(), q);
                write(
                    dir,
                    &file,
                    &trajectories_svg(&format!("{name}: {label}"), &r, &srcs),
                )?;
                log(&format!(
                    "fig 3 {name} {label}: done ({:.0} s)",
                    t0.elapsed().as_secs_f64()
                ));
            }
        }
    }
    if opts.wants(4) {
        for (topo, n, name) in robots() {
            let speeds: [f64; 3] = if topo == Topology::Flagellar {
                [1e-3, 4e-3, 1.6e-2]
            } else {
                [3e-4, 1.2e-3, 4.8e-3]
            };
            let mut points = Vec::new();
            for (i, us) in speeds.iter().enumerate() {
                let sc = if topo == Topology::Flagellar {
                    Scenario::Circle { us: *us }
                } else {
                    Scenario::FigureEight { us: *us }
                };
                let mut cfg = TrialConfig::new(topo, n, sc);
                if topo == Topology::Flagellar {
                    cfg.max_time = 2000.0;
                }
                let paper = if i == 0 {
                    "intercepts, then follows"
                } else {
                    "tracking degrades as U_s grows"
                };
                let r = case(
                    &mut rows,
                    "4",
                    name,
                    &format!("moving source U_s = {us}"),
                    paper,
                    &cfg,
                    (trials / 2).max(2),
                )?;
                let s = summarize(&r);
                if let Some(e) = s.mean_tracking_error {
                    points.push([*us, e]);
                }
                write(
                    dir,
                    &format!("fig4_{}_us{}.svg", topo.name(), us),
                    &trajectories_svg(&format!("{name}: source at U_s = {us}"), &r, &[]),
                )?;
                log(&format!(
                    "fig 4 {name} U_s = {us}: done ({:.0} s)",
                    t0.elapsed().as_secs_f64()
                ));
            }
            let svg = stacked(
                &format!("{name}: tracking error vs source speed (Fig. 4G)"),
                "U_s",
                &[(
                    vec![Series {
                        label: "mean distance after interception",
                        points,
                        color: "#c0392b",
                    }],
                    "tracking error / L",
                )],
            );
            write(dir, &format!("fig4g_{}.svg", topo.name()), &svg)?;
        }
    }
    if opts.wants(5) {
        // The chain succeeds everywhere below U_v/U = 5, so its strengths go on to 10 to look for
        // the drop; the ring's transition is near 0.35, so its strengths start lower.
        let ratios = |topo| -> &[f64] {
            match (opts.quick, topo) {
                (true, _) => &[1.0, 3.0, 5.0],
                (false, Topology::Flagellar) => {
                    &[0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0, 10.0]
                }
                (false, Topology::Ameboid) => {
                    &[0.1, 0.2, 0.35, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0]
                }
            }
        };
        let limit = |topo, n| {
            let cfg = TrialConfig::new(topo, n, Scenario::Vortex { uv: 0.0 });
            opts.max_time.unwrap_or(cfg.max_time)
        };
        let labels: Vec<Vec<String>> = robots()
            .map(|(topo, n, _)| {
                SHORTER_LIMITS
                    .iter()
                    .map(|f| format!("arrived by t = {:.0}", f * limit(topo, n)))
                    .collect()
            })
            .collect();
        let mut panels = Vec::new();
        for (i, (topo, n, name)) in robots().enumerate() {
            let mut points = Vec::new();
            let mut shorter: Vec<Vec<[f64; 2]>> = vec![Vec::new(); SHORTER_LIMITS.len()];
            let limit = limit(topo, n);
            for ratio in ratios(topo) {
                let uv = ratio * speed[if topo == Topology::Flagellar { 0 } else { 1 }];
                let cfg = TrialConfig::new(topo, n, Scenario::Vortex { uv });
                let paper = if topo == Topology::Flagellar {
                    "1 -> 0 sharply as U_v/U passes ~3"
                } else {
                    "falls ~linearly from 1 at U_v/U ~2 to 0 at ~4"
                };
                let r = case(
                    &mut rows,
                    "5",
                    name,
                    &format!("vortices U_v/U = {ratio} (U_v = {uv:.4})"),
                    paper,
                    &cfg,
                    trials,
                )?;
                points.push([*ratio, summarize(&r).success_rate]);
                let band = near_cell_boundaries(&r);
                if let Some(row) = rows.last_mut() {
                    row.near_cell_boundaries = Some(band);
                    let _ = write!(row.ours, "; {:.0}% on cell boundaries", 100.0 * band);
                    for (f, pts) in SHORTER_LIMITS.iter().zip(&mut shorter) {
                        let rate = success_by(&r, f * limit);
                        pts.push([*ratio, rate]);
                        let _ = write!(row.ours, "; {:.0}% by t = {:.0}", 100.0 * rate, f * limit);
                    }
                }
                if (*ratio - 1.0).abs() < 1e-9 || (*ratio - 3.0).abs() < 1e-9 {
                    write(
                        dir,
                        &format!("fig5_{}_ratio{}.svg", topo.name(), ratio),
                        &trajectories_svg(&format!("{name}: U_v/U = {ratio}"), &r, &[[4.0, 4.0]]),
                    )?;
                }
                log(&format!(
                    "fig 5 {name} U_v/U = {ratio}: done ({:.0} s)",
                    t0.elapsed().as_secs_f64()
                ));
            }
            let mut series = vec![Series {
                label: name,
                points,
                color: COLORS[i],
            }];
            for (k, (label, pts)) in labels[i].iter().zip(shorter).enumerate() {
                series.push(Series {
                    label,
                    points: pts,
                    color: COLORS[2 + 2 * i + k],
                });
            }
            // the paper's curves as its text describes them (Fig. 5C, F)
            series.push(Series {
                label: "paper (as described in its text)",
                points: if topo == Topology::Flagellar {
                    vec![[0.5, 1.0], [2.75, 1.0], [3.25, 0.0], [10.0, 0.0]]
                } else {
                    vec![[0.5, 1.0], [2.0, 1.0], [4.0, 0.0], [5.0, 0.0]]
                },
                color: "#999",
            });
            panels.push((series, "success rate"));
        }
        write(
            dir,
            "fig5_success_vs_uv.svg",
            &stacked_y(
                "Success rate vs U_v / U (Fig. 5C, F)",
                "U_v / U",
                &panels,
                (0.0, 1.0),
            ),
        )?;
    }
    if opts.wants(6) {
        for (topo, n, name) in robots() {
            let pi = std::f64::consts::PI;
            let paper_gaps: [(f64, &str, &str); 2] = if topo == Topology::Flagellar {
                [(0.3, "d = 0.3 L", "passes"), (0.2, "d = 0.2 L", "blocked")]
            } else {
                [
                    (0.5 / pi, "d = 0.5 L/pi", "passes"),
                    (0.4 / pi, "d = 0.4 L/pi", "blocked"),
                ]
            };
            let cases: Vec<(f64, String, &str)> = if opts.gaps.is_empty() {
                paper_gaps
                    .iter()
                    .map(|&(g, l, p)| (g, l.to_string(), p))
                    .collect()
            } else {
                opts.gaps
                    .iter()
                    .map(|&g| {
                        let paper = paper_gaps.iter().find(|p| (p.0 - g).abs() < 5e-4);
                        match paper {
                            Some(&(_, l, p)) => (g, l.to_string(), p),
                            None => (g, format!("d = {g:.3} L"), "-"),
                        }
                    })
                    .collect()
            };
            // every gap's trials in one pool (a blocked trial runs to the time limit, a passing
            // one stops early)
            let cfgs: Vec<TrialConfig> = cases
                .iter()
                .map(|(gap, _, _)| TrialConfig {
                    wall_stroke: opts.wall_stroke,
                    ..limited(&TrialConfig::new(topo, n, Scenario::Channel { gap: *gap }))
                })
                .collect();
            let sets =
                run_trial_sets_reporting(&cfgs, fig6_trial_count(opts, topo), 1, &|_, r| {
                    trial_done(r)
                })?;
            for ((gap, label, paper), r) in cases.iter().zip(&sets) {
                let sc = Scenario::Channel { gap: *gap };
                record(
                    &mut rows,
                    "6",
                    name,
                    &format!("constricted channel {label}"),
                    paper,
                    r,
                )?;
                let g = sc.channel(topo).expect("a channel scenario");
                let mut svg_series = Vec::new();
                for w in g.polylines() {
                    svg_series.push(Series {
                        label: "",
                        points: w,
                        color: "#555",
                    });
                }
                for (i, t) in r.iter().enumerate() {
                    svg_series.push(Series {
                        label: if t.success { "passed" } else { "blocked" },
                        points: t.trajectory.clone(),
                        color: COLORS[i % COLORS.len()],
                    });
                }
                let (c, rad) = (g.source, g.source_radius);
                svg_series.push(Series {
                    label: "source patch",
                    points: (0..=40)
                        .map(|k| {
                            let a = 2.0 * std::f64::consts::PI * k as f64 / 40.0;
                            [c[0] + rad * a.cos(), c[1] + rad * a.sin()]
                        })
                        .collect(),
                    color: "#000",
                });
                let file = format!("fig6_{}_gap{:.3}.svg", topo.name(), gap);
                write(
                    dir,
                    &file,
                    &plane(
                        &format!("{name}: constricted channel, {label}"),
                        &svg_series,
                    ),
                )?;
                log(&format!(
                    "fig 6 {name} {label}: done ({:.0} s)",
                    t0.elapsed().as_secs_f64()
                ));
            }
        }
    }
    write_report(opts, dir, &rows, t0.elapsed().as_secs_f64(), true)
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
    if opts.wants(5) {
        let _ = writeln!(
            md,
            "Vortices: \"on cell boundaries\" is the fraction of decisions with the centroid within {BAND} L of a separatrix of the unit cells (a uniformly spread centroid: 36%).\n"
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
            figures: vec![6],
            trials: None,
            robot: None,
            max_time: None,
            gaps: Vec::new(),
            wall_stroke: WallStroke::default(),
            commit: "abc".into(),
        }
    }

    #[test]
    fn a_report_written_mid_run_says_it_is_partial_and_the_final_one_does_not() {
        let dir = std::env::temp_dir().join(format!("chemoswim-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let row = Row {
            figure: "6".into(),
            robot: "flagellar N=9".into(),
            case: "constricted channel d = 0.3 L".into(),
            ours: "100% of 1".into(),
            paper: "passes".into(),
            summary: None,
            near_cell_boundaries: None,
            trials: Vec::new(),
        };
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
}
