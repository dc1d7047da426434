//! The controller file a campaign's scenario names, read once when the
//! campaign is loaded: every run flies these bytes, the ones the folder's
//! `scenario_sha256` covers, so a file replaced mid-campaign changes no run.

use std::path::{Path, PathBuf};

use dfacs_files::{parse_controller_at, read_controller, read_controller_bytes};
use dfacs_scenario::{ControllerFile, FileError, Scenario};

use crate::error::CampaignError;

/// A controller file as read when its campaign was loaded.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerSnapshot {
    /// Where the scenario's `controller.file` is found.
    path: PathBuf,
    /// Its bytes then.
    pub bytes: Vec<u8>,
}

impl ControllerSnapshot {
    /// The controller file `scenario` names (found from `folder`), read
    /// now; `None` where it names none.
    pub fn read(scenario: &Scenario, folder: &Path) -> Result<Option<Self>, CampaignError> {
        let Some(file) = scenario.controller.as_ref().and_then(|c| c.file.as_ref()) else {
            return Ok(None);
        };
        let path = folder.join(file);
        let bytes = read_controller_bytes(&path)
            .map_err(|e| CampaignError::Input(format!("controller.file: {e}")))?;
        Ok(Some(Self { path, bytes }))
    }

    /// Reads the controller file at `path` for a run: this copy where it is
    /// the file read at load (always, as no dispersion moves it).
    pub fn reader(
        snapshot: Option<&Self>,
    ) -> impl Fn(&Path) -> Result<ControllerFile, FileError> + '_ {
        move |path: &Path| match snapshot {
            Some(s) if s.path == path => parse_controller_at(path, &s.bytes),
            _ => read_controller(path),
        }
    }
}
