//! `run.json`: the scenario as resolved, the program version and the hash
//! of the generated model, the run's statistics and warnings, and what each
//! file holds.

use std::io::{self, Write};
use std::path::Path;

use serde::Serialize;

use super::write_atomic;
use crate::scenario::Resolved;

/// The generated crate's header line, which carries its provenance.
const GENERATED_HEADER: &str = include_str!("../../generated/src/lib.rs");

/// Which model produced the run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModelHash {
    /// sha256 of the derivation sources the generated code came from.
    pub derive_sha256: String,
    /// sha256 of the IR of the right-hand side (`generated/ir/rhs.json`).
    pub rhs_ir_sha256: String,
}

/// The hashes in the `@generated` header of `generated/src/lib.rs`
/// (`derive sha256 HEX,` and `IR sha256 of generated/ir/rhs.json: HEX`);
/// "unknown" where the header lacks one.
pub fn model_hash() -> ModelHash {
    let after = |marker: &str| {
        GENERATED_HEADER
            .lines()
            .take_while(|l| l.starts_with("//"))
            .find_map(|l| l.split_once(marker))
            .and_then(|(_, rest)| {
                let hex: String = rest
                    .trim_start()
                    .chars()
                    .take_while(char::is_ascii_hexdigit)
                    .collect();
                (hex.len() == 64).then_some(hex)
            })
            .unwrap_or_else(|| "unknown".to_owned())
    };
    ModelHash {
        derive_sha256: after("derive sha256"),
        rhs_ir_sha256: after("IR sha256 of generated/ir/rhs.json:"),
    }
}

/// How the run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Complete,
    /// Stopped early; the history ends at the failure.
    Failed(String),
    /// Stopped by an interrupt; the history ends at the last output before.
    Interrupted(String),
}

/// Work and time of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Work {
    pub rows: usize,
    pub end_time: f64,
    pub rhs_evaluations: u64,
    pub accepted_steps: u64,
    pub rejected_steps: u64,
    pub control_samples: u64,
    pub wall_seconds: f64,
}

/// A file of the run folder.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FileNote {
    pub file: String,
    pub holds: String,
}

/// Everything `run.json` holds.
#[derive(Serialize)]
pub struct RunRecord<'a> {
    pub program: &'static str,
    pub version: &'static str,
    pub model: ModelHash,
    /// The scenario file, or "embedded default".
    pub origin: &'a str,
    pub status: Status,
    pub scenario: &'a Resolved,
    pub work: Work,
    pub warnings: &'a [String],
    /// Each file of the folder and what it holds.
    pub files: Vec<FileNote>,
    /// Names and units of the history's columns (CSV header; `t` and the
    /// columns of `x` in the `.npz`).
    pub columns: Vec<String>,
}

impl RunRecord<'_> {
    /// Writes the record as pretty JSON.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        write_atomic(path, |out| {
            serde_json::to_writer_pretty(&mut *out, self)?;
            out.write_all(b"\n")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_generated_header_carries_both_hashes() {
        let hash = model_hash();
        assert_eq!(hash.derive_sha256.len(), 64, "{hash:?}");
        assert_eq!(hash.rhs_ir_sha256.len(), 64, "{hash:?}");
    }
}
