//! The single error type of the RL module.
//!
//! Files (policies, checkpoints, configs) come from users and browsers, so
//! loading must never panic: every problem becomes an [`RlError`] whose message
//! names the offending field, e.g. `invalid policy file: actor.layers[1].bias has
//! length 3, expected 64`. Programming errors (wrong slice lengths passed to an
//! allocation-free hot path) are still asserted, as is idiomatic.

use std::fmt;

/// Error returned by configuration validation and by all loaders.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RlError {
    /// The text is not valid JSON or does not have the expected structure.
    Json(String),
    /// The JSON is well-formed but its content is invalid (wrong format tag, version,
    /// shapes, non-finite numbers, …).
    Invalid(String),
    /// A configuration value is out of range.
    Config(String),
}

impl fmt::Display for RlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RlError::Json(m) => write!(f, "malformed JSON: {m}"),
            RlError::Invalid(m) => write!(f, "invalid file: {m}"),
            RlError::Config(m) => write!(f, "invalid configuration: {m}"),
        }
    }
}

impl std::error::Error for RlError {}
