//! The flags the signal handlers set ([`crate::signals`]): the stop a run
//! polls and the last stopping signal received, which the exit status
//! ([`crate::failure`]) reads.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Set by the first stopping signal: the run stops after its current step.
pub static STOP: AtomicBool = AtomicBool::new(false);

/// The last stopping signal received, 0 before any.
pub static RECEIVED: AtomicUsize = AtomicUsize::new(0);

/// The stopping signal received, if any.
pub fn received() -> Option<i32> {
    i32::try_from(RECEIVED.load(Ordering::SeqCst))
        .ok()
        .filter(|s| *s != 0)
}
