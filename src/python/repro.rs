//! `chemoswim repro` for Python: the run of the library ([`crate::repro::run_on`]) with its trials
//! handed to a Python callable (the Ray runner of `chemoswim.ray.repro` submits them as tasks), so a
//! cluster runs the trials and this process writes the same `results/` the CLI writes.

use super::options::py_err;
use crate::dynamics::WallStroke;
use crate::error::{Error, Result};
use crate::eval::{TrialConfig, TrialDone, TrialResult};
use crate::repro::{Figure, Progress, ReproOptions, TrialPool};
use crate::stokes::PointLayout;
use crate::{RingBox, Topology};
use pyo3::prelude::*;
use serde::Deserialize;

/// A figure as Python names it: a number (2 to 6) or `"higher"`.
#[derive(Deserialize)]
#[serde(untagged)]
enum FigureName {
    Number(u64),
    Name(String),
}

/// The options of `chemoswim repro` as Python passes them (JSON; unknown fields are refused).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Request {
    #[serde(default)]
    quick: bool,
    #[serde(default)]
    figures: Vec<FigureName>,
    trials: Option<usize>,
    robot: Option<Topology>,
    max_time: Option<f64>,
    #[serde(default)]
    gaps: Vec<f64>,
    #[serde(default)]
    wall_stroke: WallStroke,
    #[serde(default)]
    layout: PointLayout,
    ring_box: Option<RingBox>,
    force_points_per_link: Option<usize>,
    quadrature_points_per_link: Option<usize>,
    #[serde(default)]
    authors: bool,
    #[serde(default)]
    slow: Option<crate::repro::SlowChain>,
}

impl Request {
    /// The library's options, checked as the CLI checks its arguments.
    fn options(self) -> Result<ReproOptions> {
        let figures = self
            .figures
            .iter()
            .map(|f| {
                let name = match f {
                    FigureName::Number(n) => n.to_string(),
                    FigureName::Name(s) => s.clone(),
                };
                name.parse::<Figure>().map_err(|_| {
                    Error::invalid(format!(
                        "figures: {name} is not a part of the reproduction (2 to 6, or \"higher\")"
                    ))
                })
            })
            .collect::<Result<Vec<_>>>()?;
        if self.trials == Some(0) {
            return Err(Error::invalid("trials must be at least 1"));
        }
        if let Some(t) = self.max_time.filter(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(Error::invalid(format!(
                "max_time must be a positive number (got {t})"
            )));
        }
        if let Some(g) = self.gaps.iter().find(|g| !g.is_finite()) {
            return Err(Error::invalid(format!("gaps: {g} is not a finite number")));
        }
        Ok(ReproOptions {
            quick: self.quick,
            figures,
            trials: self.trials,
            robot: self.robot,
            max_time: self.max_time,
            gaps: self.gaps,
            wall_stroke: self.wall_stroke,
            layout: self.layout,
            ring_box: self.ring_box,
            force_points_per_link: self.force_points_per_link,
            quadrature_points_per_link: self.quadrature_points_per_link,
            authors: self.authors,
            slow: self.slow,
            commit: env!("CHEMOSWIM_COMMIT").into(),
        })
    }
}

/// Trials run by a Python callable `submit(configs, counts, seed0)`: `configs` the trial configs
/// as JSON, it returns per config the `counts[c]` results of seeds `seed0 ..` as JSON.
struct PythonPool {
    submit: Py<PyAny>,
}

impl TrialPool for PythonPool {
    fn run(
        &self,
        cfgs: &[TrialConfig],
        counts: &[usize],
        seed0: u64,
        done: &TrialDone,
    ) -> Result<Vec<Vec<TrialResult>>> {
        let configs = cfgs
            .iter()
            .map(serde_json::to_string)
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let sets: Vec<Vec<String>> = Python::attach(|py| {
            self.submit
                .call1(py, (configs, counts.to_vec(), seed0))?
                .extract(py)
        })
        .map_err(|e| Error::invalid(format!("the trial runner failed: {e}")))?;
        let mut out = Vec::with_capacity(sets.len());
        for (c, set) in sets.iter().enumerate() {
            let mut trials = Vec::with_capacity(set.len());
            for t in set {
                let r: TrialResult = serde_json::from_str(t).map_err(|e| {
                    Error::Parse(format!("a trial result from the trial runner: {e}"))
                })?;
                done(c, &r);
                trials.push(r);
            }
            out.push(trials);
        }
        Ok(out)
    }
}

/// Progress as the CLI prints it without a terminal: whole lines on stderr.
struct Lines;

impl Progress for Lines {
    fn log(&self, line: &str) {
        eprintln!("{line}");
    }

    fn set_started(&self, name: &str, trials: usize) -> usize {
        eprintln!("{name}: {trials} trials");
        0
    }

    fn trial_done(&self, _set: usize, r: &TrialResult, seconds: f64) {
        let outcome = if r.success { "reached" } else { "not reached" };
        eprintln!("  trial seed {}: {outcome} ({seconds:.0} s)", r.seed);
    }
}

/// Runs `chemoswim repro` with the options `options` (JSON: `quick`, `figures`, `trials`, `robot`,
/// `max_time`, `gaps`, `wall_stroke`, `layout`, `ring_box`), writing `out`, with every chemotaxis trial run by `submit`
/// (see [`PythonPool`]); the GIL is released except while `submit` runs.
#[pyfunction]
pub fn repro(py: Python<'_>, options: &str, out: &str, submit: Py<PyAny>) -> PyResult<()> {
    let req: Request =
        serde_json::from_str(options).map_err(|e| py_err(format!("repro options: {e}")))?;
    let opts = req.options().map_err(py_err)?;
    let pool = PythonPool { submit };
    let dir = std::path::Path::new(out);
    py.detach(|| crate::repro::run_on(&opts, dir, &Lines, &pool))
        .map_err(py_err)
}
