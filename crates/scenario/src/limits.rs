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
    /// Most states of a flown loop's controller (a controller file's `Ac`;
    /// the LQG's are its design states and delay stages): the analysis
    /// after the run solves a system of the loop's size at each of its
    /// thousands of frequencies, a cost that grows as its cube.
    pub controller_states: f64,
    /// Most delay stages of a flown loop, each a state of the sampled
    /// plant: every sensor output's `delay` samples, and the computation
    /// delay once per command.
    pub delay_stages: f64,
}

/// The default `controller_states`: the shipped LQG has 51 (34 design
/// states, 17 delay stages); at both defaults a loop has at most about 190
/// states, a minute's analysis.
const CONTROLLER_STATES: f64 = 100.0;
/// The default `delay_stages`: the shipped loop has 17 (its one-sample
/// computation delay); a 100-sample sensor delay makes the LQG's loop 302
/// states, 307 s of analysis after the run.
const DELAY_STAGES: f64 = 50.0;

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
            controller_states: CONTROLLER_STATES,
            delay_stages: DELAY_STAGES,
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
            ("controller_states", self.controller_states),
            ("delay_stages", self.delay_stages),
        ] {
            positive(v).map_err(|m| (format!("limits.{name}"), m))?;
        }
        Ok(())
    }
}
