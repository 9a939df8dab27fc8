//! The crate's error type.
//!
//! Every public function that takes user input (configs, JSON, policy files, CLI arguments, JS calls)
//! returns `Result<_, Error>` with a message that names the offending field and says what is allowed,
//! so a user can act on it. Nothing in the library panics on user input: a panic inside WASM would
//! kill the worker that runs the simulation.

use std::fmt;

/// The error returned by every fallible chemoswim API.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// An argument, config field or JSON value is out of range or inconsistent.
    InvalidInput(String),
    /// A document (JSON config, policy file, checkpoint) could not be parsed.
    Parse(String),
    /// Reading or writing a file failed.
    Io(String),
    /// The linear system of the Stokes solve is singular (e.g. two links on top of each other).
    Singular(String),
    /// A request of a front end (an SDK call's arguments, a short-form config) is refused: the
    /// message names the call or the config and is shown as it is, with no category before it.
    Refused(String),
}

impl Error {
    /// Shorthand for an [`Error::InvalidInput`] with a formatted message.
    pub fn invalid(msg: impl Into<String>) -> Self {
        Error::InvalidInput(msg.into())
    }

    /// Shorthand for an [`Error::Refused`] with a formatted message.
    pub fn refused(msg: impl Into<String>) -> Self {
        Error::Refused(msg.into())
    }

    /// The same error with `what` (e.g. the CLI argument it came from) before its message.
    pub fn context(self, what: &str) -> Self {
        match self {
            Error::InvalidInput(m) => Error::InvalidInput(format!("{what}: {m}")),
            Error::Parse(m) => Error::Parse(format!("{what}: {m}")),
            Error::Io(m) => Error::Io(format!("{what}: {m}")),
            Error::Singular(m) => Error::Singular(format!("{what}: {m}")),
            Error::Refused(m) => Error::Refused(format!("{what}: {m}")),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidInput(m) => write!(f, "invalid input: {m}"),
            Error::Parse(m) => write!(f, "parse error: {m}"),
            Error::Io(m) => write!(f, "i/o error: {m}"),
            Error::Singular(m) => write!(f, "singular system: {m}"),
            Error::Refused(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for Error {}

impl From<serde_json::Error> for Error {
    fn from(e: serde_json::Error) -> Self {
        Error::Parse(e.to_string())
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::Io(e.to_string())
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that every number in `values` is finite, naming `what` in the error.
pub fn ensure_finite(what: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::invalid(format!(
            "{what}[{i}] is {} (all values must be finite numbers)",
            values[i]
        ))),
    }
}

/// Largest coordinate (in L) a position may have: a robot, a source or a start farther from the
/// origin than this is refused (there the link length is lost in the round-off of its position).
pub const MAX_COORDINATE: f64 = 1e6;

/// Checks that every number in `values` is finite and at most `max` in magnitude, naming `what`.
pub fn ensure_bounded(what: &str, values: &[f64], max: f64) -> Result<()> {
    ensure_finite(what, values)?;
    match values.iter().position(|v| v.abs() > max) {
        None => Ok(()),
        Some(i) => Err(Error::invalid(format!(
            "{what}[{i}] is {} (at most {max:e} in magnitude)",
            values[i]
        ))),
    }
}

impl From<crate::rl::error::RlError> for Error {
    fn from(e: crate::rl::error::RlError) -> Self {
        Error::InvalidInput(e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refused_request_reads_as_its_message() {
        let e = Error::refused("step(n): n must be an integer in [1, 10000] (got 0)");
        assert_eq!(
            e.to_string(),
            "step(n): n must be an integer in [1, 10000] (got 0)"
        );
        assert_eq!(
            e.context("sdk").to_string(),
            "sdk: step(n): n must be an integer in [1, 10000] (got 0)"
        );
        assert_eq!(Error::invalid("x").to_string(), "invalid input: x");
    }
}
