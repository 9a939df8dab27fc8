//! A batch of lower-level environments stepped in parallel (rayon) with the GIL released: the
//! engine of the Python vector environment.

use super::env::{fresh_low_env, low_config};
use super::options::{clipped_action, py_err};
use crate::env::low::{LowEnvConfig, LowLevelEnv, LOW_METRICS};
use crate::error::Error;
use crate::rl::env::ContinuingEnv;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use rayon::prelude::*;

/// `num_envs` lower-level environments of one config.
#[pyclass(module = "chemoswim._native")]
pub struct LowBatch {
    config: LowEnvConfig,
    envs: Vec<LowLevelEnv>,
}

type StepArrays<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
);

impl LowBatch {
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.config.hinges;
        let mut obs = vec![0.0; self.envs.len() * n];
        for (e, o) in self.envs.iter().zip(obs.chunks_mut(n)) {
            e.observe(o);
        }
        PyArray1::from_vec(py, obs).reshape([self.envs.len(), n])
    }
}

#[pymethods]
impl LowBatch {
    /// `LowBatch(robot, hinges, skill, options_json, num_envs)`.
    #[new]
    fn new(
        robot: &str,
        hinges: usize,
        skill: &str,
        options: &str,
        num_envs: usize,
    ) -> PyResult<Self> {
        if !(1..=4096).contains(&num_envs) {
            return Err(py_err(Error::invalid(format!(
                "num_envs must be in 1..=4096 (got {num_envs})"
            ))));
        }
        let config = low_config(robot, hinges, skill, options).map_err(py_err)?;
        let env = fresh_low_env(config, None).map_err(py_err)?;
        Ok(LowBatch {
            config,
            envs: vec![env; num_envs],
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Resets every environment (`seeds[i]` for environment `i`, as `LowEnv.reset`); returns the
    /// observations `(num_envs, N)`.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if seeds.len() != self.envs.len() {
            return Err(py_err(Error::invalid(format!(
                "{} seeds for {} environments",
                seeds.len(),
                self.envs.len()
            ))));
        }
        for (e, s) in self.envs.iter_mut().zip(seeds) {
            *e = fresh_low_env(self.config, s).map_err(py_err)?;
        }
        self.observations(py)
    }

    /// Resets environment `i` only; returns its observation.
    #[pyo3(signature = (i, seed=None))]
    fn reset_one<'py>(
        &mut self,
        py: Python<'py>,
        i: usize,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.envs.len();
        let e = self.envs.get_mut(i).ok_or_else(|| {
            py_err(Error::invalid(format!(
                "environment {i} out of range (0..{n})"
            )))
        })?;
        *e = fresh_low_env(self.config, seed).map_err(py_err)?;
        let mut obs = vec![0.0; self.config.hinges];
        e.observe(&mut obs);
        Ok(PyArray1::from_vec(py, obs))
    }

    /// One control step of every environment with `actions` `(num_envs, N)` (clipped to
    /// `[-1, 1]`), in parallel without the GIL: `(observations, rewards, metrics)`, metrics
    /// `(num_envs, 7)` in the order of `LowEnv.metric_names`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<StepArrays<'py>> {
        let (rows, n) = (self.envs.len(), self.config.hinges);
        let shape = actions.shape();
        if shape != [rows, n] {
            return Err(py_err(Error::invalid(format!(
                "actions have shape {shape:?}, expected [{rows}, {n}]"
            ))));
        }
        let mut clipped = vec![0.0; rows * n];
        let raw = actions.as_slice().map_err(py_err)?;
        for (i, (out, a)) in clipped.chunks_mut(n).zip(raw.chunks(n)).enumerate() {
            clipped_action(a, n, out)
                .map_err(|e| py_err(e.context(&format!("environment {i}"))))?;
        }
        let m = LOW_METRICS.len();
        let mut obs = vec![0.0; rows * n];
        let mut rewards = vec![0.0; rows];
        let mut metrics = vec![0.0; rows * m];
        let envs = &mut self.envs;
        py.detach(|| {
            envs.par_iter_mut()
                .zip(clipped.par_chunks(n))
                .zip(obs.par_chunks_mut(n))
                .zip(rewards.par_iter_mut())
                .zip(metrics.par_chunks_mut(m))
                .for_each(|((((e, a), o), r), mm)| {
                    *r = e.step(a, mm);
                    e.observe(o);
                });
        });
        Ok((
            PyArray1::from_vec(py, obs).reshape([rows, n])?,
            PyArray1::from_vec(py, rewards),
            PyArray1::from_vec(py, metrics).reshape([rows, m])?,
        ))
    }

    /// Centroids `(num_envs, 2)` and headings `(num_envs,)`.
    #[allow(clippy::type_complexity)]
    fn centroids_headings<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>)> {
        let (c, h): (Vec<[f64; 2]>, Vec<f64>) = self
            .envs
            .iter_mut()
            .map(|e| e.swimmer_mut().centroid_and_heading())
            .unzip();
        Ok((super::env::nodes_array(py, &c)?, PyArray1::from_vec(py, h)))
    }
}
