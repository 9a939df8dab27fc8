//! Figs. 2-5 of `repro`, in free space: the robots' speeds, static and disturbed sources, moving
//! sources and cellular vortices.

use super::report::{write, Report, Row};
use super::{evaluate, library, limited, robots, ReproOptions, COLORS};
use crate::control::{body_frame_displacements, deformation};
use crate::error::Result;
use crate::eval::{never_left_start_cell, summarize, Scenario, TrialConfig, TrialResult};
use crate::plot::{plane, stacked, stacked_y, Series};
use crate::robot::Topology;
use std::fmt::Write as _;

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
pub(super) const BAND: f64 = 0.1;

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

/// The forward speeds `U` of both robots' shipped forward primitives (flagellar, ameboid), and with
/// Fig. 2 wanted its rows.
pub(super) fn speeds(opts: &ReproOptions, report: &Report) -> Result<[f64; 2]> {
    let mut speed = [0.0; 2];
    for (topo, n, name) in robots(opts) {
        let mut lib = library(opts, topo, n)?;
        let f = evaluate(opts, &mut lib, 0, 500, 1)?;
        speed[if topo == Topology::Flagellar { 0 } else { 1 }] = f.forward_speed;
        if opts.wants(2) {
            let paper = if topo == Topology::Flagellar {
                "0.017"
            } else {
                "0.0013"
            };
            let ours = format!("{:.4}", f.forward_speed);
            report.publish(Row::value(
                "2",
                name,
                "forward speed U (Omega L)",
                ours,
                paper,
            ))?;
            wave(report, topo, name, &f)?;
            if topo == Topology::Flagellar {
                let k = lib.find("LF")?;
                let lf = evaluate(opts, &mut lib, k, 500, 1)?;
                let ours = format!("{:.4}", lf.rotation_rate);
                let case = "LF rotation rate (rad / time)";
                report.publish(Row::value("2", name, case, ours, "turns (Fig. 2B, E)"))?;
            }
        }
    }
    Ok(speed)
}

/// Fig. 2's wave: the row of the RMS node displacements along and across the direction of motion
/// of the forward primitive `f` (polarity 1 for the ring), beside the paper's wave type, and the
/// inset `fig2_<robot>_wave.svg`: the front and rear nodes' paths in the body frame over the
/// measured window (chain: the tips; ring: the middle nodes of the front and rear halves).
fn wave(
    report: &Report,
    topo: Topology,
    name: &str,
    f: &crate::control::PrimitiveEval,
) -> Result<()> {
    let frames = &f.nodes[f.window_start..];
    let d = deformation(topo, frames, 0)?;
    let body = body_frame_displacements(topo, frames, 0)?;
    let n = body[0].len();
    let (front, rear, paper) = match topo {
        Topology::Flagellar => (n - 1, 0, "transverse wave (Fig. 2A)"),
        Topology::Ameboid => {
            let half = crate::robot::ring::front_half_links(n);
            (
                half / 2,
                half + (n - half) / 2,
                "longitudinal wave (Fig. 2C)",
            )
        }
    };
    let ours = format!("{:.3} / {:.3}", d.along, d.across);
    let case = "wave: RMS node displacement along / across the motion (L)";
    report.publish(Row::value("2", name, case, ours, paper))?;
    let path = |j: usize| body.iter().map(|b| b[j]).collect::<Vec<_>>();
    let series = [
        Series {
            label: "front node",
            points: path(front),
            color: COLORS[0],
        },
        Series {
            label: "rear node",
            points: path(rear),
            color: COLORS[1],
        },
    ];
    let title = format!(
        "{name} {}: nodes in the body frame (x along, y across the motion), t = {:.0} to {:.0}",
        f.primitive,
        f.times[f.window_start],
        f.times.last().copied().unwrap_or_default()
    );
    write(
        report.dir(),
        &format!("fig2_{}_wave.svg", topo.name()),
        &plane(&title, &series),
    )
}

/// Figs. 3-5 (those of them `opts` wants), with the robots' speeds `speed` (for `U_v / U`).
pub(super) fn run(
    opts: &ReproOptions,
    report: &Report,
    speed: [f64; 2],
    progress: &dyn super::Progress,
    pool: &dyn super::TrialPool,
) -> Result<()> {
    let trials = super::report::trial_count(opts);
    let dir = report.dir();
    // the `n` trials of one case, named `name` in the progress
    let case = |name: &str, cfg: &TrialConfig, n: usize| -> Result<Vec<TrialResult>> {
        report.go_on()?;
        let cfgs = [limited(opts, cfg)];
        let set = progress.set_started(name, n);
        let done = |_: usize, r: &TrialResult| progress.trial_done(set, r, report.elapsed());
        Ok(pool.run(&cfgs, &[n], 1, &done)?.remove(0))
    };
    if opts.wants(3) {
        for (topo, n, name) in robots(opts) {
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
                let r = case(&format!("fig 3 {name}: {label}"), &cfg, trials)?;
                report.publish(Row::trials("3", name, &label, paper, &r))?;
                let srcs: Vec<[f64; 2]> = sc.sources().iter().map(|s| s.position).collect();
                let file = format!("fig3_{}_qd{}.svg", topo.name(), q);
                write(
                    dir,
                    &file,
                    &trajectories_svg(&format!("{name}: {label}"), &r, &srcs),
                )?;
                progress.log(&format!(
                    "fig 3 {name} {label}: done ({:.0} s)",
                    report.elapsed()
                ));
            }
        }
    }
    if opts.wants(4) {
        for (topo, n, name) in robots(opts) {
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
                let label = format!("moving source U_s = {us}");
                let r = case(&format!("fig 4 {name}: {label}"), &cfg, (trials / 2).max(2))?;
                report.publish(Row::trials("4", name, &label, paper, &r))?;
                let s = summarize(&r);
                if let Some(e) = s.mean_tracking_error {
                    points.push([*us, e]);
                }
                write(
                    dir,
                    &format!("fig4_{}_us{}.svg", topo.name(), us),
                    &trajectories_svg(&format!("{name}: source at U_s = {us}"), &r, &[]),
                )?;
                progress.log(&format!(
                    "fig 4 {name} U_s = {us}: done ({:.0} s)",
                    report.elapsed()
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
            let cfg = TrialConfig::new(topo, n, Scenario::vortex(0.0));
            opts.max_time.unwrap_or(cfg.max_time)
        };
        let labels: Vec<Vec<String>> = robots(opts)
            .map(|(topo, n, _)| {
                SHORTER_LIMITS
                    .iter()
                    .map(|f| format!("arrived by t = {:.0}", f * limit(topo, n)))
                    .collect()
            })
            .collect();
        // under --slow the unit is the paper's chain speed, not this chain's own
        let per = match opts.slow {
            Some(_) => format!("U_v/{}", super::PAPER_CHAIN_SPEED),
            None => "U_v/U".to_string(),
        };
        let mut panels = Vec::new();
        // the paper's panels among those run: 5C is the chain's, 5F the ring's
        let mut paper_panels = Vec::new();
        for (i, (topo, n, name)) in robots(opts).enumerate() {
            paper_panels.push(match topo {
                Topology::Flagellar => "C",
                Topology::Ameboid => "F",
            });
            let mut points = Vec::new();
            let mut shorter: Vec<Vec<[f64; 2]>> = vec![Vec::new(); SHORTER_LIMITS.len()];
            let limit = limit(topo, n);
            for ratio in ratios(topo) {
                let unit = match (opts.slow, topo) {
                    (Some(_), _) => super::PAPER_CHAIN_SPEED,
                    (None, Topology::Flagellar) => speed[0],
                    (None, Topology::Ameboid) => speed[1],
                };
                let uv = ratio * unit;
                let cfg = TrialConfig::new(topo, n, Scenario::vortex(uv));
                let paper = if topo == Topology::Flagellar {
                    "1 -> 0 sharply as U_v/U passes ~3"
                } else {
                    "falls ~linearly from 1 at U_v/U ~2 to 0 at ~4"
                };
                let label = format!("vortices {per} = {ratio} (U_v = {uv:.4})");
                let r = case(&format!("fig 5 {name}: {label}"), &cfg, trials)?;
                let mut row = Row::trials("5", name, &label, paper, &r);
                points.push([*ratio, summarize(&r).success_rate]);
                let band = near_cell_boundaries(&r);
                row.near_cell_boundaries = Some(band);
                let _ = write!(row.ours, "; {:.0}% on cell boundaries", 100.0 * band);
                row.never_left_start_cell = never_left_start_cell(&r);
                if let Some(n) = row.never_left_start_cell {
                    let _ = write!(row.ours, "; {n} of {} never left the start cell", r.len());
                }
                for (f, pts) in SHORTER_LIMITS.iter().zip(&mut shorter) {
                    let rate = success_by(&r, f * limit);
                    pts.push([*ratio, rate]);
                    let _ = write!(row.ours, "; {:.0}% by t = {:.0}", 100.0 * rate, f * limit);
                }
                report.publish(row)?;
                if (*ratio - 1.0).abs() < 1e-9 || (*ratio - 3.0).abs() < 1e-9 {
                    write(
                        dir,
                        &format!("fig5_{}_ratio{}.svg", topo.name(), ratio),
                        &trajectories_svg(&format!("{name}: {per} = {ratio}"), &r, &[[4.0, 4.0]]),
                    )?;
                }
                progress.log(&format!(
                    "fig 5 {name} {per} = {ratio}: done ({:.0} s)",
                    report.elapsed()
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
                &format!("Success rate vs {per} (Fig. 5{})", paper_panels.join(", ")),
                &per,
                &panels,
                (0.0, 1.0),
            ),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts the trials run.
    struct Count(std::sync::atomic::AtomicUsize);

    impl crate::repro::Progress for Count {
        fn log(&self, _: &str) {}
        fn set_started(&self, _: &str, _: usize) -> usize {
            0
        }
        fn trial_done(&self, _: usize, _: &TrialResult, _: f64) {
            self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
    }

    /// A one-trial `--quick` run of `figure` (`max_time`) into a fresh temporary folder `tag`.
    fn quick(figure: u32, max_time: f64, tag: &str) -> (ReproOptions, std::path::PathBuf, Count) {
        let opts = ReproOptions {
            quick: true,
            figures: vec![crate::repro::Figure::Paper(figure)],
            trials: Some(1),
            max_time: Some(max_time),
            commit: "abc".into(),
            ..Default::default()
        };
        let dir = std::env::temp_dir().join(format!("chemoswim-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        (opts, dir, Count(std::sync::atomic::AtomicUsize::new(0)))
    }

    /// Runs the figures of `opts` with the test speeds, counting trials into `trials`.
    fn run_counted(opts: &ReproOptions, report: &Report, trials: &Count) -> Result<()> {
        run(
            opts,
            report,
            [0.05, 0.005],
            trials,
            &super::super::LocalPool,
        )
    }

    /// Under `--slow` Fig. 5's unit is the paper's chain speed: its rows, plot title and axis
    /// say `U_v/0.017`, not `U_v/U`.
    #[test]
    fn slow_fig5_names_its_unit_the_papers_chain_speed() {
        let (opts, dir, trials) = quick(5, 2.0, "slow5");
        let opts = ReproOptions {
            slow: Some(crate::repro::SlowChain::Scaled),
            ..opts
        };
        let report = Report::new(&opts, &dir);
        run_counted(&opts, &report, &trials).unwrap();
        assert_eq!(trials.0.load(std::sync::atomic::Ordering::Relaxed), 3);
        let svg = std::fs::read_to_string(dir.join("fig5_success_vs_uv.svg")).unwrap();
        assert!(
            svg.contains("Success rate vs U_v/0.017 (Fig. 5C)<"),
            "{svg}"
        );
        assert!(!svg.contains("U_v/U") && !svg.contains("U_v / U"), "{svg}");
        let traj = std::fs::read_to_string(dir.join("fig5_flagellar_ratio1.svg")).unwrap();
        assert!(traj.contains("U_v/0.017 = 1"), "{traj}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Fig. 5's plot names the paper's panels of the robots it ran: 5C the chain's, 5F the ring's.
    #[test]
    fn fig5_plot_names_the_papers_panels_of_the_robots_run() {
        for (robot, title) in [
            (Some(Topology::Ameboid), "(Fig. 5F)<"),
            (None, "(Fig. 5C, F)<"),
        ] {
            let (opts, dir, trials) = quick(5, 1.0, "panels5");
            let opts = ReproOptions { robot, ..opts };
            let report = Report::new(&opts, &dir);
            run_counted(&opts, &report, &trials).unwrap();
            let svg = std::fs::read_to_string(dir.join("fig5_success_vs_uv.svg")).unwrap();
            assert!(
                svg.contains(&format!("Success rate vs U_v/U {title}")),
                "{svg}"
            );
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }

    #[test]
    fn figures_stop_before_their_next_case_once_another_figure_has_failed() {
        let (opts, dir, trials) = quick(3, 5.0, "stop");
        let opts = ReproOptions {
            robot: Some(Topology::Flagellar),
            ..opts
        };
        let report = Report::new(&opts, &dir);
        run_counted(&opts, &report, &trials).unwrap();
        let ran = trials.0.load(std::sync::atomic::Ordering::Relaxed);
        assert_eq!(ran, 3, "three Fig. 3 cases of one trial each");
        report.stop();
        let err = run_counted(&opts, &report, &trials).unwrap_err();
        assert!(err.to_string().contains("Fig. 6 failed"), "{err}");
        assert_eq!(
            trials.0.load(std::sync::atomic::Ordering::Relaxed),
            ran,
            "no trial ran"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
