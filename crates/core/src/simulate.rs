//! The simulation driver: integrates the relative model (the generated code)
//! with its inputs from t = 0 over a span, holds a sampled control law
//! between its sample instants, and records the state at the output times.
//!
//! Segments: the integrator restarts at every sample instant of the control
//! law, where the law is evaluated once from the accepted state and u is
//! held until the next instant; it is never evaluated inside stages. RK4
//! also restarts at every output time (it has no dense output) and takes
//! equal steps of at most `step` in between. Disturbance models follow the
//! state and are evaluated wherever f is; sampled noise is drawn at the
//! sample instants and held with u.

use std::fmt;
use std::sync::atomic::AtomicBool;

use dfacs_physics::error::{Classified, Kind, Num};
use dfacs_physics::inputs::{ControlLaw, DisturbanceModel, Inputs, ZeroOrderHold};
use dfacs_physics::integrate::{
    Adaptive, IntegrationError, Method, Stats, integrate_adaptive, integrate_rk4,
};
use dfacs_physics::params::Params;
use dfacs_physics::state::{NU, NW, NX, State};

use crate::plant::{InputFault, InputVector, Plant};

/// How the state is integrated.
#[derive(Clone, Debug, PartialEq)]
pub enum Integrator {
    /// RK4, equal steps of at most `step` \[s\] between consecutive output
    /// and sample instants.
    Rk4 {
        /// The largest step \[s\].
        step: f64,
    },
    /// An adaptive embedded pair.
    Adaptive {
        /// Which pair: Dormand-Prince 5(4) or DOP853.
        method: Method,
        /// Tolerances and step limits.
        settings: Box<Adaptive<NX>>,
    },
}

/// Where u comes from.
pub enum ControlInput {
    /// u = 0.
    None,
    /// The law evaluated at every evaluation of f (a law without memory).
    Continuous(Box<dyn ControlLaw>),
    /// The law sampled and held.
    Sampled(ZeroOrderHold<Box<dyn ControlLaw>>),
}

impl ControlInput {
    /// A sampled law's telemetry after its latest sample; empty otherwise.
    fn telemetry(&self) -> &[f64] {
        match self {
            ControlInput::Sampled(hold) => hold.law().telemetry(),
            ControlInput::None | ControlInput::Continuous(_) => &[],
        }
    }
}

/// Random inputs drawn at each control sample and held until the next:
/// actuator noise added to u, external noise added to w.
pub trait SampledNoise {
    /// The next draw: (noise added to u, noise added to w).
    fn draw(&mut self) -> ([f64; NU], [f64; NW]);
}

/// What one control sample applies until the next, for callers that log
/// it: the state at the instant, the held u (noise included) and w there,
/// and the law's telemetry after it ([`ControlLaw::telemetry`]).
pub struct Sample<'a> {
    /// The sample instant \[s\].
    pub t: f64,
    /// The relative state at the instant.
    pub x: &'a [f64; NX],
    /// The control input held from the instant on, noise included.
    pub u: &'a [f64; NU],
    /// The disturbance input at the instant, held noise included.
    pub w: &'a [f64; NW],
    /// The law's telemetry after this sample.
    pub telemetry: &'a [f64],
}

/// One run to make.
pub struct Simulation<'a> {
    /// The model parameters.
    pub params: &'a Params<f64>,
    /// The relative state at t = 0.
    pub x0: [f64; NX],
    /// Simulated time from t = 0 \[s\].
    pub span: f64,
    /// Output rows at `k * output_interval` and at the span's end \[s\].
    pub output_interval: f64,
    /// How the state is integrated.
    pub integrator: Integrator,
    /// Where u comes from.
    pub control: ControlInput,
    /// The disturbance models, evaluated wherever f is.
    pub disturbances: &'a dyn DisturbanceModel,
    /// Noise held with the samples of a sampled control law.
    pub noise: Option<&'a mut dyn SampledNoise>,
    /// Called at every control sample.
    pub on_sample: Option<&'a mut dyn FnMut(&Sample<'_>)>,
    /// Whether the history also records u, w and a sampled law's telemetry
    /// at the output times.
    pub record_inputs: bool,
}

/// The state at the output times, and, where asked, the inputs there.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct History {
    /// The output times \[s\].
    pub t: Vec<f64>,
    /// The relative state at each output time.
    pub x: Vec<[f64; NX]>,
    /// u at each row as the plant sees it (held command and noise): the
    /// value applied from that time on, so a row at a control sample has
    /// the new sample's. Empty unless [`Simulation::record_inputs`].
    pub u: Vec<[f64; NU]>,
    /// w at each row (disturbance models and held noise), as `u`.
    pub w: Vec<[f64; NW]>,
    /// The sampled law's telemetry ([`ControlLaw::telemetry`]) at each
    /// row, `telemetry_width` values a row, as `u`.
    pub telemetry: Vec<f64>,
    /// Telemetry values per row (0 unless inputs are recorded under a sampled law).
    pub telemetry_width: usize,
}

impl History {
    fn push(&mut self, t: f64, x: &[f64; NX]) {
        self.t.push(t);
        self.x.push(*x);
    }

    /// Records the inputs of the rows from `u.len()` on that lie before
    /// `before` (all of them when `None`).
    fn record_inputs(&mut self, inputs: &mut DriverInputs<'_>, before: Option<f64>) {
        while let (Some(&t), Some(x)) = (self.t.get(self.u.len()), self.x.get(self.u.len())) {
            if before.is_some_and(|b| t >= b) {
                break;
            }
            let (u, w) = inputs.at(t, x);
            self.u.push(u);
            self.w.push(w);
            self.telemetry.extend_from_slice(inputs.control.telemetry());
        }
    }
}

/// What a run produced.
pub struct Outcome {
    /// The rows up to the end, or up to the failure.
    pub history: History,
    /// Work summed over all segments.
    pub stats: Stats,
    /// Times the control law was sampled.
    pub samples: u64,
    /// Why the run stopped before the end of the span, if it did.
    pub error: Option<RunError>,
}

/// Why a run stopped before the end of its span.
#[derive(Clone, Debug, PartialEq)]
pub enum RunError {
    /// The integrator stopped: non-finite state, step-size collapse,
    /// interrupt, ...
    Integration(IntegrationError),
    /// An input entry was NaN or infinite in the last step, and the
    /// integrator then stopped with `then`.
    NonFiniteInput {
        /// Time of the evaluation that met it \[s\].
        t: f64,
        /// The entry, `u.F_T_2` or `w.tau_D1`.
        entry: String,
        /// The entry's value there (NaN or infinite).
        value: f64,
        /// What produced it: the control law or the disturbance models.
        source: &'static str,
        /// How the integrator stopped after it.
        then: IntegrationError,
    },
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Integration(e) => e.fmt(f),
            RunError::NonFiniteInput {
                t,
                entry,
                value,
                source,
                then,
            } => write!(
                f,
                "input {entry} from the {source} is {} at t = {} s; then {then}",
                Num(*value),
                Num(*t)
            ),
        }
    }
}

impl std::error::Error for RunError {}

impl Classified for RunError {
    fn kind(&self) -> Kind {
        match self {
            RunError::Integration(e) => e.kind(),
            RunError::NonFiniteInput { .. } => Kind::Failure,
        }
    }
}

/// Output and sample instants closer than this fraction of their interval
/// are one instant (k T and j dt round differently).
const SAME_INSTANT: f64 = 1e-9;

/// The output times: `k * interval` up to `span`, and `span` itself.
pub fn output_times(span: f64, interval: f64) -> Vec<f64> {
    let tol = SAME_INSTANT * interval;
    let mut times: Vec<f64> = (0u64..)
        // u64 -> f64 is exact below 2^53 rows.
        .map(|k| k as f64 * interval)
        .take_while(|t| *t < span - tol)
        .collect();
    times.push(span);
    times
}

/// What the driver feeds the plant: the control input (held or
/// continuous), the disturbance models and the held noise.
struct DriverInputs<'a> {
    params: &'a Params<f64>,
    control: &'a mut ControlInput,
    disturbances: &'a dyn DisturbanceModel,
    /// The sampled noise held now, added to u and w.
    held_noise: ([f64; NU], [f64; NW]),
}

impl Inputs for DriverInputs<'_> {
    fn at(&mut self, t: f64, x: &[f64; NX]) -> ([f64; NU], [f64; NW]) {
        let mut u = match self.control {
            ControlInput::None => [0.0; NU],
            ControlInput::Continuous(law) => law.control(t, x),
            ControlInput::Sampled(hold) => *hold.held(),
        };
        let mut w = self.disturbances.disturbance(t, x, self.params);
        let (du, dw) = &self.held_noise;
        u.iter_mut().zip(du).for_each(|(v, d)| *v += d);
        w.iter_mut().zip(dw).for_each(|(v, d)| *v += d);
        (u, w)
    }
}

impl DriverInputs<'_> {
    /// Samples the law (and draws the noise) at instant t.
    fn sample(
        &mut self,
        t: f64,
        x: &[f64; NX],
        noise: &mut Option<&mut dyn SampledNoise>,
        on_sample: &mut Option<&mut dyn FnMut(&Sample<'_>)>,
    ) {
        if let ControlInput::Sampled(hold) = &mut self.control {
            hold.sample(t, x);
        }
        if let Some(noise) = noise {
            self.held_noise = noise.draw();
        }
        if let Some(log) = on_sample {
            let (u, w) = self.at(t, x);
            let telemetry = self.control.telemetry();
            log(&Sample {
                t,
                x,
                u: &u,
                w: &w,
                telemetry,
            });
        }
    }
}

/// The run error of an integrator error, blamed on a bad input where the
/// plant met one (the likely cause of what the integrator saw).
fn run_error(fault: Option<InputFault>, e: IntegrationError) -> RunError {
    match fault {
        Some(fault) if !matches!(e, IntegrationError::Interrupted { .. }) => {
            RunError::NonFiniteInput {
                t: fault.t,
                entry: fault.name(),
                value: fault.value,
                source: match fault.vector {
                    InputVector::U => "control law",
                    InputVector::W => "disturbance models",
                },
                then: e,
            }
        }
        _ => RunError::Integration(e),
    }
}

fn add(total: &mut Stats, s: Stats) {
    total.rhs_evaluations += s.rhs_evaluations;
    total.accepted += s.accepted;
    total.rejected += s.rejected;
}

/// Runs `sim`; `progress` sees the simulated time as it advances.
pub fn simulate(sim: Simulation<'_>, progress: &mut dyn FnMut(f64)) -> Outcome {
    simulate_until(sim, progress, &AtomicBool::new(false))
}

/// [`simulate`], stopping after the step at which `stop` is found set (an
/// interrupt) with [`IntegrationError::Interrupted`].
pub fn simulate_until(
    sim: Simulation<'_>,
    progress: &mut dyn FnMut(f64),
    stop: &AtomicBool,
) -> Outcome {
    let Simulation {
        params,
        x0,
        span,
        output_interval,
        integrator,
        mut control,
        disturbances,
        mut noise,
        mut on_sample,
        record_inputs,
    } = sim;
    let outputs = output_times(span, output_interval);
    // Every row is known before the run: the history never regrows.
    let inputs_rows = if record_inputs { outputs.len() } else { 0 };
    let telemetry_width = if record_inputs {
        control.telemetry().len()
    } else {
        0
    };
    let mut history = History {
        t: Vec::with_capacity(outputs.len()),
        x: Vec::with_capacity(outputs.len()),
        u: Vec::with_capacity(inputs_rows),
        w: Vec::with_capacity(inputs_rows),
        telemetry: Vec::with_capacity(inputs_rows * telemetry_width),
        telemetry_width,
    };
    let mut stats = Stats::default();
    let mut samples = 0;
    let (mut t, mut x) = (0.0, x0);
    history.push(t, &x);
    let period = match &control {
        ControlInput::Sampled(hold) => Some(hold.period()),
        _ => None,
    };
    let tol = SAME_INSTANT * period.map_or(output_interval, |p| p.min(output_interval));
    let inputs = DriverInputs {
        params,
        control: &mut control,
        disturbances,
        held_noise: ([0.0; NU], [0.0; NW]),
    };
    let mut plant = Plant::new(params, inputs).with_stop(stop);
    if period.is_some() {
        plant.inputs.sample(t, &x, &mut noise, &mut on_sample);
        samples += 1;
    }
    let (mut next_sample, mut next_output) = (1u64, 1usize);
    // Adaptive restarts begin from the previous segment's steps.
    let mut step_guess: Option<f64> = None;

    while t < span {
        let sample_at = match &plant.inputs.control {
            ControlInput::Sampled(hold) => Some(hold.instant(next_sample)),
            _ => None,
        }
        .filter(|s| *s < span - tol);
        let mut end = sample_at.unwrap_or(span);
        if let Integrator::Rk4 { .. } = integrator {
            end = end.min(outputs.get(next_output).copied().unwrap_or(span));
        }
        // An output within rounding of the sample instant is that instant.
        if let Some(s) = sample_at
            && (end - s).abs() <= tol
        {
            end = s;
        }
        // The outputs this segment reaches: each row is written at its
        // requested time, with the state at that time, or at the segment's
        // end where the output lies within rounding beyond it.
        let first_row = next_output;
        while next_output < outputs.len() && outputs[next_output] <= end + tol {
            next_output += 1;
        }
        let rows = &outputs[first_row..next_output];

        let result = match &integrator {
            Integrator::Rk4 { step } => {
                let length = end - t;
                let n = ((length / step) * (1.0 - 1e-12)).ceil().max(1.0);
                // A hair above length/n, so that the n-th step lands on `end`
                // rather than leaving a sliver of rounding.
                let h = length / n * (1.0 + 4.0 * f64::EPSILON);
                // RK4 segments end at every output: its rows lie at `end`.
                integrate_rk4(&mut plant, t, x, end, h, |_, _| {}).inspect(|(x_end, _)| {
                    for &row in rows {
                        history.push(row, x_end);
                    }
                })
            }
            Integrator::Adaptive { method, settings } => {
                let mut settings = (**settings).clone();
                settings.initial_step = step_guess.map(|h| h.min(settings.max_step));
                // The run's step budget, not each segment's.
                settings.max_steps = settings
                    .max_steps
                    .saturating_sub(stats.accepted + stats.rejected);
                let at: Vec<f64> = rows.iter().map(|r| r.min(end)).collect();
                let mut row = rows.iter();
                integrate_adaptive(
                    &mut plant,
                    *method,
                    &settings,
                    t,
                    x,
                    end,
                    &at,
                    |tau, x_tau| {
                        history.push(row.next().copied().unwrap_or(tau), x_tau);
                        progress(tau);
                    },
                )
            }
        };
        let (x_end, s) = match result {
            Ok(r) => r,
            Err(stopped) => {
                add(&mut stats, stopped.stats);
                if record_inputs {
                    history.record_inputs(&mut plant.inputs, None);
                }
                return Outcome {
                    history,
                    stats,
                    samples,
                    error: Some(run_error(plant.take_fault(), stopped.error)),
                };
            }
        };
        add(&mut stats, s);
        // Twice the mean step, the growth the step control allows after a
        // clean segment; without it restarts never regrow the step.
        #[allow(clippy::cast_precision_loss)]
        let mean_step = (end - t) / s.accepted.max(1) as f64;
        step_guess = Some(if s.rejected == 0 {
            2.0 * mean_step
        } else {
            mean_step
        });
        t = end;
        x = x_end;
        // Rows before a sample instant had the held inputs; rows at it get
        // the new sample's.
        let resampled = sample_at == Some(end);
        if record_inputs {
            history.record_inputs(&mut plant.inputs, resampled.then_some(end - tol));
        }
        if resampled {
            plant.inputs.sample(t, &x, &mut noise, &mut on_sample);
            samples += 1;
            next_sample += 1;
        }
        if record_inputs {
            history.record_inputs(&mut plant.inputs, None);
        }
        progress(t);
    }
    Outcome {
        history,
        stats,
        samples,
        error: None,
    }
}

/// The first time a test mass is farther from its housing centre than the
/// gap along one ORF axis.
#[derive(Clone, Debug, PartialEq)]
pub struct GapExit {
    /// The test mass, 0 for TM_1.
    pub tm: usize,
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// First output time beyond the gap \[s\].
    pub t: f64,
    /// The offset there \[m\].
    pub offset: f64,
}

/// Each test mass's first exit from its gap (`gap` per ORF axis), if any.
pub fn gap_exits(history: &History, gap: &[f64; 3]) -> Vec<GapExit> {
    let mut exits: Vec<GapExit> = Vec::new();
    for (t, x) in history.t.iter().zip(&history.x) {
        for (tm, state) in State::from_flat(x).tm.iter().enumerate() {
            if exits.iter().any(|e| e.tm == tm) {
                continue;
            }
            let exit = (0..3).find(|&axis| state.r_m[axis].abs() > gap[axis]);
            if let Some(axis) = exit {
                exits.push(GapExit {
                    tm,
                    axis,
                    t: *t,
                    offset: state.r_m[axis],
                });
            }
        }
    }
    exits.sort_by_key(|e| e.tm);
    exits
}
