//! A resolved scenario made ready to fly (its control law built, an LQG
//! designed) and flown in-process: the driver with its noise and
//! disturbances, a flown loop's residual accelerations and control effort
//! logged at every control sample, and on request every sample whole.

use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use dfacs_core::residual::ResidualLog;
use dfacs_core::simulate::{
    ControlInput, History, Outcome, Sample, SampledNoise, Simulation, simulate_until,
};
use dfacs_core::state::{NU, NW, NX};
use dfacs_scenario::{Judged, Law, Resolved, RunInputs};

use crate::control::{self, FlownLoop};
use crate::error::Error;
use crate::source::{Resolution, Source};

/// A scenario ready to fly: resolved, its control law built.
pub struct Prepared {
    origin: String,
    resolved: Resolved,
    inputs: RunInputs,
    control: ControlInput,
    /// A sampled law's period [s].
    period: Option<f64>,
    flown: Option<FlownLoop>,
}

/// How a run is flown.
pub struct FlyOptions<'a> {
    /// Called with the time reached after each step.
    pub progress: &'a mut dyn FnMut(f64),
    /// The run stops after the step at which it is found set.
    pub stop: &'a AtomicBool,
    /// Keep every control sample whole (t, x, u, w, telemetry:
    /// `samples.npz`), after [`Prepared::check_per_sample`].
    pub per_sample: bool,
}

/// A flown run: everything its verdict and its folder are made of.
pub struct Flown {
    /// The file, the text's name, or "embedded default".
    pub origin: String,
    /// The scenario as resolved.
    pub resolved: Resolved,
    /// The driver's outcome: the history and how it ended.
    pub outcome: Outcome,
    /// The loop behind a `[controller]`.
    pub flown: Option<FlownLoop>,
    /// A flown loop's residual accelerations at every control sample.
    pub residual: ResidualLog,
    /// A `[controller]` run's requirement.
    pub judged: Option<Judged>,
    /// Every control sample, where asked for.
    pub per_sample: Option<History>,
    /// Per entry of u, its sum of squares over the control samples.
    pub effort: [f64; NU],
    /// The flight's wall time.
    pub wall: Duration,
}

impl Prepared {
    /// Reads, resolves and prepares `source`.
    pub fn new(source: &Source<'_>) -> Result<Self, Error> {
        Self::from_resolution(Resolution::of(source)?)
    }

    /// Builds the control law of a resolved scenario (designs an LQG). A
    /// design that fails is an error of its own kind: a setting refused is
    /// input, a Riccati equation without solution a failure.
    pub fn from_resolution(resolution: Resolution) -> Result<Self, Error> {
        let Resolution {
            origin,
            resolved,
            mut inputs,
            ..
        } = resolution;
        let law = std::mem::replace(&mut inputs.law, Law::None);
        if let Law::Loop(spec) = &law {
            control::check_size(spec, &resolved.params, &resolved.limits)
                .map_err(|m| Error::input(format!("{origin}: {m}")))?;
        }
        let period = law.period();
        let (control, flown) = control::build(law, &resolved.params)
            .map_err(|e| Error::of(&e).prefixed(&format!("{origin}: controller")))?;
        Ok(Self {
            origin,
            resolved,
            inputs,
            control,
            period,
            flown,
        })
    }

    /// A sampled law's period [s] (`None`: no control, or continuous).
    pub fn period(&self) -> Option<f64> {
        self.period
    }

    /// The file, the text's name, or "embedded default".
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The scenario as resolved.
    pub fn resolved(&self) -> &Resolved {
        &self.resolved
    }

    /// The loop behind a `[controller]`.
    pub fn flown_loop(&self) -> Option<&FlownLoop> {
        self.flown.as_ref()
    }

    /// The control samples of a flown loop over the span (bounded above:
    /// a log's room).
    pub fn samples(&self) -> usize {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        self.flown
            .as_ref()
            .map_or(0, |f| (self.resolved.span / f.controller.ts) as usize + 2)
    }

    /// Values of one whole control sample: t, x, u, w and the telemetry.
    fn sample_values(&self) -> usize {
        1 + NX + NU + NW + self.flown.as_ref().map_or(0, |f| f.telemetry.width())
    }

    /// What the run holds in memory while it flies: the residual log and
    /// the history [bytes].
    pub fn memory_bytes(&self) -> f64 {
        #[allow(clippy::cast_precision_loss)]
        let (samples, values) = (self.samples() as f64, self.sample_values() as f64);
        let rows = (self.resolved.span / self.resolved.output_interval).ceil() + 1.0;
        #[allow(clippy::cast_precision_loss)]
        let residual = ResidualLog::VALUES_PER_SAMPLE as f64;
        8.0 * (samples * residual + rows * values)
    }

    /// That every control sample kept whole fits `[limits]
    /// per_sample_bytes`, checked before the run.
    pub fn check_per_sample(&self) -> Result<(), Error> {
        if self.flown.is_none() {
            return Err(Error::input(
                "--per-sample: the run has no [controller] whose samples to log",
            ));
        }
        let (samples, values) = (self.samples(), self.sample_values());
        #[allow(clippy::cast_precision_loss)]
        let bytes = (samples * 8 * values) as f64;
        let limit = self.resolved.limits.per_sample_bytes;
        if bytes > limit {
            return Err(Error::input(format!(
                "--per-sample: about {samples} samples of {values} values need {bytes:.2e} \
                 bytes, more than limits.per_sample_bytes = {limit:e}; raise it in [limits] or \
                 shorten the span"
            )));
        }
        Ok(())
    }

    /// Flies the span.
    pub fn fly(self, options: FlyOptions<'_>) -> Flown {
        let samples = self.samples();
        let width = self.flown.as_ref().map_or(0, |f| f.telemetry.width());
        let Self {
            origin,
            resolved,
            mut inputs,
            control,
            flown,
            ..
        } = self;
        let mut residual = ResidualLog::with_capacity(samples);
        let mut per_sample = options.per_sample.then(|| History {
            t: Vec::with_capacity(samples),
            x: Vec::with_capacity(samples),
            u: Vec::with_capacity(samples),
            w: Vec::with_capacity(samples),
            telemetry: Vec::with_capacity(samples * width),
            telemetry_width: width,
        });
        let mut effort = [0.0_f64; NU];
        let params = &resolved.params;
        let mut log_sample = |s: &Sample<'_>| {
            residual.record(s, params);
            for (sum, u) in effort.iter_mut().zip(s.u) {
                *sum += u * u;
            }
            if let Some(log) = per_sample.as_mut() {
                log.t.push(s.t);
                log.x.push(*s.x);
                log.u.push(*s.u);
                log.w.push(*s.w);
                log.telemetry.extend_from_slice(s.telemetry);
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
            on_sample: flown
                .is_some()
                .then_some(&mut log_sample as &mut dyn FnMut(&Sample<'_>)),
            record_inputs: true,
        };
        let started = Instant::now();
        let outcome = simulate_until(sim, options.progress, options.stop);
        let wall = started.elapsed();
        Flown {
            origin,
            outcome,
            flown,
            residual,
            judged: inputs.judged,
            per_sample,
            effort,
            wall,
            resolved,
        }
    }
}

impl Flown {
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
