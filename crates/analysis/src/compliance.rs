//! Whether a spectrum meets a shaped noise requirement, allowing for the
//! estimate's own scatter: a noise exactly at the requirement passes with
//! probability at least `1 - alpha`.
//!
//! The rule, per axis, over the log bins ([`binning`]) whose centres lie in
//! the band: a bin of `nu` degrees of freedom violates when
//! `PSD_est / PSD_req > chi2_inv(1 - alpha / n, nu) / nu`, `n` the band's
//! bins (Bonferroni: each bin falsely fails with probability `alpha / n`,
//! so a run at the requirement fails with probability at most `alpha`
//! whatever the bins' correlation). The run passes when no bin violates.

pub mod binning;
mod error;

use dfacs_core::shaped_noise::AsdTable;
use statrs::distribution::{ChiSquared, ContinuousCDF};

pub use binning::{LogBin, LogSpectrum, log_bin};
pub use error::ComplianceError;

/// A requirement's ASD against frequency [unit/sqrt(Hz)].
#[derive(Clone, Debug, PartialEq)]
pub enum Curve {
    /// A table, linear in log-log between points, flat beyond.
    Table(AsdTable),
    /// `level sqrt(1 + (f_low/f)^2) sqrt(1 + (f/f_high)^4)`, the LISA and
    /// Taiji test-mass acceleration-noise form; `f_low = 0` or
    /// `f_high = inf` drop a factor.
    Shaped {
        /// The floor's ASD [unit/sqrt(Hz)].
        level: f64,
        /// The corner below which the curve rises as `1/f` \[Hz\].
        f_low: f64,
        /// The corner above which the curve rises as `f^2` \[Hz\].
        f_high: f64,
    },
}

impl Curve {
    /// A table curve of `[frequency, asd]` points; a bad point is named as
    /// `curve.table[i]`.
    pub fn table(points: &[[f64; 2]]) -> Result<Self, ComplianceError> {
        AsdTable::new(points).map(Curve::Table).map_err(|e| {
            let field = e
                .point()
                .map_or_else(|| "curve.table".to_owned(), |i| format!("curve.table[{i}]"));
            ComplianceError::field(&field, &e.to_string())
        })
    }

    /// The requirement's ASD at `f` \[Hz\].
    pub fn asd(&self, f: f64) -> f64 {
        match self {
            Curve::Table(table) => table.asd(f),
            Curve::Shaped {
                level,
                f_low,
                f_high,
            } => level * (1.0 + (f_low / f).powi(2)).sqrt() * (1.0 + (f / f_high).powi(4)).sqrt(),
        }
    }

    fn validate(&self) -> Result<(), ComplianceError> {
        let Curve::Shaped {
            level,
            f_low,
            f_high,
        } = *self
        else {
            // A table was validated when it was built.
            return Ok(());
        };
        if !(level > 0.0 && level.is_finite()) {
            return Err(ComplianceError::field(
                "curve.level",
                &format!("must be positive and finite, got {level}"),
            ));
        }
        if !(f_low >= 0.0 && f_low.is_finite()) {
            return Err(ComplianceError::field(
                "curve.f_low",
                &format!("must be zero or positive and finite, got {f_low}"),
            ));
        }
        if f_high.is_nan() || f_high <= 0.0 {
            return Err(ComplianceError::field(
                "curve.f_high",
                &format!("must be positive (or infinite), got {f_high}"),
            ));
        }
        Ok(())
    }
}

/// A noise requirement: its curve over a band \[Hz\].
#[derive(Clone, Debug, PartialEq)]
pub struct Requirement {
    /// The largest ASD allowed against frequency.
    pub curve: Curve,
    /// The band judged, (low, high) \[Hz\].
    pub band: (f64, f64),
}

impl Requirement {
    /// The LISA/Taiji test-mass acceleration noise: 3e-15 m/s^2/sqrt(Hz)
    /// rising below 0.4 mHz and above 8 mHz, over 0.1-30 mHz.
    pub fn tm_acceleration() -> Self {
        Self {
            curve: Curve::Shaped {
                level: 3e-15,
                f_low: 4e-4,
                f_high: 8e-3,
            },
            band: (1e-4, 3e-2),
        }
    }

    /// The fields' rules: a curve as above, `0 < band.0 < band.1 < inf`.
    pub fn validate(&self) -> Result<(), ComplianceError> {
        let (low, high) = self.band;
        if !(low > 0.0 && low < high && high.is_finite()) {
            return Err(ComplianceError::field(
                "band",
                &format!("needs 0 < low < high, finite, got ({low}, {high}) Hz"),
            ));
        }
        self.curve.validate()
    }
}

/// One bin against the requirement.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BinVerdict {
    /// The bin's centre \[Hz\].
    pub frequency: f64,
    /// The bin's estimated ASD [unit/sqrt(Hz)].
    pub asd: f64,
    /// The requirement's ASD at the centre [unit/sqrt(Hz)].
    pub requirement: f64,
    /// `asd / requirement`.
    pub ratio: f64,
    /// Equivalent degrees of freedom `nu` of the bin's estimate.
    pub dof: f64,
    /// The ASD ratio above which the bin violates:
    /// `sqrt(chi2_inv(1 - alpha / n, nu) / nu)`.
    pub threshold_ratio: f64,
    /// Whether `ratio` exceeds `threshold_ratio`.
    pub violates: bool,
}

/// An axis against the requirement.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct AxisVerdict {
    /// The bins whose centres lie in the band, by frequency.
    pub bins: Vec<BinVerdict>,
    /// The largest `asd / requirement` over those bins.
    pub worst_ratio: f64,
    /// The centre of the bin with that ratio \[Hz\].
    pub worst_at_hz: f64,
    /// No bin violates.
    pub pass: bool,
    /// The chance that a run whose true spectrum is this estimate passes:
    /// the product over bins of `P(chi2(nu)/nu * ratio^2 <= threshold_ratio^2)`.
    pub pass_probability: f64,
}

/// `spectrum` against `requirement` at family-wise false-fail level
/// `alpha` (0.05 is usual).
pub fn assess(
    spectrum: &LogSpectrum,
    requirement: &Requirement,
    alpha: f64,
) -> Result<AxisVerdict, ComplianceError> {
    requirement.validate()?;
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(ComplianceError::field(
            "alpha",
            &format!("must lie in (0, 1), got {alpha}"),
        ));
    }
    let (low, high) = requirement.band;
    let in_band: Vec<(usize, &LogBin)> = spectrum
        .bins
        .iter()
        .enumerate()
        .filter(|(_, b)| (low..=high).contains(&b.frequency))
        .collect();
    if in_band.is_empty() {
        return Err(ComplianceError::NoBinInBand {
            band: (low, high),
            resolved: spectrum.resolved(),
        });
    }
    #[allow(clippy::cast_precision_loss)]
    let level = 1.0 - alpha / in_band.len() as f64;
    let mut bins = Vec::with_capacity(in_band.len());
    let mut pass_probability = 1.0;
    for (index, bin) in in_band {
        let bad = |rule: &str| ComplianceError::field(&format!("spectrum.bins[{index}]"), rule);
        if !(bin.asd >= 0.0 && bin.asd.is_finite()) {
            return Err(bad("asd must be zero or positive and finite"));
        }
        let chi2 = ChiSquared::new(bin.dof).map_err(|_| bad("dof must be positive and finite"))?;
        let requirement = requirement.curve.asd(bin.frequency);
        let ratio = bin.asd / requirement;
        let threshold = chi2.inverse_cdf(level) / bin.dof;
        let threshold_ratio = threshold.sqrt();
        pass_probability *= if ratio > 0.0 {
            chi2.cdf(bin.dof * threshold / (ratio * ratio))
        } else {
            1.0
        };
        bins.push(BinVerdict {
            frequency: bin.frequency,
            asd: bin.asd,
            requirement,
            ratio,
            dof: bin.dof,
            threshold_ratio,
            violates: ratio > threshold_ratio,
        });
    }
    let (worst_ratio, worst_at_hz) =
        bins.iter()
            .map(|b| (b.ratio, b.frequency))
            .fold(
                (f64::NEG_INFINITY, f64::NAN),
                |w, b| if b.0 > w.0 { b } else { w },
            );
    Ok(AxisVerdict {
        pass: !bins.iter().any(|b| b.violates),
        bins,
        worst_ratio,
        worst_at_hz,
        pass_probability,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::welch;
    use rand::{Rng, SeedableRng};

    const ALPHA: f64 = 0.05;

    /// White noise of one-sided ASD `asd` at 1 Hz, 16 segments of 1024,
    /// binned 10 per decade: 22 bins in the band (3e-3, 0.45) Hz.
    fn white_run(asd: f64, seed: u64) -> LogSpectrum {
        let sigma = asd * (0.5f64).sqrt();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let x: Vec<f64> = (0..1024 + 15 * 512)
            .map(|_| sigma * rng.sample::<f64, _>(rand_distr::StandardNormal))
            .collect();
        log_bin(&welch(&x, 1.0, 1024).unwrap(), 10).unwrap()
    }

    fn flat(level: f64) -> Requirement {
        Requirement {
            curve: Curve::table(&[[1e-3, level]]).unwrap(),
            band: (3e-3, 0.45),
        }
    }

    /// The same bins with the ASD `ratio` times the requirement exactly.
    fn at(ratio: f64, template: &LogSpectrum, requirement: &Requirement) -> LogSpectrum {
        LogSpectrum {
            bins: template
                .bins
                .iter()
                .map(|b| LogBin {
                    asd: ratio * requirement.curve.asd(b.frequency),
                    ..b.clone()
                })
                .collect(),
        }
    }

    /// 200 runs of white noise exactly at a flat requirement fail in at
    /// most alpha of them: fails <= alpha R + 3 sqrt(alpha R) (the binomial
    /// mean plus three of its standard deviations, at most). Their pass
    /// rate agrees with the pass probability of a spectrum exactly at the
    /// requirement, (1 - alpha/n)^n >= 1 - alpha, within three binomial
    /// standard deviations. At twice the requirement the pass probability
    /// is vanishing and no run passes.
    #[test]
    fn noise_at_the_requirement_passes_and_twice_it_fails() {
        let (level, runs) = (3e-15, 200);
        let requirement = flat(level);
        let (mut fails, mut fails_double) = (0, 0);
        for seed in 0..runs {
            let verdict = assess(&white_run(level, seed), &requirement, ALPHA).unwrap();
            assert!(verdict.bins.len() >= 20, "{} bins", verdict.bins.len());
            fails += usize::from(!verdict.pass);
            let doubled = assess(&white_run(2.0 * level, seed + 1000), &requirement, ALPHA);
            fails_double += usize::from(!doubled.unwrap().pass);
        }
        let r = f64::from(u32::try_from(runs).unwrap());
        let bound = ALPHA * r + 3.0 * (ALPHA * r).sqrt();
        assert!((fails as f64) <= bound, "{fails} of {runs} failed");

        let template = white_run(level, 0);
        let exact = assess(&at(1.0, &template, &requirement), &requirement, ALPHA).unwrap();
        let n = exact.bins.len() as f64;
        let p = exact.pass_probability;
        assert!((p - (1.0 - ALPHA / n).powf(n)).abs() < 1e-9, "{p}");
        assert!(p >= 1.0 - ALPHA, "{p}");
        let rate = 1.0 - fails as f64 / r;
        assert!(
            (rate - p).abs() <= 3.0 * (p * (1.0 - p) / r).sqrt(),
            "pass rate {rate} vs {p}"
        );

        let p2 = assess(&at(2.0, &template, &requirement), &requirement, ALPHA)
            .unwrap()
            .pass_probability;
        let passes = runs as f64 - fails_double as f64;
        assert!(
            passes <= r * p2 + 3.0 * (r * p2).sqrt(),
            "{passes} passed, p {p2}"
        );
    }

    /// The verdict's figures: the worst bin and the threshold it is held to.
    #[test]
    fn the_worst_bin_is_reported() {
        let requirement = flat(1.0);
        let mut spectrum = at(1.0, &white_run(1.0, 3), &requirement);
        let hot = spectrum.bins.len() / 2;
        spectrum.bins[hot].asd = 3.0;
        let verdict = assess(&spectrum, &requirement, ALPHA).unwrap();
        assert_eq!(verdict.worst_ratio, 3.0);
        assert_eq!(verdict.worst_at_hz, spectrum.bins[hot].frequency);
        assert!(!verdict.pass);
        assert_eq!(verdict.bins.iter().filter(|b| b.violates).count(), 1);
        // A threshold is above 1 (scatter allowed) and below the 3x.
        assert!(verdict.bins.iter().all(|b| b.threshold_ratio > 1.0));
        assert!(verdict.bins[hot].threshold_ratio < 3.0);
    }

    /// The shaped curve is sqrt(2) up at each corner
    /// (f_low; f_high, where (f/f_high)^4 = 1), and rises as 1/f and f^2
    /// far outside; the table curve interpolates in log-log.
    #[test]
    fn curves_follow_their_forms() {
        let r = Requirement::tm_acceleration();
        r.validate().unwrap();
        let Curve::Shaped {
            level,
            f_low,
            f_high,
        } = r.curve
        else {
            unreachable!()
        };
        let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-3;
        assert!(close(
            r.curve.asd(f_low),
            level * 2f64.sqrt() * (1.0 + (f_low / f_high).powi(4)).sqrt()
        ));
        assert!(close(
            r.curve.asd(f_high),
            level * 2f64.sqrt() * (1.0 + (f_low / f_high).powi(2)).sqrt()
        ));
        assert!(close(r.curve.asd(1e-7) / r.curve.asd(1e-8), 0.1));
        assert!(close(r.curve.asd(10.0) / r.curve.asd(1.0), 100.0));
        let table = Curve::table(&[[1e-3, 1e-14], [1e-1, 1e-16]]).unwrap();
        assert!(close(table.asd(1e-2), 1e-15));
        assert!(close(table.asd(1e-5), 1e-14));
    }

    #[test]
    fn bad_requirements_are_refused_with_the_field_named() {
        let spectrum = white_run(1.0, 0);
        let refused = |requirement: Requirement, alpha: f64| {
            assess(&spectrum, &requirement, alpha)
                .unwrap_err()
                .to_string()
        };
        let good = Requirement::tm_acceleration();
        assert!(
            refused(
                Requirement {
                    band: (3e-2, 1e-4),
                    ..good.clone()
                },
                ALPHA
            )
            .starts_with("band:")
        );
        assert!(
            refused(
                Requirement {
                    band: (0.0, 1.0),
                    ..good.clone()
                },
                ALPHA
            )
            .starts_with("band:")
        );
        let shaped = |level, f_low, f_high| Requirement {
            curve: Curve::Shaped {
                level,
                f_low,
                f_high,
            },
            ..good.clone()
        };
        assert!(refused(shaped(-1.0, 1e-4, 1e-2), ALPHA).starts_with("curve.level:"));
        assert!(refused(shaped(1.0, f64::NAN, 1e-2), ALPHA).starts_with("curve.f_low:"));
        assert!(refused(shaped(1.0, 1e-4, 0.0), ALPHA).starts_with("curve.f_high:"));
        assert!(refused(good.clone(), 1.0).starts_with("alpha:"));
        let e = Curve::table(&[[1.0, 1.0], [2.0, 1.0], [3.0, 1.0], [3.0, 1.0]]).unwrap_err();
        assert!(e.to_string().starts_with("curve.table[3]:"), "{e}");
        let out = Requirement {
            band: (100.0, 200.0),
            ..good
        };
        assert!(matches!(
            assess(&spectrum, &out, ALPHA),
            Err(ComplianceError::NoBinInBand { .. })
        ));
    }
}
