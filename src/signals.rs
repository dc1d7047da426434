//! Termination signals. The first SIGINT, SIGTERM, SIGHUP or SIGQUIT stops
//! a run after its current step: the run keeps its history, marks its
//! folder and exits with 128 + the signal's number. A second one ends the
//! process at once with that status (the folder keeps its INCOMPLETE
//! marker). A signal inherited as ignored stays ignored: a script's `cmd &`
//! ignores SIGINT, `nohup` ignores SIGHUP, and both mean it.

use std::sync::atomic::AtomicBool;

use signal_hook::consts::signal::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};

use crate::failure::Failure;
use crate::stop_flags::{RECEIVED, STOP};

/// The signals that stop a run.
const STOPPING: [i32; 4] = [SIGINT, SIGTERM, SIGHUP, SIGQUIT];

/// Installs the handlers of the signals not inherited as ignored; returns
/// the flag a run polls.
pub fn install() -> Result<&'static AtomicBool, Failure> {
    let ignored = ignored_signals();
    for signal in STOPPING {
        if ignored.contains(&signal) {
            continue;
        }
        let status = 128 + signal;
        // The shutdown goes first: it sees the flag the first signal set.
        signal_hook::flag::register_conditional_shutdown(signal, status, &STOP)
            .and_then(|_| signal_hook::flag::register_usize(signal, &RECEIVED, signal as usize))
            .and_then(|_| signal_hook::flag::register(signal, &STOP))
            .map_err(|e| {
                Failure::failed(format!(
                    "cannot install the handler of signal {signal}: {e}"
                ))
            })?;
    }
    Ok(&STOP)
}

/// The stopping signals this process inherited as ignored, from the
/// `SigIgn` mask of `/proc/self/status` (bit n - 1 for signal n); none
/// where the system has no such file.
fn ignored_signals() -> Vec<i32> {
    let Ok(status) = std::fs::read_to_string("/proc/self/status") else {
        return Vec::new();
    };
    let mask = status
        .lines()
        .find_map(|l| l.strip_prefix("SigIgn:"))
        .and_then(|hex| u64::from_str_radix(hex.trim(), 16).ok())
        .unwrap_or(0);
    STOPPING
        .into_iter()
        .filter(|s| mask >> (s - 1) & 1 == 1)
        .collect()
}
