//! Monte Carlo campaigns of closed-loop DFACS runs: a base scenario, its
//! dispersions (parameters, initial offsets, noise seeds) and the number
//! of runs, each run reproducible from (campaign seed, run index) alone
//! and judged by its metrics (test-mass excursions against the gap, the
//! residual acceleration's ASD against the requirement, saturation,
//! control effort, pass or fail). Runs spread over the cores of one
//! machine, or over many as shards merged afterwards, or as tasks of any
//! engine that calls [`Campaign::fly`] by index (the Python package's
//! Dask path).

//!
//! A campaign folder holds `identity.json`, a file per finished run, and
//! once every run is in, `summary.csv`, `campaign.json` and the figures
//! (drawn by `dfacs-plots` from the runs' metrics). Each run goes through
//! `dfacs-run`, as every other door's.

#![warn(missing_docs)]

mod controller;
mod distribution;
mod draw;
mod error;
mod execute;
mod folder;
mod identity;
mod per_entry;
mod real;
mod run;
mod spec;
mod summary;
mod target;

pub use error::CampaignError;
pub use execute::{MAX_JOBS, Progress, fly_pending, threads};
pub use folder::{CampaignFolder, merge};
pub use identity::{DispersionColumns, Identity, Shard};
pub use run::{AxisMetric, CampaignRun, Metrics};
pub use spec::Campaign;
