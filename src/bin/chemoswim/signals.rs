//! SIGINT and SIGTERM during `train`: the first asks the run to stop after its current iteration
//! (it then writes its checkpoint and exits with 128 + the signal); a second one exits at once
//! (the last checkpoint written stays valid: checkpoints are written whole, then renamed).

use chemoswim::Error;
use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

/// A stop requested by a signal.
pub struct StopFlag {
    requested: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

impl StopFlag {
    /// Installs the handlers of SIGINT and SIGTERM.
    pub fn install() -> Result<Self, Error> {
        let requested = Arc::new(AtomicBool::new(false));
        let signal = Arc::new(AtomicUsize::new(0));
        let fail = |e: std::io::Error| Error::Io(format!("installing the signal handlers: {e}"));
        for s in [SIGINT, SIGTERM] {
            // in this order: a second signal finds the flag already set and exits
            signal_hook::flag::register_conditional_shutdown(s, 128 + s, requested.clone())
                .map_err(fail)?;
            signal_hook::flag::register_usize(s, signal.clone(), s as usize).map_err(fail)?;
            signal_hook::flag::register(s, requested.clone()).map_err(fail)?;
        }
        Ok(StopFlag { requested, signal })
    }

    /// The signal that asked to stop, if one did.
    pub fn signal(&self) -> Option<i32> {
        self.requested
            .load(Ordering::SeqCst)
            .then(|| self.signal.load(Ordering::SeqCst) as i32)
    }
}

/// The conventional name of a signal this module handles.
pub fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}
