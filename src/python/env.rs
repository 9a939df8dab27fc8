//! The lower-level (`Swim-v0`) and higher-level (`Chemotaxis-v0`) environments for Python.

use super::options::{self, clipped_action, overlay, py_err};
use crate::control::evaluate::perturbed_shape;
use crate::control::{pretrained, PrimitiveLibrary};
use crate::env::high::{HighEnvConfig, HighLevelEnv, HIGH_METRICS};
use crate::env::low::{LowEnvConfig, LowLevelEnv, Skill, LOW_METRICS};
use crate::error::{Error, Result};
use crate::rl::env::ContinuingEnv;
use crate::Topology;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;

/// The lower-level config: the library's defaults for the robot and skill, `options` laid over.
pub fn low_config(robot: &str, hinges: usize, skill: &str, options: &str) -> Result<LowEnvConfig> {
    let base = LowEnvConfig::new(Topology::parse(robot)?, hinges, Skill::parse(skill)?);
    let config: LowEnvConfig = overlay(&base, options, "Swim-v0")?;
    config.validate()?;
    Ok(config)
}

/// A lower-level environment at its start: straight (chain) or regular (ring) without a seed, the
/// [`perturbed_shape`] of `seed` with one (in a straight channel the start is always the flat one:
/// the walls leave no room to perturb it).
pub fn fresh_low_env(config: LowEnvConfig, seed: Option<u64>) -> Result<LowLevelEnv> {
    let mut env = LowLevelEnv::new(config)?;
    if let (Some(seed), None) = (seed, config.straight_channel) {
        let mut state = env.save();
        state.swimmer.theta = perturbed_shape(&config.robot()?, seed);
        env.restore(&state)?;
    }
    Ok(env)
}

/// Node positions `(M, 2)` as a NumPy array.
pub fn nodes_array<'py>(
    py: Python<'py>,
    nodes: &[[f64; 2]],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = nodes.iter().flat_map(|p| [p[0], p[1]]).collect();
    PyArray1::from_vec(py, flat).reshape([nodes.len(), 2])
}

/// The lower-level environment ([`LowLevelEnv`]): joint angles in, hinge rates out, pressure reward.
#[pyclass(module = "chemoswim._native")]
pub struct LowEnv {
    config: LowEnvConfig,
    env: LowLevelEnv,
    obs: Vec<f64>,
    action: Vec<f64>,
    metrics: Vec<f64>,
    nodes: Vec<[f64; 2]>,
}

#[pymethods]
impl LowEnv {
    /// `LowEnv(robot, hinges, skill, options_json)`: `options_json` holds `LowEnvConfig` fields.
    #[new]
    fn new(robot: &str, hinges: usize, skill: &str, options: &str) -> PyResult<Self> {
        let config = low_config(robot, hinges, skill, options).map_err(py_err)?;
        let env = fresh_low_env(config, None).map_err(py_err)?;
        Ok(LowEnv {
            config,
            env,
            obs: vec![0.0; hinges],
            action: vec![0.0; hinges],
            metrics: vec![0.0; LOW_METRICS.len()],
            nodes: Vec::new(),
        })
    }

    /// The config as JSON (every field, defaults included).
    #[getter]
    fn config_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.config).map_err(py_err)
    }

    /// Hinges `N`.
    #[getter]
    fn hinges(&self) -> usize {
        self.config.hinges
    }

    /// Lower and upper bound of every joint angle (the box of the skill).
    #[getter]
    fn bounds(&self) -> (f64, f64) {
        self.env.swimmer().robot().bounds()
    }

    /// Names of the per-step metrics.
    #[getter]
    fn metric_names(&self) -> Vec<&'static str> {
        LOW_METRICS.to_vec()
    }

    /// Simulated time.
    #[getter]
    fn time(&self) -> f64 {
        self.env.swimmer().state().time
    }

    /// Steps where the Stokes solve failed (treated as null steps with zero reward).
    #[getter]
    fn failures(&self) -> u64 {
        self.env.failures()
    }

    /// Back to the start (see [`fresh_low_env`]); returns the observation.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.env = fresh_low_env(self.config, seed).map_err(py_err)?;
        Ok(self.observe(py))
    }

    /// The joint angles.
    fn observe<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.env.observe(&mut self.obs);
        PyArray1::from_slice(py, &self.obs)
    }

    /// One control step with `action` (clipped to `[-1, 1]`): `(observation, reward, metrics)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, Bound<'py, PyArray1<f64>>)> {
        clipped_action(action.as_slice()?, self.config.hinges, &mut self.action).map_err(py_err)?;
        let reward = self.env.step(&self.action, &mut self.metrics);
        Ok((
            self.observe(py),
            reward,
            PyArray1::from_slice(py, &self.metrics),
        ))
    }

    /// Node positions `(M, 2)`.
    fn nodes<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.env.swimmer_mut().node_positions(&mut self.nodes);
        nodes_array(py, &self.nodes)
    }

    /// Centroid and heading.
    fn centroid_heading(&mut self) -> ([f64; 2], f64) {
        self.env.swimmer_mut().centroid_and_heading()
    }
}

/// The higher-level config of a scenario (`static`, `disturbed`, `vortex`, `constriction` with its
/// `value`, vortex `cell`), `options` laid over.
pub fn high_config(
    robot: &str,
    hinges: usize,
    scenario: &str,
    value: Option<f64>,
    cell: Option<f64>,
    options: &str,
) -> Result<HighEnvConfig> {
    let base = options::scenario(scenario, value, cell)?
        .training_config(Topology::parse(robot)?, hinges)?;
    overlay(&base, options, "Chemotaxis-v0")
}

/// The higher-level environment ([`HighLevelEnv`]) over the shipped (or configured) primitives.
#[pyclass(module = "chemoswim._native")]
pub struct HighEnv {
    config: HighEnvConfig,
    library: PrimitiveLibrary,
    env: HighLevelEnv,
    obs: Vec<f64>,
    metrics: Vec<f64>,
    nodes: Vec<[f64; 2]>,
}

fn build_high(
    config: &HighEnvConfig,
    library: &PrimitiveLibrary,
    seed: u64,
) -> Result<HighLevelEnv> {
    HighLevelEnv::new(config.clone(), library.clone(), seed)
}

#[pymethods]
impl HighEnv {
    /// `HighEnv(robot, hinges, scenario, value, cell, options_json, seed)`.
    #[new]
    #[pyo3(signature = (robot, hinges, scenario="static", value=None, cell=None, options="{}", seed=0))]
    fn new(
        robot: &str,
        hinges: usize,
        scenario: &str,
        value: Option<f64>,
        cell: Option<f64>,
        options: &str,
        seed: u64,
    ) -> PyResult<Self> {
        let build = || -> Result<(HighEnvConfig, PrimitiveLibrary, HighLevelEnv)> {
            let config = high_config(robot, hinges, scenario, value, cell, options)?;
            let library =
                pretrained::library_from(config.robot, config.hinges, &config.primitives)?;
            let env = build_high(&config, &library, seed)?;
            Ok((config, library, env))
        };
        let (config, library, env) = build().map_err(py_err)?;
        let n = env.observation_size();
        Ok(HighEnv {
            config,
            library,
            env,
            obs: vec![0.0; n],
            metrics: vec![0.0; HIGH_METRICS.len()],
            nodes: Vec::new(),
        })
    }

    /// The config as JSON.
    #[getter]
    fn config_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.config).map_err(py_err)
    }

    /// Observation length: hinges + nodes (log concentrations) + primitives (one-hot pick).
    #[getter]
    fn observation_size(&self) -> usize {
        self.obs.len()
    }

    /// Hinges `N`.
    #[getter]
    fn hinges(&self) -> usize {
        self.config.hinges
    }

    /// Number of primitives (the one-hot part of the observation).
    #[getter]
    fn primitives(&self) -> usize {
        self.library.len()
    }

    /// Joint-angle bounds.
    #[getter]
    fn bounds(&self) -> (f64, f64) {
        self.env.swimmer().robot().bounds()
    }

    /// Names of the per-step metrics.
    #[getter]
    fn metric_names(&self) -> Vec<&'static str> {
        HIGH_METRICS.to_vec()
    }

    /// Simulated time.
    #[getter]
    fn time(&self) -> f64 {
        self.env.swimmer().state().time
    }

    /// Times the target was reached (and the sources relocated).
    #[getter]
    fn reached(&self) -> u64 {
        self.env.reached()
    }

    /// A new start drawn with `seed` (robot at the origin, target in a random direction).
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.env = build_high(&self.config, &self.library, seed).map_err(py_err)?;
        Ok(self.observe(py))
    }

    /// The observation.
    fn observe<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.env.observe(&mut self.obs);
        PyArray1::from_slice(py, &self.obs)
    }

    /// One decision (`action` in 0, 1, 2: shift the coarse pick by -1, 0, +1): runs the primitive
    /// for the interval and returns `(observation, reward, metrics)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, Bound<'py, PyArray1<f64>>)> {
        if !(0..3).contains(&action) {
            return Err(py_err(Error::invalid(format!(
                "action must be 0, 1 or 2 (got {action})"
            ))));
        }
        let env = &mut self.env;
        let metrics = &mut self.metrics;
        let reward = py.detach(|| env.step(&[action as f64], metrics));
        Ok((
            self.observe(py),
            reward,
            PyArray1::from_slice(py, &self.metrics),
        ))
    }

    /// Node positions `(M, 2)`.
    fn nodes<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.env.swimmer_mut().node_positions(&mut self.nodes);
        nodes_array(py, &self.nodes)
    }

    /// Centroid and heading.
    fn centroid_heading(&mut self) -> ([f64; 2], f64) {
        self.env.swimmer_mut().centroid_and_heading()
    }

    /// Positions of the sources now (target first).
    fn sources(&self) -> Vec<[f64; 2]> {
        let t = self.env.swimmer().state().time;
        self.env
            .concentration()
            .sources
            .iter()
            .map(|s| s.position_at(t))
            .collect()
    }

    /// Distance from the centroid to the target.
    fn distance_to_target(&mut self) -> f64 {
        self.env.distance_to_target()
    }
}
