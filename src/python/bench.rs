//! Native reference figures for the Python step cost: `chemoswim bench` and a random-action
//! rollout of the lower-level environment with no Python in the loop.

use super::env::{fresh_low_env, low_config};
use super::options::py_err;
use crate::rl::env::ContinuingEnv;
use crate::rng::Rng;
use pyo3::prelude::*;
use std::time::Instant;

/// `chemoswim bench --json --seconds S` (free space) as JSON.
#[pyfunction]
pub fn bench(py: Python<'_>, seconds: f64) -> PyResult<String> {
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= 60.0) {
        return Err(py_err("seconds must be in (0, 60]"));
    }
    let report = py.detach(|| crate::bench::run(seconds)).map_err(py_err)?;
    serde_json::to_string(&report).map_err(py_err)
}

/// Seconds per control step of `steps` uniform random actions in `[-1, 1]^N` on the lower-level
/// environment (`options` as `LowEnv`), started from the perturbed shape of `seed`, in Rust.
#[pyfunction]
#[pyo3(signature = (robot, hinges, skill="propel", options="{}", steps=200, seed=0))]
pub fn random_rollout_seconds_per_step(
    py: Python<'_>,
    robot: &str,
    hinges: usize,
    skill: &str,
    options: &str,
    steps: usize,
    seed: u64,
) -> PyResult<f64> {
    if steps == 0 {
        return Err(py_err("steps must be >= 1"));
    }
    let config = low_config(robot, hinges, skill, options).map_err(py_err)?;
    let mut env = fresh_low_env(config, Some(seed)).map_err(py_err)?;
    Ok(py.detach(|| {
        let mut rng = Rng::new(seed);
        let mut action = vec![0.0; hinges];
        let mut obs = vec![0.0; hinges];
        let mut metrics = vec![0.0; crate::env::low::LOW_METRICS.len()];
        let start = Instant::now();
        for _ in 0..steps {
            action
                .iter_mut()
                .for_each(|a| *a = 2.0 * rng.uniform() - 1.0);
            env.step(&action, &mut metrics);
            env.observe(&mut obs);
        }
        start.elapsed().as_secs_f64() / steps as f64
    }))
}
