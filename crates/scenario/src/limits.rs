//! `[limits]`: the bounds on a run's memory and work.

use serde::{Deserialize, Serialize};

use crate::error::{FieldError, positive};

/// `[limits]`: bounds on a run's memory and work, checked before it
/// starts; a scenario that needs more raises them here.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// Most output rows: the history is held in memory (8 bytes a value:
    /// t, x, u, w, 672 bytes, and a flown controller's telemetry, 816 more
    /// for the shipped LQG) and written as CSV and `.npz` (about four
    /// times as much).
    pub output_rows: f64,
    /// Most integrator steps: RK4's span / step, an adaptive run's span /
    /// max_step and one per control sample; also the adaptive methods'
    /// step budget over the whole run.
    pub steps: f64,
    /// Most control samples (span / sample period).
    pub control_samples: f64,
    /// Most bytes of `dfacs simulate --per-sample`'s log in memory (and
    /// about as many in `samples.npz`).
    pub per_sample_bytes: f64,
}

impl Default for Limits {
    /// Room for every shipped scenario (the closed-loop day takes 864,000
    /// samples and about as many steps): a history of at most 1.5 GB with
    /// the shipped LQG's telemetry, and minutes of work at the model's speed.
    fn default() -> Self {
        Limits {
            output_rows: 1e6,
            steps: 2e7,
            control_samples: 1e7,
            per_sample_bytes: 1e9,
        }
    }
}

impl Limits {
    pub(crate) fn check(&self) -> Result<(), FieldError> {
        for (name, v) in [
            ("output_rows", self.output_rows),
            ("steps", self.steps),
            ("control_samples", self.control_samples),
            ("per_sample_bytes", self.per_sample_bytes),
        ] {
            positive(v).map_err(|m| (format!("limits.{name}"), m))?;
        }
        Ok(())
    }
}
