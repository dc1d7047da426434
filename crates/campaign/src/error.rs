//! Why a campaign cannot go on.

use core::fmt;

use dfacs_core::{Classified, Kind};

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
