//! The noise budget of a sampled loop: how much of each test mass's
//! residual acceleration along each ORF axis each noise source makes, from
//! the closed loop's transfer functions.
//!
//! The loop is that of [`super::loop_model`] (plant with its delays, any
//! [`StateSpace`] controller) driven by every source the run injects: the
//! noise held on each entry of u (actuators, added to the command as
//! applied) and of w (test-mass force noise), both held over a sample as
//! the plant's inputs are, and each sensor's noise on its readings. The
//! output is the residual acceleration `F_M / m_M` at the samples
//! ([`dfacs_core::residual`]), linearised at the nominal state:
//! `r = J_x T dx_r + J_u u + J_w w`, with u the commands as applied.
//!
//! All of it is discrete and exact at the samples: a source of one-sided
//! ASD `a(f)` adds `|H(e^(i 2 pi f Ts))|^2 a(f)^2` to the PSD of the sampled
//! residual, `H` its closed-loop transfer (white sequences of variance
//! `a^2 / (2 Ts)` have one-sided density `a^2`). What it leaves out is what
//! is not linear and stationary: saturation, the settling from the initial
//! state and the slow deterministic forces (solar radiation pressure).

use core::fmt;
use std::sync::atomic::AtomicBool;

use dfacs_core::forces::RESIDUALS;
use dfacs_core::jacobian::residual_jacobians;
use dfacs_core::layout::blocks;
use dfacs_core::params::Params;
use dfacs_core::shaped_noise::ShapedNoise;
use dfacs_core::state::{NU, NW, nominal};
use nalgebra::{Complex, DMatrix};
use statrs::distribution::{ChiSquared, ContinuousCDF};

use super::loop_model::{LoopError, SampledPlant, closed_loop, input_measurements, output_entries};
use super::loop_shapes::{CMatrix, complex, poll, response};
use super::sensors::Sensors;
use super::state_space::StateSpace;
use crate::compliance::LogSpectrum;
use crate::linear::Reduction;

/// Why no budget.
#[derive(Clone, Debug, PartialEq)]
pub enum BudgetError {
    /// The closed loop could not be formed (sizes, names, a sensor's noise).
    Loop(LoopError),
    /// A sensor samples slower than the controller: the loop is periodic,
    /// not time-invariant at the controller's rate.
    Periodic,
    /// The operating state has no reduction (a quaternion is not unit).
    Reduction(String),
}

impl fmt::Display for BudgetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BudgetError::Loop(e) => e.fmt(f),
            BudgetError::Periodic => write!(
                f,
                "a sensor samples slower than the controller: the loop is periodic, \
                 and its budget is not that of a time-invariant loop"
            ),
            BudgetError::Reduction(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for BudgetError {}

/// What a noise source is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SourceKind {
    /// Noise on a sensor's readings.
    Sensor,
    /// Noise on a block of u as applied.
    Actuator,
    /// Noise on a block of w.
    Disturbance,
}

impl SourceKind {
    /// The kind as records spell it: `sensor`, `actuator`, `disturbance`.
    pub fn as_str(self) -> &'static str {
        match self {
            SourceKind::Sensor => "sensor",
            SourceKind::Actuator => "actuator",
            SourceKind::Disturbance => "disturbance",
        }
    }
}

/// One independent source: the noise inputs it drives.
#[derive(Clone, Debug)]
struct Source {
    name: String,
    kind: SourceKind,
    /// (column of the loop's noise inputs, its ASD).
    columns: Vec<(usize, Asd)>,
}

/// A noise input's one-sided ASD.
#[derive(Clone, Debug)]
enum Asd {
    White(f64),
    /// A sensor's shaping filter, whose response the realisation has.
    Shaped(Box<ShapedNoise>),
}

impl Asd {
    fn at(&self, f: f64) -> f64 {
        match self {
            Asd::White(a) => *a,
            Asd::Shaped(filter) => filter.response(f),
        }
    }
}

/// The closed loop from its noise inputs to the residual accelerations.
#[derive(Clone, Debug)]
pub struct NoiseLoop {
    a: CMatrix,
    b: CMatrix,
    c: CMatrix,
    d: CMatrix,
    ts: f64,
    sources: Vec<Source>,
    /// Per residual, the controller outputs that act on it directly.
    actuators: Vec<Vec<usize>>,
}

/// The row of test mass `test_mass` (1-based) along ORF axis `axis` (0,
/// 1, 2) among the residual accelerations.
pub fn residual_row(test_mass: usize, axis: usize) -> usize {
    3 * test_mass.saturating_sub(1) + axis
}

/// Names of the residual accelerations, `TM1 x` ...
pub fn residual_names() -> Vec<String> {
    (0..RESIDUALS)
        .map(|r| format!("TM{} {}", r / 3 + 1, ["x", "y", "z"][r % 3]))
        .collect()
}

/// One source per block of `entries` (u or w) with noise on it.
fn block_sources(
    layout: &[blocks::Block],
    asd: &[f64],
    first_column: usize,
    kind: SourceKind,
) -> Vec<Source> {
    layout
        .iter()
        .filter_map(|block| {
            let columns: Vec<(usize, Asd)> = (block.start..block.start + block.len)
                .filter(|&i| asd.get(i).is_some_and(|a| *a > 0.0))
                .map(|i| (first_column + i, Asd::White(asd[i])))
                .collect();
            (!columns.is_empty()).then(|| Source {
                name: block.name.to_owned(),
                kind,
                columns,
            })
        })
        .collect()
}

impl NoiseLoop {
    /// The loop of `controller` on `plant` (the truth's, whose inputs are
    /// the controller's outputs) read by `sensors`, with the held noise
    /// `asd_u`, `asd_w` of the run, linearised at the nominal state of
    /// `params`.
    pub fn new(
        plant: &SampledPlant,
        controller: &StateSpace,
        sensors: &Sensors,
        asd_u: &[f64; NU],
        asd_w: &[f64; NW],
        params: &Params<f64>,
    ) -> Result<Self, BudgetError> {
        if !sensors.at_controller_rate() {
            return Err(BudgetError::Periodic);
        }
        let x_op = nominal(params).to_flat();
        let reduction = Reduction::at(&x_op).map_err(|e| BudgetError::Reduction(e.to_string()))?;
        let jacobians = residual_jacobians(&x_op, &[0.0; NU], &[0.0; NW], params);
        let a_loop = closed_loop(plant, controller).map_err(BudgetError::Loop)?;
        let rows = input_measurements(controller, &plant.outputs).map_err(BudgetError::Loop)?;
        let commands = output_entries(controller).map_err(BudgetError::Loop)?;
        let (np, nc) = (plant.a.nrows(), controller.a.nrows());
        let (p, m) = (sensors.len(), commands.len());
        let (columns, sensor_column) = (NU + NW + p, NU + NW);

        // Sensor noise: on the first stage of a delayed reading's chain,
        // on the reading itself otherwise.
        let mut chain_entry = DMatrix::zeros(np, p);
        let mut direct = DMatrix::zeros(p, p);
        let mut at = plant.states.len();
        for (j, d) in sensors.delays().into_iter().enumerate() {
            if d == 0 {
                direct[(j, j)] = 1.0;
            } else {
                chain_entry[(at, j)] = 1.0;
                at += d;
            }
        }
        let read = direct.select_rows(&rows);
        let mut b = DMatrix::zeros(np + nc, columns);
        b.view_mut((0, 0), (np, NU)).copy_from(&plant.b_all);
        b.view_mut((0, NU), (np, NW)).copy_from(&plant.e);
        b.view_mut((0, sensor_column), (np, p))
            .copy_from(&(chain_entry + &plant.b * &controller.d * &read));
        b.view_mut((np, sensor_column), (nc, p))
            .copy_from(&(&controller.b * &read));

        // The commands as applied: the delay chain's oldest, or the one
        // just computed.
        let (applied_c, applied_d) = match &plant.applied {
            Some(oldest) => {
                let mut c = DMatrix::zeros(m, np + nc);
                c.view_mut((0, 0), (m, np)).copy_from(oldest);
                (c, DMatrix::zeros(m, columns))
            }
            None => {
                let cy = plant.measure.select_rows(&rows);
                let mut c = DMatrix::zeros(m, np + nc);
                c.view_mut((0, 0), (m, np)).copy_from(&(&controller.d * cy));
                c.view_mut((0, np), (m, nc)).copy_from(&controller.c);
                let mut d = DMatrix::zeros(m, columns);
                d.view_mut((0, sensor_column), (m, p))
                    .copy_from(&(&controller.d * &read));
                (c, d)
            }
        };
        let actuators = (0..RESIDUALS)
            .map(|r| {
                (0..m)
                    .filter(|&k| jacobians.u[(r, commands[k])] != 0.0)
                    .collect()
            })
            .collect();
        let mut place = DMatrix::zeros(NU, m);
        for (k, &entry) in commands.iter().enumerate() {
            place[(entry, k)] = 1.0;
        }
        let j_u = DMatrix::from_column_slice(RESIDUALS, NU, jacobians.u.as_slice());
        let j_w = DMatrix::from_column_slice(RESIDUALS, NW, jacobians.w.as_slice());
        let j_x =
            DMatrix::from_column_slice(RESIDUALS, jacobians.x.ncols(), jacobians.x.as_slice())
                * &reduction.t;
        let mut c = &j_u * &place * applied_c;
        let mut on_plant = c.view_mut((0, 0), (RESIDUALS, plant.states.len()));
        on_plant += j_x.select_columns(&plant.states);
        let mut d = &j_u * &place * applied_d;
        let mut on_u = d.view_mut((0, 0), (RESIDUALS, NU));
        on_u += &j_u;
        let mut on_w = d.view_mut((0, NU), (RESIDUALS, NW));
        on_w += &j_w;

        let mut sources = block_sources(&blocks::U, asd_u, 0, SourceKind::Actuator);
        for (j, mj) in sensors.measurements().enumerate() {
            let Some(Some(table)) = mj.sensor.noise.get(mj.entry) else {
                continue;
            };
            let asd = if table.is_white() {
                Asd::White(table.asd(1.0))
            } else {
                Asd::Shaped(Box::new(
                    ShapedNoise::new(table, 1.0 / controller.ts, 0).map_err(|e| {
                        BudgetError::Loop(LoopError::Noise {
                            sensor: mj.sensor.label.clone(),
                            message: e.to_string(),
                        })
                    })?,
                ))
            };
            let column = (sensor_column + j, asd);
            match sources
                .iter_mut()
                .find(|s| s.kind == SourceKind::Sensor && s.name == mj.sensor.label)
            {
                Some(s) => s.columns.push(column),
                None => sources.push(Source {
                    name: mj.sensor.label.clone(),
                    kind: SourceKind::Sensor,
                    columns: vec![column],
                }),
            }
        }
        sources.extend(block_sources(
            &blocks::W,
            asd_w,
            NU,
            SourceKind::Disturbance,
        ));
        Ok(Self {
            a: complex(&a_loop),
            b: complex(&b),
            c: complex(&c),
            d: complex(&d),
            ts: plant.ts,
            sources,
            actuators,
        })
    }

    /// Each source's name and kind, in the budget's order.
    pub fn sources(&self) -> Vec<(String, SourceKind)> {
        self.sources
            .iter()
            .map(|s| (s.name.clone(), s.kind))
            .collect()
    }

    /// The controller outputs (indices) that act on residual `r` directly
    /// (`F_E2_3` on TM2 z): where one saturates, the loop is not the
    /// linear one the budget is of.
    pub fn actuators(&self, r: usize) -> &[usize] {
        self.actuators.get(r).map_or(&[], Vec::as_slice)
    }

    /// `[residual][source]` PSD at `f` [Hz]; NaN at a closed-loop pole.
    fn psd_at(&self, f: f64) -> Vec<Vec<f64>> {
        let z = Complex::from_polar(1.0, 2.0 * std::f64::consts::PI * f * self.ts);
        let h = response(&self.a, &self.b, &self.c, &self.d, z);
        (0..RESIDUALS)
            .map(|r| {
                self.sources
                    .iter()
                    .map(|s| {
                        h.as_ref().map_or(f64::NAN, |h| {
                            s.columns
                                .iter()
                                .map(|(col, asd)| h[(r, *col)].norm_sqr() * asd.at(f).powi(2))
                                .sum()
                        })
                    })
                    .collect()
            })
            .collect()
    }

    /// The budget at `frequency` \[Hz\]; `Err(Interrupted)` once `stop`
    /// is found set (polled at each frequency).
    pub fn budget(&self, frequency: &[f64], stop: &AtomicBool) -> Result<NoiseBudget, LoopError> {
        let mut psd = (0..RESIDUALS)
            .map(|_| {
                (0..self.sources.len())
                    .map(|_| Vec::with_capacity(frequency.len()))
                    .collect()
            })
            .collect::<Vec<Vec<Vec<f64>>>>();
        for &f in frequency {
            poll(stop)?;
            for (r, row) in self.psd_at(f).into_iter().enumerate() {
                for (s, v) in row.into_iter().enumerate() {
                    psd[r][s].push(v);
                }
            }
        }
        Ok(NoiseBudget {
            frequency: frequency.to_vec(),
            outputs: residual_names(),
            sources: self.sources(),
            psd,
        })
    }

    /// Each residual's total PSD as Welch's estimate averages it,
    /// `[residual][bin]`: for each of `bins` (from
    /// [`crate::compliance::log_bin`] at `per_decade`) the mean over its
    /// member Welch frequencies `welch_frequency` (at most `MEMBERS` of
    /// them, evenly spread, where a bin has more); `Err(Interrupted)` once
    /// `stop` is found set (polled at each bin).
    pub fn binned_totals(
        &self,
        bins: &LogSpectrum,
        welch_frequency: &[f64],
        per_decade: usize,
        stop: &AtomicBool,
    ) -> Result<Vec<Vec<f64>>, LoopError> {
        const MEMBERS: usize = 32;
        #[allow(clippy::cast_precision_loss)]
        let n = per_decade as f64;
        let index = |f: f64| (n * f.log10()).floor();
        let mut totals = (0..RESIDUALS)
            .map(|_| Vec::with_capacity(bins.bins.len()))
            .collect::<Vec<Vec<f64>>>();
        for bin in &bins.bins {
            poll(stop)?;
            let members: Vec<f64> = welch_frequency
                .iter()
                .copied()
                .filter(|&f| f > 0.0 && index(f) == index(bin.frequency))
                .collect();
            let stride = members.len().div_ceil(MEMBERS).max(1);
            let mut sum = [0.0; RESIDUALS];
            let mut count = 0.0;
            for f in members.into_iter().step_by(stride) {
                for (total, row) in sum.iter_mut().zip(self.psd_at(f)) {
                    *total += row.iter().sum::<f64>();
                }
                count += 1.0;
            }
            for (t, v) in totals.iter_mut().zip(sum) {
                t.push(v / count);
            }
        }
        Ok(totals)
    }
}

/// Each source's share of each residual's PSD.
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseBudget {
    /// \[Hz\]
    pub frequency: Vec<f64>,
    /// The residual accelerations, `TM1 x` ...
    pub outputs: Vec<String>,
    /// Each source's name (a sensor's label, a block of u or w) and kind.
    pub sources: Vec<(String, SourceKind)>,
    /// `[output][source][frequency]`, one-sided [(m/s^2)^2/Hz].
    pub psd: Vec<Vec<Vec<f64>>>,
}

impl NoiseBudget {
    /// Each source's PSD of output `r` integrated over `band` \[Hz\] by
    /// trapezoids on the grid [(m/s^2)^2]: its share of the band's power
    /// (empty if there is no output `r`).
    pub fn band_power(&self, r: usize, band: (f64, f64)) -> Vec<f64> {
        self.psd.get(r).map_or_else(Vec::new, |sources| {
            sources
                .iter()
                .map(|curve| {
                    self.frequency
                        .windows(2)
                        .zip(curve.windows(2))
                        .filter(|(f, _)| f[0] >= band.0 && f[1] <= band.1)
                        .map(|(f, p)| 0.5 * (p[0] + p[1]) * (f[1] - f[0]))
                        .sum()
                })
                .collect()
        })
    }

    /// Output `r`'s total PSD at each frequency (empty if there is no
    /// output `r`).
    pub fn total(&self, r: usize) -> Vec<f64> {
        let Some(sources) = self.psd.get(r) else {
            return Vec::new();
        };
        (0..self.frequency.len())
            .map(|k| sources.iter().filter_map(|s| s.get(k)).sum())
            .collect()
    }
}

/// The chance the chi-square interval of a bin covers its estimate.
pub const AGREEMENT_LEVEL: f64 = 0.99;
/// The share of the band's bins whose estimate must lie in that interval.
pub const AGREEMENT_SHARE: f64 = 0.95;

/// One log bin of a run's estimate against the budget's prediction.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BinCheck {
    /// \[Hz\]
    pub frequency: f64,
    /// The run's ASD [m/s^2/sqrt(Hz)].
    pub measured: f64,
    /// The budget's total ASD in the bin [m/s^2/sqrt(Hz)].
    pub predicted: f64,
    /// Equivalent degrees of freedom of the run's estimate.
    pub dof: f64,
    /// The interval of `measured / predicted` an estimate of the predicted
    /// spectrum falls in with probability [`AGREEMENT_LEVEL`]: its low end.
    pub ratio_low: f64,
    /// The interval's high end.
    pub ratio_high: f64,
    /// Whether `measured / predicted` lies in the interval.
    pub inside: bool,
}

/// A run's estimate of one residual against the budget, over a band.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Agreement {
    /// The residual's name, `TM1 x` ...
    pub output: String,
    /// The bins whose centres lie in the band, by frequency.
    pub bins: Vec<BinCheck>,
    /// Bins inside their interval.
    pub inside: usize,
    /// Whether at least [`AGREEMENT_SHARE`] of the bins are.
    pub agrees: bool,
}

/// `measured` (log bins of a run's Welch estimate, with their degrees of
/// freedom) against `predicted` (the budget's PSD per bin, from
/// [`NoiseLoop::binned_totals`]) over `band` \[Hz\]: a bin agrees when
/// `nu measured^2 / predicted^2` lies in the central [`AGREEMENT_LEVEL`]
/// interval of chi-square(nu). `None` if no bin lies in the band.
pub fn agreement(
    output: &str,
    measured: &LogSpectrum,
    predicted: &[f64],
    band: (f64, f64),
) -> Option<Agreement> {
    let tail = (1.0 - AGREEMENT_LEVEL) / 2.0;
    let bins: Vec<BinCheck> = measured
        .bins
        .iter()
        .zip(predicted)
        .filter(|(b, _)| (band.0..=band.1).contains(&b.frequency))
        .map(|(b, &psd)| {
            let (ratio_low, ratio_high) =
                ChiSquared::new(b.dof).map_or((f64::NAN, f64::NAN), |c| {
                    (
                        (c.inverse_cdf(tail) / b.dof).sqrt(),
                        (c.inverse_cdf(1.0 - tail) / b.dof).sqrt(),
                    )
                });
            let predicted = psd.sqrt();
            let ratio = b.asd / predicted;
            BinCheck {
                frequency: b.frequency,
                measured: b.asd,
                predicted,
                dof: b.dof,
                ratio_low,
                ratio_high,
                inside: (ratio_low..=ratio_high).contains(&ratio),
            }
        })
        .collect();
    if bins.is_empty() {
        return None;
    }
    let inside = bins.iter().filter(|b| b.inside).count();
    #[allow(clippy::cast_precision_loss)]
    let agrees = inside as f64 >= AGREEMENT_SHARE * bins.len() as f64;
    Some(Agreement {
        output: output.to_owned(),
        bins,
        inside,
        agrees,
    })
}
