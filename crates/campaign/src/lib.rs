//! Monte Carlo campaigns of closed-loop DFACS runs: a base scenario, its
//! dispersions (parameters, initial offsets, noise seeds) and the number
//! of runs, each run reproducible from (campaign seed, run index) alone
//! and judged by its metrics (test-mass excursions against the gap, the
//! residual acceleration's ASD against the requirement, saturation,
//! control effort, pass or fail). Runs spread over the cores of one
//! machine, or over many as shards merged afterwards, or as tasks of any
//! engine that calls [`Campaign::fly`] by index (the Python package's
//! Dask path).

use core::fmt;

use dfacs_core::{Classified, Kind};

mod draw;
pub mod execute;

pub mod figures;
pub mod folder;
pub mod run;
pub mod spec;
pub mod summary;
pub mod target;

pub use folder::{CampaignFolder, Identity, Shard, merge};
pub use run::{CampaignRun, Metrics};
pub use spec::Campaign;

/// Why a campaign cannot go on.
#[derive(Debug, Clone, PartialEq)]
pub enum CampaignError {
    /// The campaign file, its scenario or a folder refused before any run.
    Input(String),
    /// The file system refused.
    Io(String),
}

impl fmt::Display for CampaignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CampaignError::Input(m) | CampaignError::Io(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for CampaignError {}

impl Classified for CampaignError {
    fn kind(&self) -> Kind {
        match self {
            CampaignError::Input(_) => Kind::Input,
            CampaignError::Io(_) => Kind::Failure,
        }
    }
}
