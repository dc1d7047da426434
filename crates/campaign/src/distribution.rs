//! How a dispersed value is drawn: the distributions, their formulas from
//! a standard draw, and how far each can reach (what the campaign file's
//! reader bounds before any run).

/// How a dispersed value is drawn; every vector has one value per entry
/// of the target.
#[derive(Clone, Debug, PartialEq)]
pub enum Distribution {
    /// `mean + sigma N(0, 1)` per entry, redrawn until inside `truncate`.
    Normal {
        mean: Vec<f64>,
        sigma: Vec<f64>,
        truncate: Option<[f64; 2]>,
    },
    /// `median exp(sigma_log N(0, 1))` per entry: keeps the median's sign.
    LogNormal { median: Vec<f64>, sigma_log: f64 },
    /// Uniform on `[low, high)` per entry.
    Uniform { low: Vec<f64>, high: Vec<f64> },
    /// Run `i` takes `values[i % len]`: a sweep, evenly covered.
    List { values: Vec<Vec<f64>> },
    /// A fresh seed per run, uniform on `[0, 2^53)` (exact in every JSON
    /// reader and in TOML's integers).
    Seed,
}

/// Seeds lie in `[0, 2^53)`.
pub(crate) const SEED_BITS: u32 = 53;

/// A bound on `|z|` for every `StandardNormal` draw (rand_distr 0.5's
/// ziggurat): its strips return below 3.911, its tail `R + |x|` with
/// `R` = 3.654 and `x^2 <= -2 ln u`, `u >= 2^-53` (an `Open01` f64), so
/// below 12.23. What a normal or lognormal can reach is bounded with it.
pub const NORMAL_REACH: f64 = 12.5;

/// A normal draw: `mean + sigma z`.
pub(crate) fn normal_value(mean: f64, sigma: f64, z: f64) -> f64 {
    mean + sigma * z
}

/// A lognormal draw: `median exp(sigma_log z)`.
pub(crate) fn lognormal_value(median: f64, sigma_log: f64, z: f64) -> f64 {
    median * (sigma_log * z).exp()
}

/// A uniform draw: `low + (high - low) u`, `u` in `[0, 1)`.
pub(crate) fn uniform_value(low: f64, high: f64, u: f64) -> f64 {
    low + (high - low) * u
}

impl Distribution {
    /// The least and greatest value each entry can draw, computed as the
    /// draws are: a normal within [`NORMAL_REACH`] sigma (inside its
    /// truncation), a lognormal as far, a uniform's ends. A draw that
    /// could overflow (or a lognormal's underflow to zero) shows here.
    pub(crate) fn reach(&self) -> Vec<[f64; 2]> {
        let z = NORMAL_REACH;
        match self {
            Distribution::Normal {
                mean,
                sigma,
                truncate,
            } => {
                let [low, high] = truncate.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
                mean.iter()
                    .zip(sigma)
                    .map(|(m, s)| {
                        [
                            normal_value(*m, *s, -z).max(low),
                            normal_value(*m, *s, z).min(high),
                        ]
                    })
                    .collect()
            }
            Distribution::LogNormal { median, sigma_log } => median
                .iter()
                .map(|m| {
                    let ends = [
                        lognormal_value(*m, *sigma_log, -z),
                        lognormal_value(*m, *sigma_log, z),
                    ];
                    [ends[0].min(ends[1]), ends[0].max(ends[1])]
                })
                .collect(),
            Distribution::Uniform { low, high } => low
                .iter()
                .zip(high)
                .map(|(l, h)| [*l, uniform_value(*l, *h, 1.0)])
                .collect(),
            Distribution::List { values } => {
                let len = values.first().map_or(0, Vec::len);
                (0..len)
                    .map(|k| {
                        values
                            .iter()
                            .filter_map(|v| v.get(k))
                            .fold([f64::INFINITY, f64::NEG_INFINITY], |[low, high], x| {
                                [low.min(*x), high.max(*x)]
                            })
                    })
                    .collect()
            }
            #[allow(clippy::cast_precision_loss)]
            Distribution::Seed => vec![[0.0, (1u64 << SEED_BITS) as f64]],
        }
    }
}
