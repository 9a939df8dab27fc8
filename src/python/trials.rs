//! The chemotaxis trials of `chemoswim eval high` for Python: one trial per call (a Ray task runs
//! one), and the `--json` document assembled from trials run anywhere.

use super::options::{self, overlay, py_err};
use crate::error::Result;
use crate::eval::{self, TrialConfig, TrialResult};
use crate::Topology;
use pyo3::prelude::*;

fn build_config(
    robot: &str,
    hinges: usize,
    scenario: &str,
    value: Option<f64>,
    cell: Option<f64>,
    options: &str,
) -> Result<TrialConfig> {
    let s = options::scenario(scenario, value, cell)?;
    let base = TrialConfig::new(Topology::parse(robot)?, hinges, s);
    let cfg: TrialConfig = overlay(&base, options, "eval_high")?;
    if let Some(b) = cfg.ring_box {
        b.for_robot(cfg.robot)?;
    }
    let robot = crate::Robot::new(cfg.robot, cfg.hinges, crate::AngleBox::Symmetric)?;
    let (nf, nq) = (cfg.force_points_per_link, cfg.quadrature_points_per_link);
    crate::SwimmerConfig::new(robot)
        .with_points(cfg.layout, nf, nq)
        .map_err(|e| e.context("nf / nq"))?;
    Ok(cfg)
}

/// The trial config of `eval high` as JSON: the scenario (with its `value` and vortex `cell`) and
/// the `TrialConfig` fields of `options` (`controller`, `max_time`, `wall_stroke`, `primitives`,
/// `ring_box`: the ring's only; `layout`, `force_points_per_link`, `quadrature_points_per_link`).
#[pyfunction]
#[pyo3(signature = (robot, hinges, scenario="static", value=None, cell=None, options="{}"))]
pub fn trial_config(
    robot: &str,
    hinges: usize,
    scenario: &str,
    value: Option<f64>,
    cell: Option<f64>,
    options: &str,
) -> PyResult<String> {
    let cfg = build_config(robot, hinges, scenario, value, cell, options).map_err(py_err)?;
    serde_json::to_string(&cfg).map_err(py_err)
}

/// Runs the trial of `seed` (GIL released) and returns its result as JSON.
#[pyfunction]
pub fn run_trial(py: Python<'_>, config: &str, seed: u64) -> PyResult<String> {
    let cfg: TrialConfig = serde_json::from_str(config).map_err(py_err)?;
    let r = py.detach(|| eval::run_trial(&cfg, seed)).map_err(py_err)?;
    serde_json::to_string(&r).map_err(py_err)
}

/// The `eval high --json` document of `config` and the trial results (JSON, in seed order).
#[pyfunction]
pub fn eval_high_document(config: &str, trials: Vec<String>) -> PyResult<String> {
    let cfg: TrialConfig = serde_json::from_str(config).map_err(py_err)?;
    let results = trials
        .iter()
        .map(|t| serde_json::from_str::<TrialResult>(t))
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(py_err)?;
    Ok(eval::eval_high_document(&cfg, &results).to_string())
}
