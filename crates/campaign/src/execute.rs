//! The runs of a campaign folder spread over a pool of threads: each run
//! is written as it finishes, so an interruption loses only the runs in
//! flight, and `--resume` picks up what is pending.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use rayon::prelude::*;

use crate::error::CampaignError;
use crate::folder::CampaignFolder;
use crate::spec::Campaign;

/// How the pending runs went.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Runs written (finished or failed).
    pub done: u64,
    /// Of them, runs that failed.
    pub failed: u64,
    /// Runs this call was to do.
    pub pending: u64,
}

/// Most runs flown at once (`--jobs`): each takes a thread, started
/// before the first run, so a pool far past the cores only costs time.
pub const MAX_JOBS: usize = 1024;

/// The threads `jobs` asks for (0: one per core), refused above
/// [`MAX_JOBS`] before any work.
pub fn threads(jobs: usize) -> Result<usize, CampaignError> {
    match jobs {
        0 => Ok(std::thread::available_parallelism().map_or(1, usize::from)),
        n if n > MAX_JOBS => Err(CampaignError::Input(format!(
            "--jobs {n}: at most {MAX_JOBS} runs fly at once (a thread each; this machine has \
             {} cores)",
            std::thread::available_parallelism().map_or(1, usize::from)
        ))),
        n => Ok(n),
    }
}

/// Flies `folder`'s pending runs of `campaign` on `jobs` threads (0: one
/// per core; never more than the runs pending), calling `report` after
/// each run is written; stops starting runs once `stop` is set (the runs
/// in flight stop at their next step and are not written).
pub fn fly_pending(
    campaign: &Campaign,
    folder: &CampaignFolder,
    jobs: usize,
    stop: &AtomicBool,
    report: &(dyn Fn(Progress) + Sync),
) -> Result<Progress, CampaignError> {
    let pending = folder.pending();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads(jobs)?.min(pending.len()).max(1))
        .build()
        .map_err(|e| CampaignError::Io(format!("cannot start the run threads: {e}")))?;
    let (done, failed) = (AtomicU64::new(0), AtomicU64::new(0));
    let first_error: Mutex<Option<CampaignError>> = Mutex::new(None);
    let total = pending.len() as u64;
    pool.install(|| {
        pending.par_iter().with_max_len(1).for_each(|&index| {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            let Some(run) = campaign.fly(index, stop) else {
                return;
            };
            if let Err(e) = folder.record(&run) {
                // A folder that refuses a file stops the campaign.
                stop.store(true, Ordering::Relaxed);
                if let Ok(mut slot) = first_error.lock() {
                    slot.get_or_insert(e);
                }
                return;
            }
            if run.error.is_some() {
                failed.fetch_add(1, Ordering::Relaxed);
            }
            let done = done.fetch_add(1, Ordering::Relaxed) + 1;
            report(Progress {
                done,
                failed: failed.load(Ordering::Relaxed),
                pending: total,
            });
        });
    });
    if let Some(e) = first_error.into_inner().ok().flatten() {
        return Err(e);
    }
    Ok(Progress {
        done: done.into_inner(),
        failed: failed.into_inner(),
        pending: total,
    })
}
