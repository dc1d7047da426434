//! What a closed-loop run and its design amount to, as numbers: the loop's
//! poles and margins (flown, and on the design model), the test masses'
//! residual-acceleration spectra against a requirement
//! ([`crate::compliance`]) and against the loop's noise budget
//! ([`crate::control::noise_budget`]), and how far each test mass strayed
//! in its gap.

use std::sync::atomic::AtomicBool;

use dfacs_core::residual::ResidualLog;
use nalgebra::{Complex, DMatrix};

use crate::compliance::{AxisVerdict, ComplianceError, LogSpectrum, Requirement, assess, log_bin};
use crate::control::design::{Design, LqgSpec};
use crate::control::loop_model::{LoopError, SampledPlant, closed_loop_poles};
use crate::control::loop_shapes::{LoopShapes, OpenLoop, frequencies, loop_shapes};
use crate::control::margins::{LoopMargins, margins};
use crate::control::noise_budget::{Agreement, NoiseBudget, NoiseLoop, agreement, residual_names};
use crate::control::state_space::StateSpace;
use crate::spectrum::{Spectrum, SpectrumError, welch};

/// Log bins per decade of the compliance estimate.
pub const BINS_PER_DECADE: usize = 10;

/// One test mass and axis: its spectra and verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisReport {
    /// 1-based.
    pub test_mass: usize,
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// Plain Welch of the residual acceleration [m/s^2/sqrt(Hz)].
    pub total: Spectrum,
    /// Plain Welch of its coupling part, `(F_E + F_C) / m_M`
    /// [m/s^2/sqrt(Hz)].
    pub coupling: Spectrum,
    /// The total averaged into log bins, as judged.
    pub binned: LogSpectrum,
    /// The binned total against the requirement.
    pub verdict: AxisVerdict,
}

/// The run against its requirement.
#[derive(Clone, Debug, PartialEq)]
pub struct ComplianceReport {
    /// One report per judged (test mass, axis), in the order asked.
    pub axes: Vec<AxisReport>,
    /// Welch segment length \[samples\].
    pub segment: usize,
    /// The family-wise false-fail level each axis was judged at.
    pub alpha: f64,
}

impl ComplianceReport {
    /// Whether every axis passes.
    pub fn pass(&self) -> bool {
        self.axes.iter().all(|a| a.verdict.pass)
    }

    /// The probability that a run with these spectra passes on every axis
    /// (the axes taken as independent).
    pub fn pass_probability(&self) -> f64 {
        self.axes
            .iter()
            .map(|a| a.verdict.pass_probability)
            .product()
    }
}

/// Why no compliance was judged.
#[derive(Clone, Debug, PartialEq)]
pub enum AnalysisError {
    /// A residual series gave no spectrum.
    Spectrum(SpectrumError),
    /// A spectrum could not be binned or judged.
    Compliance(ComplianceError),
    /// A test mass the log has no series for.
    TestMass(usize),
    /// The stop flag was found set.
    Interrupted,
}

impl core::fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            AnalysisError::Spectrum(e) => e.fmt(f),
            AnalysisError::Compliance(e) => e.fmt(f),
            AnalysisError::TestMass(k) => write!(f, "no test mass {k}"),
            AnalysisError::Interrupted => write!(f, "interrupted"),
        }
    }
}

impl std::error::Error for AnalysisError {}

/// Welch segments: the longest power of two that fits three times into
/// the log, so that at least five half-overlapping segments are averaged
/// and the lowest bins sit below the band's 0.1 mHz for a day at 10 Hz.
pub fn segment_length(samples: usize) -> usize {
    let third = (samples / 3).max(2);
    1 << third.ilog2()
}

/// The spectra of `log` (sampled at `rate` \[Hz\]) on each (test mass,
/// axis) of `judged` against `requirement`, by the rule of
/// [`crate::compliance::assess`] at level `alpha`.
pub fn analyse(
    log: &ResidualLog,
    rate: f64,
    requirement: &Requirement,
    judged: &[(usize, usize)],
    alpha: f64,
) -> Result<ComplianceReport, AnalysisError> {
    let segment = segment_length(log.t.len());
    let mut axes = Vec::with_capacity(judged.len());
    for &(test_mass, axis) in judged {
        let series = |s: &[[Vec<f64>; 3]]| {
            s.get(test_mass.wrapping_sub(1))
                .and_then(|a| a.get(axis))
                .ok_or(AnalysisError::TestMass(test_mass))
                .cloned()
        };
        let total = welch(&series(&log.total)?, rate, segment).map_err(AnalysisError::Spectrum)?;
        let coupling =
            welch(&series(&log.coupling)?, rate, segment).map_err(AnalysisError::Spectrum)?;
        let binned = log_bin(&total, BINS_PER_DECADE).map_err(AnalysisError::Compliance)?;
        let verdict = assess(&binned, requirement, alpha).map_err(AnalysisError::Compliance)?;
        axes.push(AxisReport {
            test_mass,
            axis,
            total,
            coupling,
            binned,
            verdict,
        });
    }
    Ok(ComplianceReport {
        axes,
        segment,
        alpha,
    })
}

/// A margin and the loop it belongs to.
pub type LoopFigure<'a> = (f64, &'a str);

/// A pole: discrete `z` and its continuous equivalent `ln(z) / Ts`.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Pole {
    /// Real part of `z`.
    pub re: f64,
    /// Imaginary part of `z`.
    pub im: f64,
    /// `|z|`; the loop is stable when every pole's is below 1.
    pub modulus: f64,
    /// Real part of `ln(z) / Ts` [1/s].
    pub s_re: f64,
    /// Imaginary part of `ln(z) / Ts` [rad/s].
    pub s_im: f64,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn pole(z: Complex<f64>, ts: f64) -> Pole {
    let s = z.ln() / ts;
    Pole {
        re: z.re,
        im: z.im,
        modulus: z.norm(),
        s_re: s.re,
        s_im: s.im,
    }
}

/// A loop's poles and margins.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LoopFigures {
    /// Plant (with its delays) and controller together, by modulus.
    pub closed_loop_poles: Vec<Pole>,
    /// The largest `|z|` of those poles (0 without poles).
    pub largest_modulus: f64,
    /// Loop at a time, broken at each controller output.
    pub margins: Vec<LoopMargins>,
    /// The curves the margins are read off.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub shapes: LoopShapes,
}

impl LoopFigures {
    /// The figures of `controller` closing the loop on `plant`;
    /// `Err(Interrupted)` once `stop` is found set.
    pub fn of(
        plant: &SampledPlant,
        controller: &StateSpace,
        stop: &AtomicBool,
    ) -> Result<Self, LoopError> {
        let poles = closed_loop_poles(plant, controller)?;
        let open_loop = OpenLoop::new(plant, controller)?;
        let shapes = loop_shapes(
            &open_loop,
            &controller.outputs,
            &frequencies(plant, controller)?,
            stop,
        )?;
        Ok(Self {
            largest_modulus: poles.last().map_or(0.0, |z| z.norm()),
            closed_loop_poles: poles.iter().map(|z| pole(*z, plant.ts)).collect(),
            margins: margins(&shapes, &open_loop, stop)?,
            shapes,
        })
    }

    /// The smallest phase and upward gain margin over the loops, and the
    /// loops they belong to.
    pub fn worst_margins(&self) -> Option<(LoopFigure<'_>, LoopFigure<'_>)> {
        let pm = self
            .margins
            .iter()
            .filter_map(|m| m.phase_margin_deg.map(|v| (v, m.input.as_str())))
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        let gm = self
            .margins
            .iter()
            .filter_map(|m| m.gain_margin_up_db.map(|v| (v, m.input.as_str())))
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        Some((pm, gm))
    }
}

/// An LQG design as `controller.json` records it.
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct DesignRecord<'a> {
    /// The specification the design was made from.
    pub spec: &'a LqgSpec,
    /// The loop inputs, order of the gain's rows.
    pub inputs: Vec<String>,
    /// The design states, order of the gain's first columns (the delay
    /// states follow).
    pub states: Vec<String>,
    /// `du = -K X-`, rows per input [input unit per state unit].
    pub gain: Vec<Vec<f64>>,
    /// `X+ = X- + L (y - C X-)`, rows per state.
    pub estimator: Vec<Vec<f64>>,
    /// The loop on the design model.
    pub on_design_model: LoopFigures,
    /// The orbit states' continuous-time eigenvalues (no loop acts on
    /// them) [1/s].
    pub orbit_eigenvalues: Vec<[f64; 2]>,
}

impl<'a> DesignRecord<'a> {
    /// The record of `design`, its loop on the design model included;
    /// `Err(Interrupted)` once `stop` is found set.
    pub fn new(design: &'a Design, stop: &AtomicBool) -> Result<Self, LoopError> {
        let states = design
            .structure
            .states
            .iter()
            .filter_map(|&r| design.reduction.states.get(r).map(|s| s.name.clone()))
            .collect();
        Ok(Self {
            spec: &design.spec,
            inputs: design.model.input_names(),
            states,
            gain: rows(&design.gain),
            estimator: rows(&design.estimator),
            on_design_model: LoopFigures::of(&design.model, &design.controller, stop)?,
            orbit_eigenvalues: design.orbit.iter().map(|l| [l.re, l.im]).collect(),
        })
    }
}

/// A test mass's largest excursion per ORF axis over the run, and its
/// largest share of the gap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Excursion {
    /// Largest |r_M| per axis \[m\].
    pub offset: [f64; 3],
    /// The largest `offset / gap` over the axes.
    pub share_of_gap: f64,
    /// The axis of that share (0, 1, 2 for x, y, z).
    pub axis: usize,
}

/// Each test mass's excursion in `log` against the gap per ORF axis.
pub fn excursions(log: &ResidualLog, gap: &[f64; 3]) -> Vec<Excursion> {
    log.max_offset
        .iter()
        .map(|max| {
            let (share_of_gap, axis) = (0..3)
                .map(|axis| (max[axis] / gap[axis], axis))
                .max_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap_or((0.0, 0));
            Excursion {
                offset: *max,
                share_of_gap,
                axis,
            }
        })
        .collect()
}

/// Frequencies per decade of the budget's curves.
const BUDGET_PER_DECADE: usize = 50;

/// A loop's noise budget, and a run's estimate against it.
#[derive(Clone, Debug, PartialEq)]
pub struct BudgetReport {
    /// Each source's PSD on a log grid from the run's lowest Welch
    /// frequency to its Nyquist frequency.
    pub budget: NoiseBudget,
    /// Per residual: the run's log-binned estimate of its total.
    pub measured: Vec<LogSpectrum>,
    /// Per residual: the budget's total averaged into the same bins (PSD)
    /// [(m/s^2)^2/Hz].
    pub predicted: Vec<Vec<f64>>,
    /// Per residual, over `band`.
    pub agreement: Vec<Agreement>,
    /// Per residual, the commands acting on it directly that saturated in
    /// the run, and in how many samples: a residual with any is outside
    /// the linear loop the budget is of.
    pub saturated: Vec<Vec<(String, f64)>>,
    /// The band the agreement is judged over, (low, high) \[Hz\].
    pub band: (f64, f64),
}

/// The budget of `noise_loop` and the residuals of `log` (sampled at
/// `rate` \[Hz\]) against it over `band` \[Hz\]; `saturated` holds the samples
/// each of `commands` (the controller's outputs) was saturated in the run;
/// `Err(Interrupted)` once `stop` is found set.
pub fn budget_report(
    noise_loop: &NoiseLoop,
    log: &ResidualLog,
    rate: f64,
    band: (f64, f64),
    (commands, saturated): (&[String], &[f64]),
    stop: &AtomicBool,
) -> Result<BudgetReport, AnalysisError> {
    let interrupted = |_: LoopError| AnalysisError::Interrupted;
    let segment = segment_length(log.t.len());
    let mut measured = Vec::with_capacity(log.total.len() * 3);
    let mut welch_frequency = Vec::new();
    for series in log.total.iter().flatten() {
        let spectrum = welch(series, rate, segment).map_err(AnalysisError::Spectrum)?;
        measured.push(log_bin(&spectrum, BINS_PER_DECADE).map_err(AnalysisError::Compliance)?);
        welch_frequency = spectrum.frequency;
    }
    let first = measured.first().ok_or(AnalysisError::TestMass(1))?;
    let predicted = noise_loop
        .binned_totals(first, &welch_frequency, BINS_PER_DECADE, stop)
        .map_err(interrupted)?;
    let names = residual_names();
    let agreement = names
        .iter()
        .zip(&measured)
        .zip(&predicted)
        .filter_map(|((name, m), p)| agreement(name, m, p, band))
        .collect();
    #[allow(clippy::cast_precision_loss)]
    let (lowest, nyquist) = (rate / segment as f64, rate / 2.0);
    let decades = (nyquist / lowest).log10();
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let points = (decades * BUDGET_PER_DECADE as f64).ceil() as usize;
    #[allow(clippy::cast_precision_loss)]
    let grid: Vec<f64> = (0..points)
        .map(|k| lowest * 10f64.powf(decades * k as f64 / points as f64))
        .collect();
    let saturated = (0..names.len())
        .map(|r| {
            noise_loop
                .actuators(r)
                .iter()
                .filter_map(|&k| {
                    let samples = saturated.get(k).copied().unwrap_or(0.0);
                    (samples > 0.0).then(|| (commands.get(k).cloned().unwrap_or_default(), samples))
                })
                .collect()
        })
        .collect();
    Ok(BudgetReport {
        budget: noise_loop.budget(&grid, stop).map_err(interrupted)?,
        measured,
        predicted,
        agreement,
        saturated,
        band,
    })
}
