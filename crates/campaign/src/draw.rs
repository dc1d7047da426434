//! A run's dispersed values, from (campaign seed, run index, target)
//! alone: each target draws from its own ChaCha8 stream keyed by SHA-256
//! of the three, so adding, removing or reordering a dispersion leaves
//! the others' draws as they were, and any run can be redone alone.

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde_json::Value;
use sha2::{Digest, Sha256};

use dfacs_core::params::Rule;

use crate::distribution::{Distribution, SEED_BITS, lognormal_value, normal_value, uniform_value};
use crate::spec::{Campaign, Dispersion};

/// Most draws a truncated normal may take before it is refused (a
/// truncation that keeps less than about 1e-3 of the distribution).
pub const MAX_REDRAWS: usize = 10_000;

/// A dispersion's value in one run: one number per entry.
pub type Drawn = Vec<f64>;

/// The stream of `target` in run `index` of a campaign seeded `seed`.
fn stream(seed: u64, index: u64, target: &str) -> ChaCha8Rng {
    let mut key = Sha256::new();
    key.update(b"dfacs campaign dispersion v1\0");
    key.update(seed.to_le_bytes());
    key.update(index.to_le_bytes());
    key.update(target.as_bytes());
    ChaCha8Rng::from_seed(key.finalize().into())
}

fn normal(rng: &mut impl Rng) -> f64 {
    rng.sample(StandardNormal)
}

impl Dispersion {
    /// This dispersion's value in run `index`.
    pub fn draw(&self, seed: u64, index: u64) -> Result<Drawn, String> {
        let mut rng = stream(seed, index, &self.target);
        let drawn = match (&self.distribution, self.rule) {
            // A list's entries are checked when the campaign is read.
            (Distribution::Normal { .. }, Rule::Inertia) => self.draw_inertia(&mut rng, index)?,
            _ => self.draw_from(&mut rng, index)?,
        };
        // What the reader's bound on the reach let through cannot be
        // written into a run's scenario or its file.
        if drawn.iter().any(|v| !v.is_finite()) {
            return Err(format!("{}: a draw is not finite", self.target));
        }
        Ok(drawn)
    }

    /// An inertia's normal draws, conditioned on a positive-definite matrix.
    fn draw_inertia(&self, rng: &mut ChaCha8Rng, index: u64) -> Result<Drawn, String> {
        for _ in 0..MAX_REDRAWS {
            let v = self.draw_from(rng, index)?;
            if positive_definite(&v) {
                return Ok(v);
            }
        }
        Err(format!(
            "{}: no positive-definite inertia in {MAX_REDRAWS} draws",
            self.target
        ))
    }

    fn draw_from(&self, rng: &mut ChaCha8Rng, index: u64) -> Result<Drawn, String> {
        let rng = &mut *rng;
        match &self.distribution {
            // A matrix's normal draws are symmetric: the upper triangle
            // drawn, the lower its mirror.
            Distribution::Normal { mean, sigma, .. } if mean.len() == 9 => {
                let mut v = mean.clone();
                for i in 0..3 {
                    for j in i..3 {
                        let upper = normal_value(
                            v.get(3 * i + j).copied().unwrap_or(0.0),
                            sigma.get(3 * i + j).copied().unwrap_or(0.0),
                            normal(rng),
                        );
                        for k in [3 * i + j, 3 * j + i] {
                            if let Some(x) = v.get_mut(k) {
                                *x = upper;
                            }
                        }
                    }
                }
                Ok(v)
            }
            Distribution::Normal {
                mean,
                sigma,
                truncate,
            } => mean
                .iter()
                .zip(sigma)
                .map(|(m, s)| {
                    for _ in 0..MAX_REDRAWS {
                        let v = normal_value(*m, *s, normal(rng));
                        match truncate {
                            Some([low, high]) if !(*low < v && v < *high) => {}
                            _ => return Ok(v),
                        }
                    }
                    Err(format!(
                        "{}: no value inside `truncate` in {MAX_REDRAWS} draws",
                        self.target
                    ))
                })
                .collect(),
            Distribution::LogNormal { median, sigma_log } => Ok(median
                .iter()
                .map(|m| lognormal_value(*m, *sigma_log, normal(rng)))
                .collect()),
            Distribution::Uniform { low, high } => Ok(low
                .iter()
                .zip(high)
                .map(|(l, h)| uniform_value(*l, *h, rng.random::<f64>()))
                .collect()),
            Distribution::List { values } => {
                let len = values.len() as u64;
                #[allow(clippy::cast_possible_truncation)]
                let pick = (index % len.max(1)) as usize;
                values
                    .get(pick)
                    .cloned()
                    .ok_or_else(|| format!("{}: an empty list", self.target))
            }
            #[allow(clippy::cast_precision_loss)]
            Distribution::Seed => Ok(vec![(rng.next_u64() >> (64 - SEED_BITS)) as f64]),
        }
    }

    /// The value as the scenario's tables write it.
    fn as_json(&self, v: &[f64]) -> Value {
        if self.entries.len() == 9 {
            return Value::from(v.chunks(3).map(<[f64]>::to_vec).collect::<Vec<_>>());
        }
        match (&self.distribution, v) {
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            (Distribution::Seed, [s]) => Value::from(*s as u64),
            (_, [x]) if self.entries.len() == 1 => Value::from(*x),
            _ => Value::from(v.to_vec()),
        }
    }
}

impl Campaign {
    /// Run `index`'s dispersed values, one per dispersion, and its
    /// scenario as a JSON document.
    pub fn scenario(&self, index: u64) -> Result<(Vec<Drawn>, Value), String> {
        let mut doc = self.base.clone();
        let mut drawn = Vec::with_capacity(self.dispersions.len());
        for d in &self.dispersions {
            let v = d.draw(self.seed, index)?;
            let seed = matches!(d.distribution, Distribution::Seed);
            d.path.set(&mut doc, d.as_json(&v), !seed)?;
            drawn.push(v);
        }
        Ok((drawn, doc))
    }
}

/// A symmetric 3x3 matrix, by rows, is positive definite: its leading
/// principal minors are positive (Sylvester).
fn positive_definite(m: &[f64]) -> bool {
    let [a, b, c, _, e, f, _, _, i] = m else {
        return false;
    };
    let minor2 = a * e - b * b;
    let det = a * (e * i - f * f) - b * (b * i - f * c) + c * (b * f - e * c);
    *a > 0.0 && minor2 > 0.0 && det > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_draws_are_symmetric_positive_definite_and_centred() {
        let base = [3.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0];
        let d = Dispersion {
            target: "params.J_S".to_owned(),
            path: crate::target::Path::parse("params.J_S").expect("path"),
            unit: "kg m^2".to_owned(),
            entries: vec![String::new(); 9],
            distribution: Distribution::Normal {
                mean: base.to_vec(),
                sigma: vec![0.5; 9],
                truncate: None,
            },
            rule: Rule::Inertia,
        };
        let n = 4000;
        let mut sum = [0.0; 9];
        for index in 0..n {
            let m = d.draw(1, index).expect("a draw");
            for i in 0..3 {
                for j in 0..3 {
                    assert_eq!(m[3 * i + j], m[3 * j + i], "symmetric");
                }
            }
            assert!(positive_definite(&m), "{m:?}");
            sum.iter_mut().zip(&m).for_each(|(s, v)| *s += v);
        }
        // Off the diagonal the conditioning is symmetric about zero: the
        // mean stays within 4 standard errors (0.5 / sqrt(n)) of the base.
        for k in [1, 2, 5] {
            assert!((sum[k] / n as f64 - base[k]).abs() < 4.0 * 0.5 / (n as f64).sqrt());
        }
        assert!(!positive_definite(&[
            1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0
        ]));
    }

    #[test]
    fn streams_are_keyed_by_seed_index_and_target_alone() {
        let a = stream(7, 3, "params.m_M").next_u64();
        assert_eq!(a, stream(7, 3, "params.m_M").next_u64());
        for other in [
            stream(8, 3, "params.m_M"),
            stream(7, 4, "params.m_M"),
            stream(7, 3, "params.m_S"),
        ] {
            let mut other = other;
            assert_ne!(a, other.next_u64());
        }
    }
}
