//! Config options from Python: a JSON object of fields laid over a library default, and the
//! mapping of library errors to Python exceptions.

use crate::error::Error;
use crate::eval::Scenario;
use crate::renamed::{current_keys, RenamedKeys};
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::Value;

/// A library error as a Python `ValueError` carrying its message.
pub fn py_err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `base` with the fields of the JSON object `options` replaced (`what` names the config in errors;
/// an old name of a renamed field replaces the field, [`crate::renamed`]).
pub fn overlay<T: Serialize + DeserializeOwned + RenamedKeys>(
    base: &T,
    options: &str,
    what: &str,
) -> Result<T, Error> {
    let opts: Value =
        serde_json::from_str(options).map_err(|e| Error::Parse(format!("{what} options: {e}")))?;
    let Value::Object(mut opts) = opts else {
        return Err(Error::invalid(format!(
            "{what} options must be a JSON object"
        )));
    };
    current_keys::<T>(&mut opts, what)?;
    let mut v = serde_json::to_value(base)?;
    let obj = v
        .as_object_mut()
        .ok_or_else(|| Error::invalid(format!("{what} is not a JSON object")))?;
    for (k, x) in opts {
        obj.insert(k, x);
    }
    serde_json::from_value(v).map_err(|e| Error::invalid(format!("{what}: {e}")))
}

/// A finite action of length `n`, clipped to `[-1, 1]` (the action space of the environments).
pub fn clipped_action(action: &[f64], n: usize, out: &mut [f64]) -> Result<(), Error> {
    if action.len() != n {
        return Err(Error::invalid(format!(
            "action has {} entries, expected {n} (one per hinge)",
            action.len()
        )));
    }
    if let Some(i) = action.iter().position(|a| !a.is_finite()) {
        return Err(Error::invalid(format!(
            "action[{i}] is not a finite number"
        )));
    }
    for (o, a) in out.iter_mut().zip(action) {
        *o = a.clamp(-1.0, 1.0);
    }
    Ok(())
}

/// The scenario `name` with its parameter `value` and, for the vortex, the cell size `cell`.
pub fn scenario(name: &str, value: Option<f64>, cell: Option<f64>) -> Result<Scenario, Error> {
    let s = Scenario::parse(name, value)?;
    match cell {
        Some(c) => s.with_cell(c).map_err(|e| e.context("cell")),
        None => Ok(s),
    }
}
