//! What a closed-loop run and its design amount to, as numbers: the
//! designed controller's record (gains, closed-loop poles, margins per
//! loop), TM_1's residual-acceleration spectra against the 3e-15
//! m/s^2/sqrt(Hz) requirement over 0.1-30 mHz (docs/parameters.md), and
//! how far each test mass strayed in its gap.

use dfacs_core::residual::ResidualLog;
use nalgebra::{Complex, DMatrix};

use crate::control::design::{Design, LqgSpec};
use crate::control::margins::{LoopMargins, loop_margins};
use crate::spectrum::{Spectrum, SpectrumError, welch};

/// The acceleration-noise requirement [m/s^2/sqrt(Hz)] (docs/parameters.md).
pub const REQUIREMENT_ASD: f64 = 3e-15;
/// The band it applies to [Hz].
pub const BAND: (f64, f64) = (1e-4, 3e-2);

/// Spectra of a log and where they stand against the requirement.
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseReport {
    pub total: Spectrum,
    pub coupling: Spectrum,
    /// Over the requirement band: largest and median ASD over the
    /// requirement, total and coupling part.
    pub total_band: BandFigures,
    pub coupling_band: BandFigures,
}

/// An ASD's largest and median ratio to the requirement over [`BAND`],
/// and the frequency of the largest.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BandFigures {
    pub max_ratio: f64,
    pub at_hz: f64,
    pub median_ratio: f64,
    pub bins: usize,
}

fn band_figures(s: &Spectrum) -> BandFigures {
    let mut ratios: Vec<(f64, f64)> = s
        .frequency
        .iter()
        .zip(&s.asd)
        .filter(|(f, _)| (BAND.0..=BAND.1).contains(*f))
        .map(|(f, a)| (a / REQUIREMENT_ASD, *f))
        .collect();
    let (max_ratio, at_hz) = ratios
        .iter()
        .copied()
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap_or((f64::NAN, f64::NAN));
    ratios.sort_by(|a, b| a.0.total_cmp(&b.0));
    let median_ratio = ratios.get(ratios.len() / 2).map_or(f64::NAN, |r| r.0);
    BandFigures {
        max_ratio,
        at_hz,
        median_ratio,
        bins: ratios.len(),
    }
}

/// Welch segments: the longest power of two that fits three times into
/// the log, so that at least five half-overlapping segments are averaged
/// and the lowest bins sit below the band's 0.1 mHz for a day at 10 Hz.
pub fn segment_length(samples: usize) -> usize {
    let third = (samples / 3).max(2);
    1 << third.ilog2()
}

/// The spectra of `log`, sampled at `rate` [Hz].
pub fn analyse(log: &ResidualLog, rate: f64) -> Result<NoiseReport, SpectrumError> {
    let segment = segment_length(log.total.len());
    let total = welch(&log.total, rate, segment)?;
    let coupling = welch(&log.coupling, rate, segment)?;
    Ok(NoiseReport {
        total_band: band_figures(&total),
        coupling_band: band_figures(&coupling),
        total,
        coupling,
    })
}

/// A margin and the loop it belongs to.
pub type LoopFigure<'a> = (f64, &'a str);

/// A pole: discrete `z` and its continuous equivalent `ln(z) / Ts`.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Pole {
    pub re: f64,
    pub im: f64,
    pub modulus: f64,
    /// `ln(z) / Ts` [1/s].
    pub s_re: f64,
    pub s_im: f64,
}

/// A designed controller as `controller.json` records it.
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ControllerRecord<'a> {
    pub spec: &'a LqgSpec,
    /// The loop inputs, order of the gain's rows.
    pub inputs: Vec<&'static str>,
    /// The design states, order of the gain's columns.
    pub states: Vec<String>,
    /// `du = -K dx+`, rows per input [input unit per state unit].
    pub gain: Vec<Vec<f64>>,
    /// `dx+ = dx- + L (y - C dx-)`, rows per state.
    pub estimator: Vec<Vec<f64>>,
    /// Plant and controller together, by modulus.
    pub closed_loop_poles: Vec<Pole>,
    /// The orbit states' continuous-time eigenvalues (no loop acts on
    /// them) [1/s].
    pub orbit_eigenvalues: Vec<[f64; 2]>,
    pub margins: Vec<LoopMargins>,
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

impl<'a> ControllerRecord<'a> {
    pub fn new(design: &'a Design) -> Self {
        let ts = design.spec.sample_period;
        let states = design
            .structure
            .states
            .iter()
            .filter_map(|&r| design.reduction.states.get(r).map(|s| s.name.clone()))
            .collect();
        Self {
            spec: &design.spec,
            inputs: design.structure.input_names(),
            states,
            gain: rows(&design.gain),
            estimator: rows(&design.estimator),
            closed_loop_poles: design.closed_loop.iter().map(|z| pole(*z, ts)).collect(),
            orbit_eigenvalues: design.orbit.iter().map(|l| [l.re, l.im]).collect(),
            margins: loop_margins(design),
        }
    }

    /// The smallest phase and upward gain margin over the loops, and the
    /// loops they belong to.
    pub fn worst_margins(&self) -> Option<(LoopFigure<'_>, LoopFigure<'_>)> {
        let pm = self
            .margins
            .iter()
            .filter_map(|m| m.phase_margin_deg.map(|v| (v, m.input)))
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        let gm = self
            .margins
            .iter()
            .filter_map(|m| m.gain_margin_up_db.map(|v| (v, m.input)))
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        Some((pm, gm))
    }
}

/// A test mass's largest excursion per ORF axis over the run, and its
/// largest share of the gap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Excursion {
    /// Largest |r_M| per axis [m].
    pub offset: [f64; 3],
    /// The largest `offset / gap` and its axis (0, 1, 2 for x, y, z).
    pub share_of_gap: f64,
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
