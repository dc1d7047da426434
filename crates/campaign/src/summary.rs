//! A finished campaign in brief: `summary.csv` (one row per run: its
//! dispersed values and metrics) and `campaign.json` (each metric's
//! percentiles against its limit, the pass rate with its Clopper-Pearson
//! interval, the band the ASD metrics cover, the worst runs). Both follow
//! from the run files alone, so a campaign run whole, in shards merged or
//! on Dask summarises to the same bytes.

use std::collections::BTreeMap;
use std::io;
use std::path::Path;

use dfacs_core::blocks;
use dfacs_io::AXES;
use dfacs_io::output::{write_atomic, write_json};
use serde::Serialize;
use statrs::distribution::{Beta, ContinuousCDF};

use crate::CampaignError;
use crate::folder::Identity;
use crate::run::CampaignRun;

/// The confidence of the pass rate's interval.
pub const CONFIDENCE: f64 = 0.95;

/// The percentiles `campaign.json` gives of each metric.
pub const PERCENTILES: [f64; 5] = [0.0, 5.0, 50.0, 95.0, 100.0];

/// How many of the worst runs `campaign.json` names.
pub const WORST: usize = 5;

/// The exact (Clopper-Pearson) two-sided interval at `confidence` of a
/// rate of which `k` of `n` trials succeeded.
pub fn clopper_pearson(k: u64, n: u64, confidence: f64) -> (f64, f64) {
    #[allow(clippy::cast_precision_loss)]
    let (kf, nf) = (k as f64, n as f64);
    let tail = (1.0 - confidence) / 2.0;
    let quantile = |a: f64, b: f64, p: f64| Beta::new(a, b).map_or(f64::NAN, |d| d.inverse_cdf(p));
    let low = if k == 0 {
        0.0
    } else {
        quantile(kf, nf - kf + 1.0, tail)
    };
    let high = if k >= n {
        1.0
    } else {
        quantile(kf + 1.0, nf - kf, 1.0 - tail)
    };
    (low, high)
}

/// The `q`-th percentile of `sorted` (ascending), linearly interpolated
/// between the closest ranks as numpy's default does.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let Some(last) = sorted.len().checked_sub(1) else {
        return f64::NAN;
    };
    #[allow(clippy::cast_precision_loss)]
    let rank = q / 100.0 * last as f64;
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let below = rank.floor() as usize;
    let (a, b) = (
        sorted.get(below).copied().unwrap_or(f64::NAN),
        sorted
            .get((below + 1).min(last))
            .copied()
            .unwrap_or(f64::NAN),
    );
    a + (b - a) * (rank - rank.floor())
}

/// One metric over the runs: its column, unit, limit and value per run.
pub struct Column {
    pub name: String,
    pub unit: String,
    /// What a run must stay below (null: none).
    pub limit: Option<f64>,
    /// Per finished run, by index (None: the run failed before it).
    pub values: Vec<Option<f64>>,
}

/// The metrics as columns, in the order `summary.csv` gives them, over
/// `runs` (every run's metrics have one shape: one campaign, one loop).
pub fn metric_columns(runs: &[&CampaignRun]) -> Vec<Column> {
    let Some(shape) = runs.iter().find_map(|r| r.metrics.as_ref()) else {
        return Vec::new();
    };
    let mut columns = Vec::new();
    let mut push = |name: String,
                    unit: &str,
                    limit: Option<f64>,
                    get: &dyn Fn(&CampaignRun) -> Option<f64>| {
        columns.push(Column {
            name,
            unit: unit.to_owned(),
            limit,
            values: runs.iter().map(|r| get(r)).collect(),
        });
    };
    for tm in 0..shape.excursion.len() {
        for (axis, axis_name) in AXES.iter().enumerate() {
            push(
                format!("tm{} excursion {axis_name}", tm + 1),
                "m",
                None,
                &|r| r.metrics.as_ref()?.excursion.get(tm).map(|e| e[axis]),
            );
        }
        for (axis, axis_name) in AXES.iter().enumerate() {
            push(
                format!("tm{} gap share {axis_name}", tm + 1),
                "1",
                Some(1.0),
                &|r| r.metrics.as_ref()?.gap_share.get(tm).map(|e| e[axis]),
            );
        }
    }
    for (k, a) in shape.axes.iter().enumerate() {
        let axis = AXES.get(a.axis).copied().unwrap_or("?");
        push(
            format!("tm{} {axis} worst asd ratio", a.test_mass),
            "1",
            Some(1.0),
            &|r| r.metrics.as_ref()?.axes.get(k).map(|m| m.worst_ratio),
        );
    }
    push(
        "loop largest pole modulus".to_owned(),
        "1",
        Some(1.0),
        &|r| r.metrics.as_ref()?.loop_largest_modulus,
    );
    for (k, (command, _)) in shape.saturation.iter().enumerate() {
        push(format!("saturation {command}"), "1", None, &|r| {
            r.metrics.as_ref()?.saturation.get(k).map(|s| s.1)
        });
    }
    for (k, block) in blocks::U.iter().enumerate() {
        push(
            format!("effort {} rms", block.name),
            block.unit,
            None,
            &|r| r.metrics.as_ref()?.effort.get(k).copied(),
        );
    }
    columns
}

/// A metric in `campaign.json`.
#[derive(Serialize)]
struct MetricSummary<'a> {
    name: &'a str,
    unit: &'a str,
    limit: Option<f64>,
    /// `PERCENTILES` over the runs that finished.
    percentiles: BTreeMap<String, f64>,
    /// Runs above the limit.
    above_limit: Option<usize>,
}

#[derive(Serialize)]
struct PassRate {
    passed: u64,
    runs: u64,
    rate: f64,
    confidence: f64,
    /// Clopper-Pearson (exact binomial) interval.
    interval: (f64, f64),
}

#[derive(Serialize)]
struct WorstRun {
    index: u64,
    metric: String,
    value: f64,
}

#[derive(Serialize)]
struct CampaignSummary<'a> {
    identity: &'a Identity,
    runs_finished: usize,
    runs_failed: usize,
    /// What a run's `pass` means.
    pass_rule: &'static str,
    pass_rate: PassRate,
    /// The lowest log bin the ASD metrics judge, over the runs [Hz]: a run
    /// shorter than the requirement's lower band edge needs is judged from
    /// here up only.
    asd_lowest_judged_hz: Option<f64>,
    requirement_band_low_hz: f64,
    metrics: Vec<MetricSummary<'a>>,
    /// The runs with the largest worst ASD ratio (first judged axis).
    worst_runs: Vec<WorstRun>,
    failures: Vec<(u64, &'a str)>,
}

fn num(v: f64) -> String {
    format!("{v:e}")
}

/// Writes `summary.csv`, `campaign.json` and the figures (`crate::figures`,
/// the requirement's curve drawn where `requirement` gives it) into `dir`
/// from its runs; returns the summary's lines for a terminal.
pub fn write(
    dir: &Path,
    identity: &Identity,
    runs: &BTreeMap<u64, CampaignRun>,
) -> Result<String, CampaignError> {
    let io_at = |e: io::Error| CampaignError::Io(format!("{}: {e}", dir.display()));
    let list: Vec<&CampaignRun> = runs.values().collect();
    let columns = metric_columns(&list);
    write_atomic(&dir.join("summary.csv"), |out| {
        let mut header = vec!["run".to_owned(), "pass".to_owned()];
        for d in &identity.dispersions {
            header.extend(d.entries.iter().map(|e| match d.unit.as_str() {
                "" => e.clone(),
                unit => format!("{e} [{unit}]"),
            }));
        }
        header.extend(columns.iter().map(|c| format!("{} [{}]", c.name, c.unit)));
        header.push("error".to_owned());
        let mut csv = csv::Writer::from_writer(&mut *out);
        csv.write_record(&header).map_err(io::Error::other)?;
        for (k, run) in list.iter().enumerate() {
            let mut row = vec![run.index.to_string(), run.passes().to_string()];
            for (d, v) in identity
                .dispersions
                .iter()
                .zip(run.values.iter().map(Some).chain(std::iter::repeat(None)))
            {
                for e in 0..d.entries.len() {
                    // A seed (no unit) as the integer it is.
                    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                    let text = |x: &f64| {
                        if d.unit.is_empty() {
                            (*x as u64).to_string()
                        } else {
                            num(*x)
                        }
                    };
                    row.push(v.and_then(|v| v.get(e)).map_or(String::new(), text));
                }
            }
            for c in &columns {
                row.push(
                    c.values
                        .get(k)
                        .copied()
                        .flatten()
                        .map_or(String::new(), num),
                );
            }
            row.push(run.error.clone().unwrap_or_default());
            csv.write_record(&row).map_err(io::Error::other)?;
        }
        csv.flush()
    })
    .map_err(io_at)?;

    let finished = list.iter().filter(|r| r.metrics.is_some()).count();
    let passed = list.iter().filter(|r| r.passes()).count() as u64;
    let n = list.len() as u64;
    #[allow(clippy::cast_precision_loss)]
    let rate = if n == 0 {
        f64::NAN
    } else {
        passed as f64 / n as f64
    };
    let metrics = columns
        .iter()
        .map(|c| {
            let mut v: Vec<f64> = c.values.iter().flatten().copied().collect();
            v.sort_by(f64::total_cmp);
            MetricSummary {
                name: &c.name,
                unit: &c.unit,
                limit: c.limit,
                percentiles: PERCENTILES
                    .iter()
                    .map(|q| (format!("p{q}"), percentile(&v, *q)))
                    .collect(),
                above_limit: c.limit.map(|l| v.iter().filter(|x| **x > l).count()),
            }
        })
        .collect();
    let ratio = columns.iter().find(|c| c.name.ends_with("worst asd ratio"));
    let mut worst: Vec<WorstRun> = ratio
        .map(|c| {
            list.iter()
                .zip(&c.values)
                .filter_map(|(r, v)| {
                    v.map(|value| WorstRun {
                        index: r.index,
                        metric: c.name.clone(),
                        value,
                    })
                })
                .collect()
        })
        .unwrap_or_default();
    worst.sort_by(|a, b| b.value.total_cmp(&a.value).then(a.index.cmp(&b.index)));
    worst.truncate(WORST);
    let lowest = list
        .iter()
        .filter_map(|r| r.metrics.as_ref())
        .flat_map(|m| m.axes.iter().filter_map(|a| a.frequency.first().copied()))
        .max_by(f64::total_cmp);
    let summary = CampaignSummary {
        identity,
        runs_finished: finished,
        runs_failed: list.len() - finished,
        pass_rule: "a run passes when it finished, every judged axis meets the requirement \
                    (compliance.json's rule), no test mass reached its gap on any axis and the \
                    loop flown is stable on the run's truth model; a run that failed counts as \
                    not passing",
        pass_rate: PassRate {
            passed,
            runs: n,
            rate,
            confidence: CONFIDENCE,
            interval: clopper_pearson(passed, n, CONFIDENCE),
        },
        asd_lowest_judged_hz: lowest,
        requirement_band_low_hz: identity.requirement.band[0],
        metrics,
        worst_runs: worst,
        failures: list
            .iter()
            .filter_map(|r| r.error.as_deref().map(|e| (r.index, e)))
            .collect(),
    };
    write_json(&dir.join("campaign.json"), &summary).map_err(io_at)?;
    let figures = crate::figures::write(dir, identity, runs)
        .map_err(|e| CampaignError::Io(format!("{}: {e}", dir.display())))?;
    Ok(brief(&summary, &figures))
}

/// The summary's lines for a terminal; `figures` the stems written.
fn brief(s: &CampaignSummary<'_>, figures: &[String]) -> String {
    let p = &s.pass_rate;
    let mut out = format!(
        "  {} of {} runs pass: {:.3} ({:.0} % interval {:.3} to {:.3}); {} failed to finish\n",
        p.passed,
        p.runs,
        p.rate,
        100.0 * p.confidence,
        p.interval.0,
        p.interval.1,
        s.runs_failed
    );
    if let Some(low) = s.asd_lowest_judged_hz {
        let band = s.requirement_band_low_hz;
        out += &format!(
            "  the ASD metrics judge the band from {low:.3e} Hz (the requirement's from {band:.3e} Hz{})\n",
            if low > band {
                ": the runs are too short to resolve lower"
            } else {
                ""
            }
        );
    }
    for w in &s.worst_runs {
        out += &format!("  run {}: {} {:.3}\n", w.index, w.metric, w.value);
    }
    out += "  wrote summary.csv (one row per run), campaign.json";
    for stem in figures {
        out += &format!(", {stem}.png/.svg");
    }
    out + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clopper_pearson_meets_its_closed_forms() {
        // k = 0: the upper bound solves (1 - p)^n = tail; k = n mirrors it.
        for n in [1_u64, 10, 200] {
            #[allow(clippy::cast_precision_loss)]
            let exact = 0.025_f64.powf(1.0 / n as f64);
            let (low, high) = clopper_pearson(0, n, 0.95);
            assert_eq!(low, 0.0);
            assert!((high - (1.0 - exact)).abs() < 1e-12, "{n}: {high}");
            let (low, high) = clopper_pearson(n, n, 0.95);
            assert!((low - exact).abs() < 1e-12, "{n}: {low}");
            assert_eq!(high, 1.0);
        }
    }

    #[test]
    fn percentiles_interpolate_as_numpy() {
        let v = [1.0, 2.0, 4.0, 8.0];
        // numpy.percentile([1, 2, 4, 8], [0, 5, 50, 95, 100])
        let numpy = [1.0, 1.15, 3.0, 7.4, 8.0];
        for (q, want) in PERCENTILES.iter().zip(numpy) {
            assert!((percentile(&v, *q) - want).abs() < 1e-12, "{q}");
        }
    }
}
