//! How a command fails, and the exit status that says so: 2 for a usage error (bad arguments or
//! input files, refused before anything runs), 1 for a runtime failure (a file that cannot be
//! written, a solve that fails), 128 + the signal for a training run stopped by SIGINT or SIGTERM
//! (after it wrote its checkpoint).

use chemoswim::Error;
use std::fmt;

/// Exit status of a usage error.
pub const USAGE: i32 = 2;
/// Exit status of a runtime failure.
pub const RUNTIME: i32 = 1;

/// A failed command.
#[derive(Debug)]
pub enum Failure {
    /// Bad arguments or input files.
    Usage(Error),
    /// The run itself failed.
    Runtime(Error),
    /// Stopped by this signal after writing its state (the message is already printed).
    Interrupted(i32),
}

impl Failure {
    /// The process exit status.
    pub fn code(&self) -> i32 {
        match self {
            Failure::Usage(_) => USAGE,
            Failure::Runtime(_) => RUNTIME,
            Failure::Interrupted(signal) => 128 + signal,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Usage(e) | Failure::Runtime(e) => write!(f, "{e}"),
            Failure::Interrupted(s) => write!(f, "stopped by signal {s}"),
        }
    }
}

/// By kind: invalid or unparsable input is a usage error, a failed file operation or solve a
/// runtime failure. Call sites that know better say so with [`Stage`].
impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        match e {
            Error::InvalidInput(_) | Error::Parse(_) | Error::Refused(_) => Failure::Usage(e),
            Error::Io(_) | Error::Singular(_) => Failure::Runtime(e),
        }
    }
}

impl From<serde_json::Error> for Failure {
    fn from(e: serde_json::Error) -> Self {
        Failure::Runtime(e.into())
    }
}

impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Self {
        Failure::Runtime(e.into())
    }
}

/// Marks where an error comes from.
pub trait Stage<T> {
    /// From the user's arguments or input files (an unreadable `--ppo` file is one): exit 2.
    fn usage(self) -> Result<T, Failure>;
    /// From the run (an invalid value the run itself produced is one): exit 1.
    fn runtime(self) -> Result<T, Failure>;
}

impl<T> Stage<T> for Result<T, Error> {
    fn usage(self) -> Result<T, Failure> {
        self.map_err(Failure::Usage)
    }

    fn runtime(self) -> Result<T, Failure> {
        self.map_err(Failure::Runtime)
    }
}
