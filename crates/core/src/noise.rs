//! Seeded random inputs for noise studies: white noise of a given one-sided
//! amplitude spectral density on chosen entries of u (actuator noise, e.g.
//! thrust) and w (external forces, e.g. test-mass force noise), drawn once
//! per control sample and held over it.
//!
//! A sequence held over T with standard deviation sigma has the one-sided
//! density `2 sigma^2 T` below `1/(2T)` (times the hold's `sinc^2`, within
//! 1% below a tenth of the sample rate), so `sigma = ASD / sqrt(2 T)`.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::simulate::SampledNoise;
use dfacs_physics::state::{NU, NW};

/// White noise held over each sample of period `T`.
pub struct HeldWhiteNoise {
    rng: ChaCha8Rng,
    sigma_u: [f64; NU],
    sigma_w: [f64; NW],
}

impl HeldWhiteNoise {
    /// Noise of one-sided ASD `asd_u` (units of u per sqrt(Hz)) and `asd_w`
    /// per entry, held over `period` \[s\]; the same seed gives the same
    /// sequence on every machine (ChaCha8).
    pub fn new(seed: u64, period: f64, asd_u: &[f64; NU], asd_w: &[f64; NW]) -> Self {
        let scale = 1.0 / (2.0 * period).sqrt();
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            sigma_u: asd_u.map(|s| s * scale),
            sigma_w: asd_w.map(|s| s * scale),
        }
    }
}

impl SampledNoise for HeldWhiteNoise {
    fn draw(&mut self) -> ([f64; NU], [f64; NW]) {
        let mut u = [0.0; NU];
        let mut w = [0.0; NW];
        for (v, s) in u.iter_mut().zip(self.sigma_u) {
            *v = s * self.rng.sample::<f64, _>(StandardNormal);
        }
        for (v, s) in w.iter_mut().zip(self.sigma_w) {
            *v = s * self.rng.sample::<f64, _>(StandardNormal);
        }
        (u, w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dfacs_physics::layout::index;

    /// Sample variance against sigma^2 = ASD^2 / (2T): with n = 20000 draws
    /// its relative standard error is sqrt(2/n) = 1%, so 5% is five sigma.
    #[test]
    fn held_noise_has_the_asked_variance() {
        let (period, asd) = (0.1, 3.0);
        // Noise on one entry (M_T.2) only.
        let noisy = index::u::M_T + 1;
        let mut asd_u = [0.0; NU];
        asd_u[noisy] = asd;
        let mut noise = HeldWhiteNoise::new(7, period, &asd_u, &[0.0; NW]);
        let n = 20000;
        let mut sum_sq = 0.0;
        for _ in 0..n {
            let (u, w) = noise.draw();
            assert!(w.iter().all(|v| *v == 0.0));
            assert!((0..NU).all(|i| i == noisy || u[i] == 0.0));
            sum_sq += u[noisy] * u[noisy];
        }
        let variance = sum_sq / f64::from(n);
        let expected = asd * asd / (2.0 * period);
        assert!(
            (variance / expected - 1.0).abs() < 0.05,
            "{variance} vs {expected}"
        );
    }
}
