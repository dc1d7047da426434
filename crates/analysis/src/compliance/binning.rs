//! Welch's spectrum averaged into log-spaced bins, each with the
//! equivalent degrees of freedom of its estimate.
//!
//! A log bin averages the PSD of `K` adjacent Welch bins over `M` Hann
//! segments overlapping by half. For Gaussian noise locally white over a
//! few bins, the segment-`m` DFT coefficients at bins `k`, `k'` correlate
//! by `c(m' - m, k' - k)` (window products over `sum w^2`), and the
//! periodogram values by `|c|^2`:
//!
//! - same segment: `c(0, 0) = 1`, `c(0, ±1) = -2/3`, `c(0, ±2) = 1/6`,
//!   zero beyond (the DFT of the Hann window squared);
//! - neighbouring segments (the window's two halves overlap):
//!   `c(1, 0) = 1/6`, `c(1, ±2) = -1/12`, zero at other even lags, and at
//!   odd `j`: `c(1, j) = i (2 cot(pi j/N) - cot(pi (j-2)/N) - cot(pi (j+2)/N)) / (6 N)`
//!   (about `4 / (3 pi |j (j^2 - 4)|)` in size: 0.14 at `j = ±1`);
//! - segments two or more apart do not overlap.
//!
//! The mean of the `M K` values has variance `S^2 / (M K)^2` times
//! `sum |c|^2` over all pairs, so matching a scaled chi-square(nu) by its
//! first two moments (`nu = 2 E^2 / Var`):
//!
//! `nu = 2 (M K)^2 / (M A0 + 2 (M - 1) A1)`,
//! `A_l = sum_{j=-(K-1)}^{K-1} (K - |j|) |c(l, j)|^2`.
//!
//! For `K = 1` it is Percival and Walden's `2 M / (1 + 2 (1 - 1/M) / 36)`.
//! Welch bins 0, 1 and the top two are left out: DC and Nyquist are not
//! chi-square(2), their neighbours' coefficients are not circular, and the
//! segments' mean removal takes a sixth of bin 1's power.

use core::f64::consts::PI;

use crate::spectrum::Spectrum;

use super::error::ComplianceError;

/// One log-spaced bin.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LogBin {
    /// Geometric mean of the member Welch frequencies \[Hz\].
    pub frequency: f64,
    /// The bin's lower edge, `10^(i/n)` \[Hz\].
    pub low: f64,
    /// The bin's upper edge, `10^((i+1)/n)` \[Hz\].
    pub high: f64,
    /// The square root of the members' mean PSD [unit/sqrt(Hz)].
    pub asd: f64,
    /// Welch bins averaged.
    pub bins: usize,
    /// Equivalent degrees of freedom of the PSD estimate.
    pub dof: f64,
}

/// A spectrum in log-spaced bins, those without a Welch bin left out.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LogSpectrum {
    /// The bins, by frequency.
    pub bins: Vec<LogBin>,
}

impl LogSpectrum {
    /// The centres of the lowest and the highest bin \[Hz\]: the band a
    /// requirement can be judged over (`None`: no bin).
    pub fn resolved(&self) -> Option<(f64, f64)> {
        Some((self.bins.first()?.frequency, self.bins.last()?.frequency))
    }
}

/// `spectrum` (from [`crate::spectrum::welch`], of an even segment) in
/// `per_decade` bins per decade.
pub fn log_bin(spectrum: &Spectrum, per_decade: usize) -> Result<LogSpectrum, ComplianceError> {
    let field = |field: &str, rule: &str| ComplianceError::field(field, rule);
    if per_decade == 0 {
        return Err(field("per_decade", "must be at least 1"));
    }
    let len = spectrum.frequency.len();
    if spectrum.asd.len() != len || len < 5 {
        return Err(field(
            "spectrum",
            "needs as many ASDs as frequencies, and at least 5 of each",
        ));
    }
    if spectrum.segments == 0 {
        return Err(field("spectrum.segments", "must be at least 1"));
    }
    #[allow(clippy::cast_precision_loss)]
    let (segment, segments, n) = (
        (2 * (len - 1)) as f64,
        spectrum.segments as f64,
        per_decade as f64,
    );
    let mut bins = Vec::new();
    let mut group: Vec<(f64, f64)> = Vec::new();
    let mut current = None;
    let members = spectrum
        .frequency
        .iter()
        .zip(&spectrum.asd)
        .take(len - 2)
        .skip(2);
    for (index, (&f, &a)) in members.enumerate() {
        if !(f > 0.0 && f.is_finite() && a.is_finite()) {
            return Err(field(
                &format!("spectrum[{}]", index + 2),
                "needs a positive finite frequency and a finite ASD",
            ));
        }
        let bin = (n * f.log10()).floor();
        if current.is_some_and(|c| c != bin) {
            bins.extend(summarise(&group, current, n, segments, segment));
            group.clear();
        }
        current = Some(bin);
        group.push((f, a * a));
    }
    bins.extend(summarise(&group, current, n, segments, segment));
    Ok(LogSpectrum { bins })
}

/// The log bin `index` of its members' (frequency, PSD).
fn summarise(
    members: &[(f64, f64)],
    index: Option<f64>,
    per_decade: f64,
    segments: f64,
    segment: f64,
) -> Option<LogBin> {
    let index = index?;
    if members.is_empty() {
        return None;
    }
    #[allow(clippy::cast_precision_loss)]
    let k = members.len() as f64;
    Some(LogBin {
        frequency: (members.iter().map(|m| m.0.ln()).sum::<f64>() / k).exp(),
        low: 10f64.powf(index / per_decade),
        high: 10f64.powf((index + 1.0) / per_decade),
        asd: (members.iter().map(|m| m.1).sum::<f64>() / k).sqrt(),
        bins: members.len(),
        dof: dof(members.len(), segments, segment),
    })
}

/// The equivalent degrees of freedom of `bins` adjacent Welch bins of
/// `segments` half-overlapping Hann segments of `segment` samples.
pub fn dof(bins: usize, segments: f64, segment: f64) -> f64 {
    #[allow(clippy::cast_precision_loss)]
    let k = bins as f64;
    let weight = |j: usize| {
        #[allow(clippy::cast_precision_loss)]
        let j = j as f64;
        if j == 0.0 { k } else { 2.0 * (k - j) }
    };
    let mut same = 0.0;
    let mut next = 0.0;
    for j in 0..bins {
        let c0 = match j {
            0 => 1.0,
            1 => 4.0 / 9.0,
            2 => 1.0 / 36.0,
            _ => 0.0,
        };
        same += weight(j) * c0;
        next += weight(j) * overlap_correlation(j, segment).powi(2);
    }
    2.0 * (segments * k).powi(2) / (segments * same + 2.0 * (segments - 1.0) * next)
}

/// `|c(1, j)|`, the correlation of DFT coefficients `j` bins apart in
/// neighbouring half-overlapping Hann segments of `n` samples.
fn overlap_correlation(j: usize, n: f64) -> f64 {
    #[allow(clippy::cast_precision_loss)]
    let x = j as f64;
    let cot = |v: f64| 1.0 / (PI * v / n).tan();
    match j {
        0 => 1.0 / 6.0,
        2 => 1.0 / 12.0,
        _ if j.is_multiple_of(2) => 0.0,
        _ => ((2.0 * cot(x) - cot(x - 2.0) - cot(x + 2.0)) / (6.0 * n)).abs(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::welch;
    use rand::{Rng, SeedableRng};

    /// Many realisations of white noise of known density: in each log bin
    /// the sample mean of estimate / truth is 1 and its sample variance is
    /// 2 / nu. With R realisations the variance's relative standard error
    /// is sqrt(2 / (R - 1) + 12 / (nu R)) (chi-square's excess kurtosis is
    /// 12 / nu); each bin is held to 4 of those. The uncorrected 2 M K
    /// (independent bins and segments) must fail the same test somewhere.
    #[test]
    fn dof_matches_the_scatter_of_white_noise() {
        let (fs, sigma, segment, samples, runs) = (1.0, 1.5, 128, 1024, 4000);
        let truth = 2.0 * sigma * sigma / fs;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let mut ratios: Vec<Vec<f64>> = Vec::new();
        let mut shape: Vec<(usize, f64)> = Vec::new();
        for _ in 0..runs {
            let x: Vec<f64> = (0..samples)
                .map(|_| sigma * rng.sample::<f64, _>(rand_distr::StandardNormal))
                .collect();
            let binned = log_bin(&welch(&x, fs, segment).unwrap(), 10).unwrap();
            ratios.resize(binned.bins.len(), Vec::new());
            shape = binned.bins.iter().map(|b| (b.bins, b.dof)).collect();
            for (r, b) in ratios.iter_mut().zip(&binned.bins) {
                r.push(b.asd * b.asd / truth);
            }
        }
        let r = f64::from(runs);
        let mut naive_rejected = false;
        assert!(shape.len() >= 10, "{} bins", shape.len());
        for (values, (k, nu)) in ratios.iter().zip(&shape) {
            let mean = values.iter().sum::<f64>() / r;
            let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (r - 1.0);
            let se = (2.0 / (r - 1.0) + 12.0 / (nu * r)).sqrt();
            assert!(
                (var / (2.0 / nu) - 1.0).abs() < 4.0 * se,
                "K = {k}: variance {var}, 2/nu = {}, se {se}",
                2.0 / nu
            );
            assert!(
                (mean - 1.0).abs() < 4.0 * (2.0 / nu / r).sqrt(),
                "K = {k}: mean {mean}"
            );
            let naive = 2.0 * 15.0 * *k as f64;
            naive_rejected |= (var / (2.0 / naive) - 1.0).abs() > 4.0 * se;
        }
        assert!(naive_rejected);
    }

    /// The odd-lag closed form against the window's own sum.
    #[test]
    fn overlap_correlation_is_the_windows_sum() {
        let n = 64;
        let w = |i: usize| (PI * i as f64 / n as f64).sin().powi(2);
        let power: f64 = (0..n).map(|i| w(i).powi(2)).sum();
        for j in 0..8 {
            let (mut re, mut im) = (0.0, 0.0);
            for i in 0..n / 2 {
                let phase = -2.0 * PI * (j * i) as f64 / n as f64;
                re += w(i) * w(i + n / 2) * phase.cos();
                im += w(i) * w(i + n / 2) * phase.sin();
            }
            let direct = (re * re + im * im).sqrt() / power;
            let formula = overlap_correlation(j, n as f64);
            assert!(
                (direct - formula).abs() < 1e-12,
                "j = {j}: {direct} vs {formula}"
            );
        }
    }

    #[test]
    fn bad_input_is_refused_with_the_field_named() {
        let s = Spectrum {
            frequency: vec![0.0, 1.0, 2.0, 3.0, 4.0],
            asd: vec![1.0; 5],
            segments: 3,
        };
        assert!(
            log_bin(&s, 0)
                .unwrap_err()
                .to_string()
                .contains("per_decade")
        );
        let short = Spectrum {
            asd: vec![1.0; 4],
            ..s.clone()
        };
        assert!(
            log_bin(&short, 10)
                .unwrap_err()
                .to_string()
                .contains("spectrum")
        );
        let mut nan = s.clone();
        nan.asd[2] = f64::NAN;
        assert!(
            log_bin(&nan, 10)
                .unwrap_err()
                .to_string()
                .contains("spectrum[2]")
        );
    }
}
