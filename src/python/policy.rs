//! Policy files for Python: the Rust forward pass (the reference the NumPy one is tested
//! against) and the check that an exported file loads as the CLI and the browser load it.

use super::options::py_err;
use crate::control::pretrained;
use crate::rl::env::ActionSpace;
use crate::rl::policy::Policy;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

/// A policy file loaded by the library ([`Policy::from_json`]).
#[pyclass(module = "chemoswim._native")]
pub struct RustPolicy {
    policy: Policy,
    buf: Vec<f64>,
}

#[pymethods]
impl RustPolicy {
    /// Parses and checks a policy JSON document (errors name the field at fault).
    #[new]
    fn new(json: &str) -> PyResult<Self> {
        let policy = Policy::from_json(json).map_err(py_err)?;
        Ok(RustPolicy {
            buf: vec![0.0; policy.observation_size()],
            policy,
        })
    }

    /// Observation length.
    #[getter]
    fn observation_size(&self) -> usize {
        self.policy.observation_size()
    }

    /// The policy as JSON, written by the library (shortest round-trip numbers).
    fn to_json(&self) -> PyResult<String> {
        self.policy.to_json().map_err(py_err)
    }

    /// The actor's raw outputs (action means, or logits) on the normalised observation.
    fn actor_output<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let obs = self.checked(obs.as_slice()?)?;
        match self.policy.obs_norm() {
            Some(n) => n.normalize(&obs, &mut self.buf),
            None => self.buf.copy_from_slice(&obs),
        }
        let actor = self.policy.actor();
        let mut ws = actor.workspace();
        Ok(PyArray1::from_slice(py, actor.forward(&self.buf, &mut ws)))
    }

    /// The greedy action (continuous: clipped means; discrete: `[index]`).
    fn act_deterministic<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let obs = self.checked(obs.as_slice()?)?;
        let mut out = vec![0.0; self.policy.action_space().action_len()];
        self.policy.act_deterministic(&obs, &mut out);
        Ok(PyArray1::from_vec(py, out))
    }

    /// The critic's value, if the file has a critic.
    fn value(&mut self, obs: PyReadonlyArray1<'_, f64>) -> PyResult<Option<f64>> {
        let obs = self.checked(obs.as_slice()?)?;
        Ok(self.policy.value(&obs))
    }

    /// `("continuous", n)` or `("discrete", k)`.
    #[getter]
    fn action_space(&self) -> (&'static str, usize) {
        match self.policy.action_space() {
            ActionSpace::Continuous(n) => ("continuous", n),
            ActionSpace::Discrete(k) => ("discrete", k),
        }
    }
}

impl RustPolicy {
    fn checked(&self, obs: &[f64]) -> PyResult<Vec<f64>> {
        let n = self.policy.observation_size();
        if obs.len() != n {
            return Err(py_err(format!(
                "observation has {} entries, expected {n}",
                obs.len()
            )));
        }
        Ok(obs.to_vec())
    }
}

/// The JSON of the shipped policy `name` (compiled into the extension).
#[pyfunction]
pub fn shipped_policy(name: &str) -> PyResult<String> {
    pretrained::load(name)
        .and_then(|p| Ok(p.to_json()?))
        .map_err(py_err)
}

/// Names of the shipped policies.
#[pyfunction]
pub fn shipped_policy_names() -> Vec<&'static str> {
    pretrained::names()
}
