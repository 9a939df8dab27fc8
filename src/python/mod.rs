//! Python bindings (`--features python`; built by maturin as `chemoswim._native`, docs/python.md).
//!
//! Thin wrappers over the library: the environments ([`env`]), a batch of lower-level
//! environments stepped in parallel without the GIL ([`batch`]), policy files ([`policy`]) and
//! the chemotaxis trials of `eval high` ([`trials`]), `repro` with its trials run by Python
//! ([`repro`]) and native step costs ([`bench`]). Options arrive as a JSON object of config
//! fields laid over the library's defaults ([`options`]); errors become `ValueError`s.

mod batch;
mod bench;
mod env;
mod options;
mod policy;
mod repro;
mod trials;

use pyo3::prelude::*;

/// The extension module `chemoswim._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<env::LowEnv>()?;
    m.add_class::<env::HighEnv>()?;
    m.add_class::<batch::LowBatch>()?;
    m.add_class::<policy::RustPolicy>()?;
    m.add_function(wrap_pyfunction!(trials::trial_config, m)?)?;
    m.add_function(wrap_pyfunction!(trials::run_trial, m)?)?;
    m.add_function(wrap_pyfunction!(trials::eval_high_document, m)?)?;
    m.add_function(wrap_pyfunction!(repro::repro, m)?)?;
    m.add_function(wrap_pyfunction!(policy::shipped_policy, m)?)?;
    m.add_function(wrap_pyfunction!(policy::shipped_policy_names, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench, m)?)?;
    m.add_function(wrap_pyfunction!(bench::random_rollout_seconds_per_step, m)?)?;
    Ok(())
}
