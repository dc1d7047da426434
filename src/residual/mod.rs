//! The figure of merit of a closed-loop run: the residual acceleration of
//! TM_1 along its sensitive axis (ORF_1 x), its amplitude spectral density
//! and the 3e-15 m/s^2/sqrt(Hz) requirement over 0.1-30 mHz
//! (docs/parameters.md), and how far each test mass strayed in its housing.
//!
//! The residual acceleration is the non-gravitational force on TM_1 per
//! unit mass, `F_M / m_M = (F_E + F_C + F_DM) / m_M` (docs/model.md section 5):
//! what a drag-free test mass must keep below the requirement. It is logged
//! at every control sample, where u and the noise change; between samples
//! only the coupling term moves, smoothly, at the loops' bandwidths.
//! Its "coupling" part `(F_E + F_C) / m_M` is what the spacecraft and the
//! loops add (stiffness times the offsets, electrostatic actuation); the
//! rest is the force noise injected on the test mass itself.

use serde::Serialize;

use crate::forces::loads;
use crate::params::Params;
use crate::simulate::Sample;
use crate::spectrum::{Spectrum, SpectrumError, welch};
use crate::state::{Control, Disturbance, State};

/// The acceleration-noise requirement [m/s^2/sqrt(Hz)] (docs/parameters.md).
pub const REQUIREMENT_ASD: f64 = 3e-15;
/// The band it applies to [Hz].
pub const BAND: (f64, f64) = (1e-4, 3e-2);

/// The samples of one run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ResidualLog {
    /// Sample instants [s].
    pub t: Vec<f64>,
    /// `F_M,x / m_M` of TM_1 [m/s^2].
    pub total: Vec<f64>,
    /// `(F_E + F_C)_x / m_M` of TM_1 [m/s^2].
    pub coupling: Vec<f64>,
    /// Largest |r_M| per ORF axis over the samples, TM_1 and TM_2 [m].
    pub max_offset: [[f64; 3]; 2],
}

impl ResidualLog {
    /// Adds one control sample.
    pub fn record(&mut self, sample: &Sample<'_>, params: &Params) {
        let x = State::<f64>::from_array(sample.x);
        let u = Control::<f64>::from_array(sample.u);
        let w = Disturbance::<f64>::from_array(sample.w);
        let l = loads(&x, &u, &w, params);
        let tm1 = &l.assemblies[0];
        self.t.push(sample.t);
        self.total.push(tm1.f_m.x / params.m_m);
        self.coupling.push(tm1.f_i.x / params.m_m);
        for (max, tm) in self.max_offset.iter_mut().zip(&x.tm) {
            for (m, r) in max.iter_mut().zip(tm.r.iter()) {
                *m = m.max(r.abs());
            }
        }
    }
}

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
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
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

mod plot;
pub use plot::write_plot;
