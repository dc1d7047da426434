//! A resolved scenario flown in-process: the control law built (an LQG
//! designed), the driver run with its noise and disturbances, and a flown
//! loop's residual accelerations logged at every control sample. What
//! `dfacs simulate`, `dfacs campaign`, the Python package and the tests
//! share; none of it writes a file.

use std::sync::atomic::AtomicBool;

use dfacs_core::residual::ResidualLog;
use dfacs_core::simulate::{
    ControlInput, Outcome, Sample, SampledNoise, Simulation, simulate_until,
};

use crate::loop_spec::Judged;
use crate::scenario::{FlownLoop, Resolved, RunInputs};

/// A scenario ready to fly: its control law built.
pub struct ScenarioRun<'a> {
    resolved: &'a Resolved,
    inputs: RunInputs,
    control: ControlInput,
    /// The loop behind a `[controller]`.
    pub flown: Option<FlownLoop>,
    /// Whether a flown loop's residual accelerations are logged.
    residuals: bool,
}

/// What a flown scenario leaves.
pub struct FlownRun {
    pub outcome: Outcome,
    pub flown: Option<FlownLoop>,
    /// A flown loop's residual accelerations at every control sample
    /// (empty without one, or where not asked for).
    pub residual: ResidualLog,
    /// A `[controller]` run's requirement.
    pub judged: Option<Judged>,
}

impl<'a> ScenarioRun<'a> {
    /// Builds the control law (designs an LQG); a design or loop that fails
    /// is the scenario refused, with `origin` in the message.
    pub fn new(
        resolved: &'a Resolved,
        mut inputs: RunInputs,
        origin: &str,
    ) -> Result<Self, String> {
        let law = std::mem::replace(&mut inputs.law, crate::scenario::Law::None);
        let (control, flown) = law
            .into_control(&resolved.params)
            .map_err(|e| format!("{origin}: controller: {e}"))?;
        Ok(Self {
            resolved,
            inputs,
            control,
            flown,
            residuals: true,
        })
    }

    /// The run without the residual log (a loop's 13 values per control
    /// sample, 90 MB for a day), for a caller that does not read it.
    pub fn without_residuals(self) -> Self {
        Self {
            residuals: false,
            ..self
        }
    }

    /// The control samples of the span, bounded above (a log's room).
    pub fn samples(&self) -> usize {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        self.flown
            .as_ref()
            .map_or(0, |f| (self.resolved.span / f.controller.ts) as usize + 2)
    }

    /// Flies the span, reporting the time reached to `progress` and
    /// stopping after the step at which `stop` is found set; `also` sees
    /// every control sample of a flown loop, after the residual log.
    pub fn fly(
        self,
        progress: &mut dyn FnMut(f64),
        stop: &AtomicBool,
        mut also: Option<&mut dyn FnMut(&Sample<'_>)>,
    ) -> FlownRun {
        let samples = if self.residuals { self.samples() } else { 0 };
        let Self {
            resolved,
            mut inputs,
            control,
            flown,
            residuals,
        } = self;
        let mut residual = ResidualLog::with_capacity(samples);
        let params = &resolved.params;
        let watched = flown.is_some() && (residuals || also.is_some());
        let mut log_sample = |s: &Sample<'_>| {
            if residuals {
                residual.record(s, params);
            }
            if let Some(also) = also.as_mut() {
                also(s);
            }
        };
        let sim = Simulation {
            params,
            x0: inputs.x0,
            span: resolved.span,
            output_interval: resolved.output_interval,
            integrator: inputs.integrator,
            control,
            disturbances: &inputs.disturbances,
            noise: inputs.noise.as_mut().map(|n| n as &mut dyn SampledNoise),
            on_sample: watched.then_some(&mut log_sample as &mut dyn FnMut(&Sample<'_>)),
            record_inputs: true,
        };
        let outcome = simulate_until(sim, progress, stop);
        FlownRun {
            outcome,
            flown,
            residual,
            judged: inputs.judged,
        }
    }
}

impl FlownRun {
    /// The samples each command of a flown loop was saturated over the
    /// run (empty without one).
    pub fn saturated(&self) -> &[f64] {
        let history = &self.outcome.history;
        let last_row = history
            .telemetry
            .chunks_exact(history.telemetry_width.max(1))
            .last()
            .unwrap_or(&[]);
        self.flown
            .as_ref()
            .map_or(&[], |f| f.telemetry.saturated_totals(last_row))
    }
}
