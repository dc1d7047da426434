//! One-sided amplitude spectral densities by Welch's method, with the
//! conventions of `scipy.signal.welch` (periodic Hann window, half-segment
//! overlap, each segment's mean removed, density scaling), so that a
//! spectrum from here and one from SciPy of the same samples agree.

use core::fmt;

use realfft::RealFftPlanner;

/// A one-sided spectrum.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    /// Frequencies `k fs / n` \[Hz\], from 0 to the Nyquist frequency.
    pub frequency: Vec<f64>,
    /// Amplitude spectral density [unit/sqrt(Hz)].
    pub asd: Vec<f64>,
    /// Segments averaged.
    pub segments: usize,
}

/// Why no spectrum was formed.
#[derive(Clone, Debug, PartialEq)]
pub enum SpectrumError {
    /// Fewer samples than one segment, or a segment under 2 samples.
    TooShort {
        /// Samples given.
        samples: usize,
        /// Samples per segment asked for.
        segment: usize,
    },
    /// The sample rate is not positive and finite.
    SampleRate(f64),
    /// A sample is NaN or infinite.
    NonFinite {
        /// The sample's index, from 0.
        index: usize,
    },
    /// The transform refused its buffers (they come from its own plan).
    Fft(String),
}

impl fmt::Display for SpectrumError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SpectrumError::TooShort { samples, segment } => write!(
                f,
                "{samples} samples cannot fill a segment of {segment} (at least 2)"
            ),
            SpectrumError::SampleRate(fs) => {
                write!(f, "sample rate must be positive and finite, got {fs} Hz")
            }
            SpectrumError::NonFinite { index } => {
                write!(f, "sample {index} is not a finite number")
            }
            SpectrumError::Fft(e) => write!(f, "FFT: {e}"),
        }
    }
}

impl std::error::Error for SpectrumError {}

/// Welch's estimate from samples `x` at rate `fs` \[Hz\] in segments of
/// `segment` samples overlapping by half.
pub fn welch(x: &[f64], fs: f64, segment: usize) -> Result<Spectrum, SpectrumError> {
    if !(fs > 0.0 && fs.is_finite()) {
        return Err(SpectrumError::SampleRate(fs));
    }
    if segment < 2 || x.len() < segment {
        return Err(SpectrumError::TooShort {
            samples: x.len(),
            segment,
        });
    }
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(SpectrumError::NonFinite { index });
    }
    #[allow(clippy::cast_precision_loss)]
    let n = segment as f64;
    let window: Vec<f64> = (0..segment)
        .map(|i| {
            #[allow(clippy::cast_precision_loss)]
            let phase = 2.0 * std::f64::consts::PI * i as f64 / n;
            0.5 - 0.5 * phase.cos()
        })
        .collect();
    let window_power: f64 = window.iter().map(|w| w * w).sum();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(segment);
    let mut input = fft.make_input_vec();
    let mut output = fft.make_output_vec();
    let mut power = vec![0.0; output.len()];
    let step = segment / 2;
    let mut segments = 0;
    for start in (0..=x.len() - segment).step_by(step.max(1)) {
        let chunk = &x[start..start + segment];
        #[allow(clippy::cast_precision_loss)]
        let mean = chunk.iter().sum::<f64>() / n;
        for ((v, s), w) in input.iter_mut().zip(chunk).zip(&window) {
            *v = (s - mean) * w;
        }
        fft.process(&mut input, &mut output)
            .map_err(|e| SpectrumError::Fft(e.to_string()))?;
        for (p, c) in power.iter_mut().zip(&output) {
            *p += c.norm_sqr();
        }
        segments += 1;
    }
    let last = power.len() - 1;
    #[allow(clippy::cast_precision_loss)]
    let scale = 1.0 / (fs * window_power * segments as f64);
    let asd = power
        .iter()
        .enumerate()
        .map(|(k, p)| {
            // One-sided: every bin but DC and (even n) Nyquist holds both signs.
            let fold = if k == 0 || (k == last && segment.is_multiple_of(2)) {
                1.0
            } else {
                2.0
            };
            (fold * p * scale).sqrt()
        })
        .collect();
    #[allow(clippy::cast_precision_loss)]
    let frequency = (0..power.len()).map(|k| k as f64 * fs / n).collect();
    Ok(Spectrum {
        frequency,
        asd,
        segments,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Parseval for white noise: a sequence of variance s^2 at rate fs has
    /// the flat one-sided density `2 s^2 / fs`.
    #[test]
    fn white_noise_is_flat_at_its_level() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (fs, sigma) = (10.0, 2.0);
        let x: Vec<f64> = (0..1 << 16)
            .map(|_| sigma * rng.sample::<f64, _>(rand_distr::StandardNormal))
            .collect();
        let s = welch(&x, fs, 1024).unwrap();
        let level = (2.0 * sigma * sigma / fs).sqrt();
        let mean_psd: f64 =
            s.asd[1..s.asd.len() - 1].iter().map(|a| a * a).sum::<f64>() / (s.asd.len() - 2) as f64;
        // 127 segments x 511 bins: the mean is within 1% (about 10 sigma).
        assert!(
            (mean_psd.sqrt() / level - 1.0).abs() < 0.01,
            "{mean_psd} {level}"
        );
    }

    /// Shaped noise (LISA-like, steep below 0.4 mHz) against its filter's
    /// exact response: with M averaged half-overlapping Hann segments a
    /// Welch bin's relative standard error is sqrt((1 + 1/18) / M) (about
    /// 1/sqrt(M)); each bin is held to 5 of those, and the mean over the B
    /// bins to 5 of its own (adjacent bins correlate by 4/9 and 1/36, so
    /// the mean's error is sqrt(1.94 / B) of a bin's). The lowest 16 bins,
    /// where the window's leakage of the steep part biases Welch, are left
    /// out.
    #[test]
    fn shaped_noise_has_its_response() {
        use dfacs_core::shaped_noise::{AsdTable, ShapedNoise};
        let points: Vec<[f64; 2]> = (0..60)
            .map(|i| {
                let f = 1e-6 * 10f64.powf(f64::from(i) / 59.0 * 5.5);
                [
                    f,
                    3e-15 * (1.0 + (4e-4 / f).powi(2)) / (1.0 + (1e-5 / f).powi(2)),
                ]
            })
            .collect();
        let (fs, segment) = (1.0, 4096);
        let mut noise = ShapedNoise::new(&AsdTable::new(&points).unwrap(), fs, 9).unwrap();
        // A warm-up of eight time constants of the lowest corner.
        (0..1 << 17).for_each(|_| {
            noise.sample();
        });
        let x: Vec<f64> = (0..1 << 20).map(|_| noise.sample()).collect();
        let s = welch(&x, fs, segment).unwrap();
        let bin_error = ((1.0 + 1.0 / 18.0) / s.segments as f64).sqrt();
        let ratios: Vec<f64> = s.frequency[16..s.frequency.len() - 2]
            .iter()
            .zip(&s.asd[16..])
            .map(|(f, a)| (a / noise.response(*f)).powi(2))
            .collect();
        for (k, r) in ratios.iter().enumerate() {
            assert!((r - 1.0).abs() < 5.0 * bin_error, "bin {}: {r}", k + 16);
        }
        let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
        let mean_error = bin_error * (1.94 / ratios.len() as f64).sqrt();
        assert!(
            (mean - 1.0).abs() < 5.0 * mean_error,
            "mean {mean}, error {mean_error}"
        );
    }

    #[test]
    fn bad_input_is_refused() {
        assert!(matches!(
            welch(&[1.0; 10], 1.0, 16),
            Err(SpectrumError::TooShort { .. })
        ));
        assert!(matches!(
            welch(&[1.0; 10], 0.0, 4),
            Err(SpectrumError::SampleRate(_))
        ));
        let mut x = [0.0; 8];
        x[5] = f64::NAN;
        assert_eq!(
            welch(&x, 1.0, 4),
            Err(SpectrumError::NonFinite { index: 5 })
        );
    }
}
