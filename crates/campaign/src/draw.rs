//! A run's dispersed values, from (campaign seed, run index, target)
//! alone: each target draws from its own ChaCha8 stream keyed by SHA-256
//! of the three, so adding, removing or reordering a dispersion leaves
//! the others' draws as they were, and any run can be redone alone.

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde_json::Value;
use sha2::{Digest, Sha256};

use crate::spec::{Campaign, DesignModel, Dispersion, Distribution};

/// Most draws a truncated normal may take before it is refused (a
/// truncation that keeps less than about 1e-3 of the distribution).
pub const MAX_REDRAWS: usize = 10_000;

/// Seeds lie in `[0, 2^53)`.
const SEED_BITS: u32 = 53;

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
        match &self.distribution {
            Distribution::Normal {
                mean,
                sigma,
                truncate,
            } => mean
                .iter()
                .zip(sigma)
                .map(|(m, s)| {
                    for _ in 0..MAX_REDRAWS {
                        let v = m + s * normal(&mut rng);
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
                .map(|m| m * (sigma_log * normal(&mut rng)).exp())
                .collect()),
            Distribution::Uniform { low, high } => Ok(low
                .iter()
                .zip(high)
                .map(|(l, h)| l + (h - l) * rng.random::<f64>())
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
            // The design model keeps the base's value of each dispersed
            // parameter, unless the scenario's [design] gives its own.
            if self.design == DesignModel::Nominal
                && d.path
                    .0
                    .first()
                    .is_some_and(|s| *s == crate::target::Segment::Key("params".to_owned()))
            {
                let mut design = d.path.clone();
                design
                    .0
                    .insert(0, crate::target::Segment::Key("design".to_owned()));
                if design.get_from(&self.base, 0).is_none() {
                    let nominal = d
                        .path
                        .get_from(&self.base_params, 1)
                        .cloned()
                        .unwrap_or(Value::Null);
                    design.set(&mut doc, nominal, true)?;
                }
            }
            drawn.push(v);
        }
        Ok((drawn, doc))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
