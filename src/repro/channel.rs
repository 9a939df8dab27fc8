//! Fig. 6 of `repro`: both robots through the constricted channel, every gap's trials in one pool.

use crate::math::Elementary;

use super::report::{fig6_trial_count, write, Report, Row};
use super::{limited, robots, ReproOptions, COLORS};
use crate::error::Result;
use crate::eval::{Scenario, TrialConfig};
use crate::plot::{plane, Series};
use crate::robot::Topology;

/// One gap of one robot: the robot, its hinges and name, the gap, its label and the paper's outcome.
struct Case {
    topo: Topology,
    hinges: usize,
    name: &'static str,
    gap: f64,
    label: String,
    paper: &'static str,
}

/// The paper's gaps for `topo` (chain 0.3 and 0.2 L, ring 0.5 and 0.4 L/pi): (gap, label, outcome).
fn paper_gaps(topo: Topology) -> [(f64, &'static str, &'static str); 2] {
    let pi = std::f64::consts::PI;
    if topo == Topology::Flagellar {
        [(0.3, "d = 0.3 L", "passes"), (0.2, "d = 0.2 L", "blocked")]
    } else {
        [
            (0.5 / pi, "d = 0.5 L/pi", "passes"),
            (0.4 / pi, "d = 0.4 L/pi", "blocked"),
        ]
    }
}

/// The cases `opts` asks for: the paper's gaps, or `--gap`s (labelled as the paper's where they
/// are one of them).
fn cases(opts: &ReproOptions) -> Vec<Case> {
    let mut out = Vec::new();
    for (topo, hinges, name) in robots(opts) {
        let paper = paper_gaps(topo);
        if opts.gaps.is_empty() {
            out.extend(paper.iter().map(|&(gap, l, p)| Case {
                topo,
                hinges,
                name,
                gap,
                label: l.to_string(),
                paper: p,
            }));
        } else {
            out.extend(opts.gaps.iter().map(|&gap| {
                let known = paper.iter().find(|p| (p.0 - gap).abs() < 5e-4);
                let (label, paper) = match known {
                    Some(&(_, l, p)) => (l.to_string(), p),
                    None => (format!("d = {gap:.3} L"), "-"),
                };
                Case {
                    topo,
                    hinges,
                    name,
                    gap,
                    label,
                    paper,
                }
            }));
        }
    }
    out
}

/// Runs Fig. 6: every gap of every robot in one pool (a blocked trial runs to the time limit, a
/// passing one stops early), then a row and a trajectory figure per gap.
pub(super) fn run(
    opts: &ReproOptions,
    report: &Report,
    progress: &dyn super::Progress,
    pool: &dyn super::TrialPool,
) -> Result<()> {
    let cases = cases(opts);
    let cfgs: Vec<TrialConfig> = cases
        .iter()
        .map(|c| TrialConfig {
            wall_stroke: opts.wall_stroke,
            ..limited(
                opts,
                &TrialConfig::new(c.topo, c.hinges, Scenario::Constriction { gap: c.gap }),
            )
        })
        .collect();
    let counts: Vec<usize> = cases
        .iter()
        .map(|c| fig6_trial_count(opts, c.topo))
        .collect();
    let set = progress.set_started(
        &format!("fig 6: {} channels", cases.len()),
        counts.iter().sum(),
    );
    let sets = pool.run(&cfgs, &counts, 1, &|_, r| {
        progress.trial_done(set, r, report.elapsed())
    })?;
    for (c, r) in cases.iter().zip(&sets) {
        let case = format!("constricted channel {}", c.label);
        report.publish(Row::trials("6", c.name, &case, c.paper, r))?;
        let g = Scenario::Constriction { gap: c.gap }
            .constriction(c.topo)
            .expect("a constriction scenario");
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
        let (centre, rad) = (g.source, g.source_radius);
        svg_series.push(Series {
            label: "source patch",
            points: (0..=40)
                .map(|k| {
                    let a = 2.0 * std::f64::consts::PI * k as f64 / 40.0;
                    [centre[0] + rad * a.dcos(), centre[1] + rad * a.dsin()]
                })
                .collect(),
            color: "#000",
        });
        let file = format!("fig6_{}_gap{:.3}.svg", c.topo.name(), c.gap);
        let title = format!("{}: constricted channel, {}", c.name, c.label);
        write(report.dir(), &file, &plane(&title, &svg_series))?;
        progress.log(&format!(
            "fig 6 {} {}: done ({:.0} s)",
            c.name,
            c.label,
            report.elapsed()
        ));
    }
    Ok(())
}
