//! Seeded coloured noise whose one-sided amplitude spectral density follows
//! a table: white noise of unit density through a cascade of first-order
//! recursive sections, so that a sample costs a few multiplications per
//! section and the realisation's spectrum is known exactly
//! ([`ShapedNoise::response`]).
//!
//! The sections come from a Bode asymptote of integer slopes fitted to the
//! table's log-log curve: the asymptote starts flat at the first ASD, and
//! whenever it strays more than [`TOLERANCE_DECADES`] from the target its
//! slope steps by one toward it (a zero where the slope rises, a pole where
//! it falls); at the last point its remaining slope is cancelled, since the
//! target is flat beyond. Levenberg-Marquardt then moves the corners so
//! that the true, smooth response follows the table in least squares (the
//! asymptote alone may sit anywhere within its tolerance and errs by 3 dB
//! at an isolated corner). The fit runs on the bilinear transform's warped
//! axis `log10 tan(pi f / fs)`, on which the discrete filter's response is
//! exactly its analogue prototype's, so the corners land where the fit put
//! them (pre-warping), nothing distorts toward Nyquist, and every corner is
//! below Nyquist. Kinks of the table (its ends, where it turns flat) are
//! rounded off: a first-order section cannot turn sharply.

use core::fmt;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// The most points a table may have.
pub const MAX_POINTS: usize = 1000;
/// The most first-order sections a fit may need (bounds memory and time
/// for tables with near-vertical steps).
pub const MAX_SECTIONS: usize = 2000;
/// How far \[decades\] the Bode asymptote may stray from the table's curve.
pub const TOLERANCE_DECADES: f64 = 0.05;
/// The fit's step along the warped axis [decades]: an overshoot past the
/// tolerance is at most a slope difference times this.
const FIT_STEP: f64 = TOLERANCE_DECADES / 50.0;

/// Why a table or its noise source was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapingError {
    /// No points.
    Empty,
    /// More than [`MAX_POINTS`] points.
    TooManyPoints {
        /// How many points the table has.
        points: usize,
    },
    /// A frequency that is not positive and finite.
    Frequency {
        /// The point's index in the table, from 0.
        point: usize,
        /// Its frequency \[Hz\].
        value: f64,
    },
    /// A frequency not above the previous point's.
    NotIncreasing {
        /// The point's index in the table, from 0.
        point: usize,
        /// Its frequency \[Hz\].
        value: f64,
        /// The previous point's frequency \[Hz\].
        previous: f64,
    },
    /// An ASD that is not positive and finite.
    Asd {
        /// The point's index in the table, from 0.
        point: usize,
        /// Its ASD, in the table's unit per sqrt(Hz).
        value: f64,
    },
    /// A sample rate that is not positive and finite.
    Rate(f64),
    /// A point at or above the Nyquist frequency `rate / 2`.
    AboveNyquist {
        /// The point's index in the table, from 0.
        point: usize,
        /// Its frequency \[Hz\].
        value: f64,
        /// The sample rate \[Hz\].
        rate: f64,
    },
    /// The fit needs more than [`MAX_SECTIONS`] sections.
    TooManySections,
}

impl ShapingError {
    /// The index of the offending point, where one is at fault.
    pub fn point(&self) -> Option<usize> {
        match self {
            ShapingError::Frequency { point, .. }
            | ShapingError::NotIncreasing { point, .. }
            | ShapingError::Asd { point, .. }
            | ShapingError::AboveNyquist { point, .. } => Some(*point),
            ShapingError::Empty
            | ShapingError::TooManyPoints { .. }
            | ShapingError::Rate(_)
            | ShapingError::TooManySections => None,
        }
    }
}

impl fmt::Display for ShapingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShapingError::Empty => write!(f, "an ASD table needs at least one point"),
            ShapingError::TooManyPoints { points } => {
                write!(
                    f,
                    "an ASD table has at most {MAX_POINTS} points, got {points}"
                )
            }
            ShapingError::Frequency { point, value } => write!(
                f,
                "point {point}: frequency must be positive and finite, got {value} Hz"
            ),
            ShapingError::NotIncreasing {
                point,
                value,
                previous,
            } => write!(
                f,
                "point {point}: frequencies must increase strictly, got {value} Hz after {previous} Hz"
            ),
            ShapingError::Asd { point, value } => write!(
                f,
                "point {point}: ASD must be positive and finite, got {value}"
            ),
            ShapingError::Rate(rate) => {
                write!(f, "sample rate must be positive and finite, got {rate} Hz")
            }
            ShapingError::AboveNyquist { point, value, rate } => write!(
                f,
                "point {point}: frequency {value} Hz must be below the Nyquist frequency {} Hz of rate {rate} Hz",
                rate / 2.0
            ),
            ShapingError::TooManySections => write!(
                f,
                "the table needs more than {MAX_SECTIONS} first-order sections to stay within \
                 {TOLERANCE_DECADES} decade of it; smooth its steep steps"
            ),
        }
    }
}

impl std::error::Error for ShapingError {}

/// A validated table of (frequency \[Hz\], ASD [unit/sqrt(Hz)]) points:
/// frequencies positive, finite and strictly increasing, ASDs positive and
/// finite, 1 to [`MAX_POINTS`] points.
#[derive(Clone, Debug, PartialEq)]
pub struct AsdTable {
    /// (log10 f, log10 ASD), where the interpolation is linear.
    log_points: Vec<(f64, f64)>,
}

impl AsdTable {
    /// The table of `points`, each `[frequency, asd]`.
    pub fn new(points: &[[f64; 2]]) -> Result<Self, ShapingError> {
        if points.is_empty() {
            return Err(ShapingError::Empty);
        }
        if points.len() > MAX_POINTS {
            return Err(ShapingError::TooManyPoints {
                points: points.len(),
            });
        }
        let mut previous: Option<f64> = None;
        for (point, &[frequency, asd]) in points.iter().enumerate() {
            if !(frequency > 0.0 && frequency.is_finite()) {
                return Err(ShapingError::Frequency {
                    point,
                    value: frequency,
                });
            }
            if let Some(previous) = previous.filter(|p| frequency <= *p) {
                return Err(ShapingError::NotIncreasing {
                    point,
                    value: frequency,
                    previous,
                });
            }
            if !(asd > 0.0 && asd.is_finite()) {
                return Err(ShapingError::Asd { point, value: asd });
            }
            previous = Some(frequency);
        }
        Ok(Self {
            log_points: points.iter().map(|[f, a]| (f.log10(), a.log10())).collect(),
        })
    }

    /// Whether the table is one point: white noise at every frequency.
    pub fn is_white(&self) -> bool {
        self.log_points.len() == 1
    }

    /// The ASD at `f` \[Hz\]: linear in log-log between points, flat beyond
    /// the first and the last (and at the first for `f <= 0` or NaN).
    pub fn asd(&self, f: f64) -> f64 {
        if f > 0.0 {
            10f64.powf(self.log_asd(f.log10()))
        } else {
            self.log_points
                .first()
                .map_or(f64::NAN, |p| 10f64.powf(p.1))
        }
    }

    /// log10 of the ASD at `x = log10 f`.
    fn log_asd(&self, x: f64) -> f64 {
        let above = self.log_points.partition_point(|p| p.0 < x);
        match (
            above.checked_sub(1).and_then(|i| self.log_points.get(i)),
            self.log_points.get(above),
        ) {
            (Some(&(x0, y0)), Some(&(x1, y1))) => y0 + (y1 - y0) * (x - x0) / (x1 - x0),
            (Some(p), None) | (None, Some(p)) => p.1,
            (None, None) => f64::NAN,
        }
    }

    fn first(&self) -> Option<(f64, f64)> {
        self.log_points.first().copied()
    }

    fn last(&self) -> Option<(f64, f64)> {
        self.log_points.last().copied()
    }
}

/// One first-order section `(1 + s/wz)/(1 + s/wp)` by the bilinear
/// transform, as `y[n] = b0 x[n] + b1 x[n-1] - a1 y[n-1]`; unity gain at DC.
#[derive(Clone, Debug, PartialEq)]
struct Section {
    b0: f64,
    b1: f64,
    a1: f64,
    x1: f64,
    y1: f64,
}

impl Section {
    /// From the corners' warped values `c = 1 / tan(pi f / fs)`.
    fn new(c_zero: f64, c_pole: f64) -> Self {
        let a0 = 1.0 + c_pole;
        Self {
            b0: (1.0 + c_zero) / a0,
            b1: (1.0 - c_zero) / a0,
            a1: (1.0 - c_pole) / a0,
            x1: 0.0,
            y1: 0.0,
        }
    }

    fn step(&mut self, x: f64) -> f64 {
        let y = self.b0 * x + self.b1 * self.x1 - self.a1 * self.y1;
        self.x1 = x;
        self.y1 = y;
        y
    }

    /// |H(e^{i theta})|^2, in the half-angle form that keeps its precision
    /// at low frequencies (where b0 is close to -b1 and a1 to -1).
    fn gain_squared(&self, half_theta: f64) -> f64 {
        let (s, c) = half_theta.sin_cos();
        let num = (self.b0 + self.b1).powi(2) * c * c + (self.b0 - self.b1).powi(2) * s * s;
        let den = (1.0 + self.a1).powi(2) * c * c + (1.0 - self.a1).powi(2) * s * s;
        num / den
    }
}

/// Decades of the warped axis fitted beyond each end of the table, where
/// the refinement may move corners that shape the ends' kinks.
const MARGIN_DECADES: f64 = 1.0;
/// Levenberg-Marquardt iterations of the corners' refinement.
const REFINE_ITERATIONS: usize = 30;

/// Zeros and poles on the warped axis `u = log10 tan(pi f / fs)`, equally
/// many, each in increasing order.
#[derive(Debug, Default)]
struct Corners {
    zeros: Vec<f64>,
    poles: Vec<f64>,
}

impl Corners {
    /// log10 of the prototype's gain at `u`, exactly the discrete filter's
    /// (`log10 (1 + 10^a)` written so that it cannot overflow).
    fn log_gain(&self, u: f64) -> f64 {
        let corner = |c: &f64| {
            let a = 2.0 * (u - c);
            0.5 * (a.max(0.0) + (10f64.powf(-a.abs())).ln_1p() / std::f64::consts::LN_10)
        };
        self.zeros.iter().map(corner).sum::<f64>() - self.poles.iter().map(corner).sum::<f64>()
    }
}

/// The greedy Bode asymptote of `target` (log10 ASD at each point of
/// `grid`), starting flat at `level` and flat again after the last point.
fn asymptote(grid: &[f64], target: &[f64], mut level: f64) -> Result<Corners, ShapingError> {
    let mut corners = Corners::default();
    let mut slope = 0_i32;
    for (pair, &goal) in grid.windows(2).zip(target.iter().skip(1)) {
        let &[u, next] = pair else { continue };
        // Step the slope toward the target until the asymptote is back within
        // the tolerance at `next`; each step moves it there by next - u > 0.
        loop {
            let error = level + f64::from(slope) * (next - u) - goal;
            if error > TOLERANCE_DECADES {
                corners.poles.push(u);
                slope -= 1;
            } else if error < -TOLERANCE_DECADES {
                corners.zeros.push(u);
                slope += 1;
            } else {
                break;
            }
            if corners.zeros.len() + corners.poles.len() > 2 * MAX_SECTIONS {
                return Err(ShapingError::TooManySections);
            }
        }
        level += f64::from(slope) * (next - u);
    }
    let end = grid.last().copied().unwrap_or(0.0);
    for _ in 0..slope.unsigned_abs() {
        if slope > 0 {
            &mut corners.poles
        } else {
            &mut corners.zeros
        }
        .push(end);
    }
    if corners.zeros.len() > MAX_SECTIONS {
        return Err(ShapingError::TooManySections);
    }
    Ok(corners)
}

/// The corners of the greedy asymptote, then moved by least squares so
/// that the true (smooth) response follows the table: the asymptote alone
/// sits anywhere within its tolerance and errs most at corners.
fn fit(table: &AsdTable, rate: f64) -> Result<Corners, ShapingError> {
    let (Some((x_first, y_first)), Some((x_last, _))) = (table.first(), table.last()) else {
        return Err(ShapingError::Empty);
    };
    let warp = |x: f64| (std::f64::consts::PI * 10f64.powf(x) / rate).tan().log10();
    let unwarp = |u: f64| (rate / std::f64::consts::PI * 10f64.powf(u).atan()).log10();
    let start = warp(x_first) - MARGIN_DECADES;
    let steps = ((warp(x_last) + MARGIN_DECADES - start) / FIT_STEP).ceil();
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let grid: Vec<f64> = (0..=steps as usize)
        .map(|i| start + FIT_STEP * i as f64)
        .collect();
    let truth: Vec<f64> = grid.iter().map(|u| table.log_asd(unwarp(*u))).collect();
    let corners = asymptote(&grid, &truth, y_first)?;
    Ok(refine(corners, &grid, &truth, y_first))
}

/// Levenberg-Marquardt on the corners' positions, minimising the squared
/// log10 error of the true response over `grid`; keeps the best found.
fn refine(corners: Corners, grid: &[f64], truth: &[f64], level: f64) -> Corners {
    use nalgebra::{DMatrix, DVector};
    let zeros = corners.zeros.len();
    let residuals = |c: &Corners| -> DVector<f64> {
        DVector::from_iterator(
            grid.len(),
            grid.iter()
                .zip(truth)
                .map(|(u, t)| level + c.log_gain(*u) - t),
        )
    };
    let split = |p: &DVector<f64>| {
        let mut zs: Vec<f64> = p.iter().take(zeros).copied().collect();
        let mut ps: Vec<f64> = p.iter().skip(zeros).copied().collect();
        zs.sort_by(f64::total_cmp);
        ps.sort_by(f64::total_cmp);
        Corners {
            zeros: zs,
            poles: ps,
        }
    };
    let mut p = DVector::from_iterator(
        2 * zeros,
        corners.zeros.iter().chain(&corners.poles).copied(),
    );
    let mut r = residuals(&corners);
    let mut cost = r.norm_squared();
    let mut lambda = 1e-3;
    for _ in 0..REFINE_ITERATIONS {
        // d/dc of 0.5 log10(1 + 10^(2 (u - c))) is minus the logistic of
        // 2 ln10 (u - c); a pole enters with the opposite sign.
        let jacobian = DMatrix::from_iterator(
            grid.len(),
            p.len(),
            p.iter().enumerate().flat_map(|(k, c)| {
                let sign = if k < zeros { -1.0 } else { 1.0 };
                grid.iter().map(move |u| {
                    let a = 2.0 * std::f64::consts::LN_10 * (u - c);
                    sign / (1.0 + (-a).exp())
                })
            }),
        );
        let jtj = jacobian.transpose() * &jacobian;
        let jtr = jacobian.transpose() * &r;
        let damped = &jtj + DMatrix::from_diagonal(&jtj.diagonal().map(|d| lambda * d.max(1e-12)));
        let Some(step) = damped.cholesky().map(|c| c.solve(&jtr)) else {
            break;
        };
        let trial = &p - step;
        let trial_r = residuals(&split(&trial));
        let trial_cost = trial_r.norm_squared();
        if trial_cost < cost {
            (p, r, cost) = (trial, trial_r, trial_cost);
            lambda = (lambda / 3.0).max(1e-9);
        } else {
            lambda *= 4.0;
        }
    }
    split(&p)
}

/// Noise of the one-sided ASD of an [`AsdTable`], sampled at a rate.
///
/// The filter starts at rest: the first few `1 / (2 pi f_first)` seconds
/// lack some of the low-frequency power, so discard them where it matters.
#[derive(Clone, Debug)]
pub struct ShapedNoise {
    rng: ChaCha8Rng,
    /// The white drive's standard deviation: unit one-sided density.
    sigma: f64,
    /// The first point's ASD, the filter's gain at DC.
    gain: f64,
    rate: f64,
    sections: Vec<Section>,
}

impl ShapedNoise {
    /// Noise following `table` at `rate` \[Hz\], every point below `rate / 2`;
    /// the same seed gives the same sequence on every machine (ChaCha8).
    pub fn new(table: &AsdTable, rate: f64, seed: u64) -> Result<Self, ShapingError> {
        if !(rate > 0.0 && rate.is_finite()) {
            return Err(ShapingError::Rate(rate));
        }
        if let Some((x_last, _)) = table.last() {
            let value = 10f64.powf(x_last);
            if value >= rate / 2.0 {
                return Err(ShapingError::AboveNyquist {
                    point: table.log_points.len() - 1,
                    value,
                    rate,
                });
            }
        }
        let corners = fit(table, rate)?;
        let Some((_, y_first)) = table.first() else {
            return Err(ShapingError::Empty);
        };
        Ok(Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            sigma: (rate / 2.0).sqrt(),
            gain: 10f64.powf(y_first),
            rate,
            // c = 1 / tan(pi f / fs) = 10^-u.
            sections: corners
                .zeros
                .iter()
                .zip(&corners.poles)
                .map(|(z, p)| Section::new(10f64.powf(-z), 10f64.powf(-p)))
                .collect(),
        })
    }

    /// White noise of one-sided ASD `asd` at `rate`: no filter.
    pub fn white(asd: f64, rate: f64, seed: u64) -> Result<Self, ShapingError> {
        if !(rate > 0.0 && rate.is_finite()) {
            return Err(ShapingError::Rate(rate));
        }
        Self::new(&AsdTable::new(&[[rate / 4.0, asd]])?, rate, seed)
    }

    /// The first-order sections of the filter.
    pub fn order(&self) -> usize {
        self.sections.len()
    }

    /// The filter's ASD at `f` \[Hz\], which the realisation has exactly:
    /// `gain |H(e^{i 2 pi f / fs})|` from the sections' own coefficients.
    pub fn response(&self, f: f64) -> f64 {
        let half_theta = std::f64::consts::PI * f / self.rate;
        self.gain
            * self
                .sections
                .iter()
                .map(|s| s.gain_squared(half_theta))
                .product::<f64>()
                .sqrt()
    }

    /// The next sample.
    pub fn sample(&mut self) -> f64 {
        let drive = self.sigma * self.rng.sample::<f64, _>(StandardNormal);
        self.gain * self.sections.iter_mut().fold(drive, |x, s| s.step(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` points of `asd(f)`, log-spaced from `f0` to `f1`.
    fn sampled(asd: impl Fn(f64) -> f64, f0: f64, f1: f64, n: usize) -> AsdTable {
        let points: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let f = f0 * (f1 / f0).powf(i as f64 / (n - 1) as f64);
                [f, asd(f)]
            })
            .collect();
        AsdTable::new(&points).unwrap()
    }

    /// The largest |response / table - 1| over 500 log-spaced frequencies
    /// of the table's range.
    fn worst_error(table: &AsdTable, rate: f64) -> f64 {
        let noise = ShapedNoise::new(table, rate, 1).unwrap();
        let f0 = 10f64.powf(table.first().unwrap().0);
        let f1 = 10f64.powf(table.last().unwrap().0);
        (0..500)
            .map(|i| {
                let f = f0 * (f1 / f0).powf(f64::from(i) / 499.0);
                (noise.response(f) / table.asd(f) - 1.0).abs()
            })
            .fold(0.0, f64::max)
    }

    /// A two-point 1/f^0.5 table, and smooth tables of a 1/f^0.5 band,
    /// the LISA-like 1 + (f0/f)^2 (levelling off a decade and a half
    /// lower) and a rising f^1.5 band up to 0.4 fs: the exact response
    /// is within 10% of the table over its range. The two-point table's
    /// ends are kinks, which first-order sections round off: its worst
    /// error is there (measured 9.6%).
    #[test]
    fn response_follows_the_table() {
        let rate = 10.0;
        let cases: [(&str, AsdTable); 4] = [
            (
                "1/f^0.5, two points",
                AsdTable::new(&[[1e-3, 1.0], [1.0, 10f64.powf(-1.5)]]).unwrap(),
            ),
            (
                "1/f^0.5 band",
                sampled(
                    |f| ((f * f + 1.0) / (f * f + 1e-6)).powf(0.25),
                    1e-5,
                    1.0,
                    60,
                ),
            ),
            (
                "LISA-like 1 + (f0/f)^2",
                sampled(
                    |f| 3e-15 * (1.0 + (4e-4 / f).powi(2)) / (1.0 + (1e-5 / f).powi(2)),
                    1e-7,
                    1.0,
                    80,
                ),
            ),
            (
                "f^1.5 band up to 0.4 fs",
                sampled(
                    |f| ((1.0 + (f / 1e-2).powi(2)) / (1.0 + f * f)).powf(0.75),
                    1e-4,
                    4.0,
                    50,
                ),
            ),
        ];
        for (name, table) in cases {
            let worst = worst_error(&table, rate);
            assert!(worst < 0.10, "{name}: worst relative error {worst}");
        }
    }

    /// The filter's sections are those the asymptote needs: none for one
    /// point, and the response is that ASD at every frequency.
    #[test]
    fn one_point_is_white() {
        let table = AsdTable::new(&[[0.3, 2.5]]).unwrap();
        let noise = ShapedNoise::new(&table, 10.0, 4).unwrap();
        assert_eq!(noise.order(), 0);
        assert_eq!(noise.response(1e-4), 2.5);
        assert_eq!(noise.response(4.9), 2.5);
        assert_eq!(table.asd(1e-9), 2.5);
        assert_eq!(table.asd(1e9), 2.5);
    }

    /// White noise of ASD A at fs has variance A^2 fs / 2; with n = 20000
    /// draws the sample variance's relative standard error is sqrt(2/n) = 1%.
    #[test]
    fn white_noise_has_its_variance() {
        let (asd, rate) = (3.0, 8.0);
        let mut noise = ShapedNoise::white(asd, rate, 11).unwrap();
        let n = 20000;
        let variance = (0..n).map(|_| noise.sample().powi(2)).sum::<f64>() / f64::from(n);
        let expected = asd * asd * rate / 2.0;
        assert!(
            (variance / expected - 1.0).abs() < 0.05,
            "{variance} vs {expected}"
        );
    }

    /// Between points the table is a straight line in log-log, flat beyond.
    #[test]
    fn table_interpolates_in_log_log() {
        let table = AsdTable::new(&[[1.0, 1.0], [100.0, 1e-4]]).unwrap();
        // Halfway in log f, halfway in log ASD.
        assert!((table.asd(10.0) / 1e-2 - 1.0).abs() < 1e-12);
        assert_eq!(table.asd(0.01), 1.0);
        assert!((table.asd(1e4) / 1e-4 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn equal_seeds_give_equal_sequences() {
        let table = AsdTable::new(&[[1e-2, 1.0], [1.0, 0.1]]).unwrap();
        let draw = |seed| {
            let mut noise = ShapedNoise::new(&table, 10.0, seed).unwrap();
            (0..100).map(|_| noise.sample()).collect::<Vec<_>>()
        };
        assert_eq!(draw(5), draw(5));
        assert_ne!(draw(5), draw(6));
    }

    #[test]
    fn bad_tables_are_refused_with_the_point_named() {
        let refused = |points: &[[f64; 2]]| AsdTable::new(points).unwrap_err();
        assert_eq!(refused(&[]), ShapingError::Empty);
        let e = refused(&[[1.0, 1.0], [2.0, 1.0], [2.0, 1.0]]);
        assert_eq!(e.point(), Some(2));
        assert!(e.to_string().contains("point 2"), "{e}");
        assert!(e.to_string().contains("increase"), "{e}");
        assert!(matches!(
            refused(&[[1.0, 1.0], [-2.0, 1.0]]),
            ShapingError::Frequency { point: 1, .. }
        ));
        assert!(matches!(
            refused(&[[f64::NAN, 1.0]]),
            ShapingError::Frequency { point: 0, .. }
        ));
        assert!(matches!(
            refused(&[[1.0, 1.0], [2.0, 0.0]]),
            ShapingError::Asd { point: 1, .. }
        ));
        assert!(matches!(
            refused(&[[1.0, f64::INFINITY]]),
            ShapingError::Asd { point: 0, .. }
        ));
        let many: Vec<[f64; 2]> = (0..=MAX_POINTS).map(|i| [1.0 + i as f64, 1.0]).collect();
        assert!(matches!(
            refused(&many),
            ShapingError::TooManyPoints { points } if points == MAX_POINTS + 1
        ));
        let table = AsdTable::new(&[[1.0, 1.0], [5.0, 2.0]]).unwrap();
        let e = ShapedNoise::new(&table, 10.0, 0).unwrap_err();
        assert_eq!(e.point(), Some(1));
        assert!(e.to_string().contains("Nyquist"), "{e}");
        assert!(matches!(
            ShapedNoise::new(&table, f64::NAN, 0),
            Err(ShapingError::Rate(r)) if r.is_nan()
        ));
        // A near-vertical step of 100 decades over 1e-7 of a decade.
        let step = AsdTable::new(&[[1.0, 1.0], [1.0000001, 1e100]]).unwrap();
        assert_eq!(
            ShapedNoise::new(&step, 10.0, 0).unwrap_err(),
            ShapingError::TooManySections
        );
    }
}
