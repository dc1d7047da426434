//! The campaign file reader (`Campaign::load`): any text gives a checked
//! campaign or an error, never a panic. The file is read beside the
//! closed-loop scenario as `scenario.toml`; a text naming another scenario
//! file is skipped, so that no input reads a file of this machine.
#![no_main]
#![forbid(unsafe_code)]

use std::path::PathBuf;
use std::sync::OnceLock;

use dfacs_campaign::Campaign;
use libfuzzer_sys::fuzz_target;

/// A folder holding the scenario, made once; `None` where it cannot be.
fn folder() -> &'static Option<(tempfile::TempDir, PathBuf)> {
    static FOLDER: OnceLock<Option<(tempfile::TempDir, PathBuf)>> = OnceLock::new();
    FOLDER.get_or_init(|| {
        let dir = tempfile::tempdir().ok()?;
        let scenario = include_str!("../../scenarios/taiji-closed-loop.toml");
        std::fs::write(dir.path().join("scenario.toml"), scenario).ok()?;
        let campaign = dir.path().join("campaign.toml");
        Some((dir, campaign))
    })
}

fuzz_target!(|text: &str| {
    let names_another = match toml::from_str::<toml::Table>(text) {
        Ok(table) => table
            .get("scenario")
            .is_some_and(|s| s.as_str() != Some("scenario.toml")),
        Err(_) => false,
    };
    if names_another {
        return;
    }
    if let Some((_, campaign)) = folder()
        && std::fs::write(campaign, text).is_ok()
    {
        let _ = Campaign::load(campaign);
    }
});
