//! The parts of `run.json` (written by `dfacs-run`): the hash of the
//! generated model, how the run ended, its work and warnings, and what each
//! file holds.

use std::time::Duration;

use serde::Serialize;

use dfacs_core::simulate::{History, Outcome, RunError, gap_exits};
use dfacs_core::{Classified, Kind};

use dfacs_scenario::{AXES, Resolved};

/// Which model produced the run: the generated layout's provenance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModelHash {
    /// sha256 of the derivation sources the generated code came from.
    pub derive_sha256: &'static str,
    /// sha256 of the IR of the right-hand side (`generated/ir/rhs.json`).
    pub rhs_ir_sha256: &'static str,
    /// sha256 over the whole IR folder (docs: codegen/IR.md).
    pub ir_sha256: &'static str,
    /// The CasADi the derivation ran on.
    pub casadi_version: &'static str,
    /// The version of the code generator.
    pub codegen_version: &'static str,
}

/// The provenance of the generated model, from `dfacs-layout`.
pub fn model_hash() -> ModelHash {
    use dfacs_core::layout::provenance as p;
    let rhs = p::IR_FILES
        .iter()
        .find(|(file, _)| *file == "rhs.json")
        .map_or("unknown", |(_, sha)| sha);
    ModelHash {
        derive_sha256: p::DERIVE_SHA256,
        rhs_ir_sha256: rhs,
        ir_sha256: p::IR_SHA256,
        casadi_version: p::CASADI_VERSION,
        codegen_version: p::CODEGEN_VERSION,
    }
}

/// How the run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Ran to the end of its span.
    Complete,
    /// Stopped early; the history ends at the failure.
    Failed(String),
    /// Stopped by an interrupt; the history ends at the last output before.
    Interrupted(String),
}

impl Status {
    /// How a run that stopped with `error` (or ran to its end) ended.
    pub fn of(error: Option<&RunError>) -> Self {
        match error {
            None => Status::Complete,
            Some(e) if e.kind() == Kind::Interrupted => Status::Interrupted(e.to_string()),
            Some(e) => Status::Failed(e.to_string()),
        }
    }
}

/// Work and time of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Work {
    /// Output rows written.
    pub rows: usize,
    /// The time reached [s].
    pub end_time: f64,
    /// Evaluations of the right-hand side.
    pub rhs_evaluations: u64,
    /// Integrator steps accepted.
    pub accepted_steps: u64,
    /// Integrator steps rejected (adaptive methods).
    pub rejected_steps: u64,
    /// Control samples taken.
    pub control_samples: u64,
    /// The flight's wall time [s].
    pub wall_seconds: f64,
}

impl Work {
    /// The work of a run that took `wall`.
    pub fn of(outcome: &Outcome, wall: Duration) -> Self {
        let history = &outcome.history;
        Work {
            rows: history.t.len(),
            end_time: history.t.last().copied().unwrap_or(0.0),
            rhs_evaluations: outcome.stats.rhs_evaluations,
            accepted_steps: outcome.stats.accepted,
            rejected_steps: outcome.stats.rejected,
            control_samples: outcome.samples,
            wall_seconds: wall.as_secs_f64(),
        }
    }
}

/// A file of the run folder.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FileNote {
    /// The file, in the folder.
    pub file: String,
    /// What it holds.
    pub holds: String,
}

/// The warnings of a run: the scenario's notes, then each test mass that
/// left its housing gap.
pub fn run_warnings(resolved: &Resolved, history: &History) -> Vec<String> {
    let mut warnings = resolved.notes.clone();
    for exit in gap_exits(history, &resolved.housing.gap) {
        warnings.push(format!(
            "TM{} left its housing gap along {} by t = {} s, the first output beyond it \
             (offset {:.3e} m, gap {:.1e} m): the model has no contact, so its later \
             states are not physical",
            exit.tm + 1,
            AXES[exit.axis],
            exit.t,
            exit.offset,
            resolved.housing.gap[exit.axis],
        ));
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_provenance_names_the_rhs_ir() {
        let hash = model_hash();
        assert_eq!(hash.rhs_ir_sha256.len(), 64, "{hash:?}");
    }
}
