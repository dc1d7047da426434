//! Where a scenario comes from (a file, TOML or JSON text, the embedded
//! default), read within its bound, parsed and resolved: every door's
//! first step.

use std::path::{Path, PathBuf};

use dfacs_files::read_controller;
use dfacs_scenario::{
    InputError, MAX_SCENARIO_BYTES, ReadController, Resolved, RunInputs, Scenario, read_text,
};

use crate::error::Error;

/// The language of a scenario's text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// The scenario file's language.
    Toml,
    /// The TOML file's tables and keys as JSON (a Python dict, a campaign
    /// run's dispersed document).
    Json,
}

/// A scenario to run.
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// The embedded Taiji default (`dfacs scenario --print-default`).
    Default,
    /// A TOML file; the files it names are found from its folder.
    File(&'a Path),
    /// Text named `origin` in messages; the files it names are found from
    /// `folder`.
    Text {
        /// The text.
        text: &'a str,
        /// Its language.
        format: Format,
        /// Its name in messages.
        origin: &'a str,
        /// Where the files it names are found from.
        folder: &'a Path,
    },
}

impl Source<'_> {
    /// The scenario file at `path`, or the embedded default without one.
    pub fn file_or_default(path: Option<&Path>) -> Source<'_> {
        path.map_or(Source::Default, Source::File)
    }
}

/// A scenario read and resolved: checked against the physics, the run's
/// inputs built, its controller file read (by `dfacs-files`), its control
/// law not yet built (an LQG is designed by [`crate::Prepared`]).
pub struct Resolution {
    /// The file, the text's name, or "embedded default".
    pub origin: String,
    /// The scenario as written.
    pub scenario: Scenario,
    /// The scenario as resolved.
    pub resolved: Resolved,
    /// The driver's inputs, the control law described.
    pub inputs: RunInputs,
    /// Where the scenario's files are found from.
    pub folder: PathBuf,
}

impl Resolution {
    /// Reads `source` (at most [`MAX_SCENARIO_BYTES`]), parses and resolves it.
    pub fn of(source: &Source<'_>) -> Result<Self, Error> {
        Self::of_with(source, &read_controller)
    }

    /// [`Resolution::of`] with the controller file read by `read_file` (a
    /// campaign's, which flies the bytes it read once in every run).
    pub fn of_with(source: &Source<'_>, read_file: ReadController<'_>) -> Result<Self, Error> {
        let (origin, scenario, folder) = read(source)?;
        let (resolved, inputs) = scenario
            .resolve(&origin, &folder, read_file)
            .map_err(|e| Error::input(e.to_string()))?;
        Ok(Self {
            origin,
            scenario,
            resolved,
            inputs,
            folder,
        })
    }
}

/// The scenario of `source` as written, with its origin and folder.
fn read(source: &Source<'_>) -> Result<(String, Scenario, PathBuf), Error> {
    let bad = |e: &dyn std::fmt::Display| Error::input(e.to_string());
    match *source {
        Source::Default => {
            let scenario = Scenario::taiji_default().map_err(|e| bad(&e))?;
            Ok(("embedded default".to_owned(), scenario, PathBuf::new()))
        }
        Source::File(path) => {
            let origin = path.display().to_string();
            let file = std::fs::File::open(path)
                .map_err(|e| Error::input(format!("cannot read {origin}: {e}")))?;
            let text = read_text(file, MAX_SCENARIO_BYTES, &origin).map_err(|e| Error::of(&e))?;
            let scenario = Scenario::parse(&text, &origin).map_err(|e| bad(&e))?;
            let folder = path.parent().unwrap_or(Path::new("")).to_path_buf();
            Ok((origin, scenario, folder))
        }
        Source::Text {
            text,
            format,
            origin,
            folder,
        } => {
            if text.len() as u64 > MAX_SCENARIO_BYTES {
                let too_large = InputError::TooLarge {
                    what: origin.to_owned(),
                    limit: MAX_SCENARIO_BYTES,
                };
                return Err(Error::of(&too_large));
            }
            let scenario = match format {
                Format::Toml => Scenario::parse(text, origin),
                Format::Json => Scenario::from_json(text, origin),
            }
            .map_err(|e| bad(&e))?;
            Ok((origin.to_owned(), scenario, folder.to_path_buf()))
        }
    }
}
