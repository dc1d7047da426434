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
use dfacs_files::{write_atomic, write_json};
use dfacs_plots::{AxisRuns, CampaignFigures, MetricSeries, RunAsd, write_campaign};
use dfacs_scenario::AXES;
use serde::Serialize;
use statrs::distribution::{Beta, ContinuousCDF};

use crate::error::CampaignError;
use crate::identity::Identity;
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

/// Writes `summary.csv`, `campaign.json` and the figures ([`figures`],
/// the requirement's curve drawn where it has one) into `dir` from its
/// runs; returns the summary's lines for a terminal.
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
    let figures = figures(dir, identity, &list, &columns)
        .map_err(|e| CampaignError::Io(format!("{}: {e}", dir.display())))?;
    Ok(brief(&summary, &figures))
}

/// Writes the campaign's figures (`metrics`, every metric's empirical CDF
/// over the finished runs against its limit; `worst-asd`, each judged
/// axis's log-binned ASD of the runs nearest failing over all the others,
/// against the requirement) into `dir`; returns the stems written.
fn figures(
    dir: &Path,
    identity: &Identity,
    list: &[&CampaignRun],
    columns: &[Column],
) -> Result<Vec<String>, dfacs_plots::PlotError> {
    let requirement = identity.requirement.build().ok().map(|j| j.requirement);
    let figures = CampaignFigures {
        name: &identity.name,
        finished: list.iter().filter(|r| r.metrics.is_some()).count(),
        band: identity.requirement.band,
        requirement: requirement.as_ref(),
        metrics: columns
            .iter()
            .map(|c| MetricSeries {
                name: &c.name,
                unit: &c.unit,
                limit: c.limit,
                values: &c.values,
            })
            .collect(),
        axes: axis_runs(list),
        worst: WORST,
    };
    write_campaign(dir, &figures)
}

/// The judged axes of `list`'s finished runs (every run judges the same),
/// each with its runs, the largest worst ratio first.
fn axis_runs<'a>(list: &[&'a CampaignRun]) -> Vec<AxisRuns<'a>> {
    let Some(shape) = list.iter().find_map(|r| r.metrics.as_ref()) else {
        return Vec::new();
    };
    shape
        .axes
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let mut runs: Vec<RunAsd<'a>> = list
                .iter()
                .filter_map(|r| {
                    let m = r.metrics.as_ref()?.axes.get(k)?;
                    Some(RunAsd {
                        index: r.index,
                        worst_ratio: m.worst_ratio,
                        pass: m.pass,
                        frequency: &m.frequency,
                        asd: &m.asd,
                    })
                })
                .collect();
            runs.sort_by(|a, b| {
                b.worst_ratio
                    .total_cmp(&a.worst_ratio)
                    .then(a.index.cmp(&b.index))
            });
            AxisRuns {
                test_mass: a.test_mass,
                axis: a.axis,
                runs,
            }
        })
        .collect()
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
    use crate::run::{AxisMetric, Metrics};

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

    /// Rule 3: a figure that cannot be written (a full disk; here its
    /// name taken by a folder) leaves no partial file, and a partial file
    /// is hidden and unique to the process, as every other file's.
    #[test]
    fn a_figure_that_cannot_be_written_leaves_no_partial_file() {
        let run = CampaignRun {
            index: 0,
            values: Vec::new(),
            error: None,
            metrics: Some(Metrics {
                excursion: vec![[1e-6, 0.0, 0.0]],
                gap_share: vec![[1e-3, 0.0, 0.0]],
                axes: Vec::new(),
                saturation: Vec::new(),
                effort: Vec::new(),
                loop_largest_modulus: Some(0.9),
                requirement_met: true,
                pass: true,
            }),
        };
        let identity: Identity = serde_json::from_value(serde_json::json!({
            "name": "test", "campaign_sha256": "", "scenario_sha256": "", "runs": 1,
            "dispersions": [],
            "requirement": {"band": [1e-4, 3e-2], "test_masses": [1], "axes": ["x"]},
            "program_version": "", "model_derive_sha256": "",
        }))
        .unwrap();
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("metrics.png")).unwrap();
        let list = [&run];
        assert!(figures(dir.path(), &identity, &list, &metric_columns(&list)).is_err());
        let left: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(left, ["metrics.png"], "only the folder in the way is left");
    }

    #[test]
    fn both_figures_are_written_and_an_unfinished_run_skipped() {
        let axis = |ratio: f64| AxisMetric {
            test_mass: 1,
            axis: 0,
            worst_ratio: ratio,
            worst_at_hz: 1e-2,
            pass: ratio < 1.2,
            frequency: vec![2e-3, 5e-3, 1e-2],
            asd: vec![3e-15 * ratio, 2e-15, 2.5e-15],
        };
        let run = |index: u64, metrics: Option<Metrics>| CampaignRun {
            index,
            values: Vec::new(),
            error: metrics.is_none().then(|| "failed".to_owned()),
            metrics,
        };
        #[allow(clippy::cast_precision_loss)]
        let mut runs: BTreeMap<u64, CampaignRun> = (0..8)
            .map(|i| {
                let m = Metrics {
                    excursion: vec![[1e-6 * (i + 1) as f64, 0.0, 0.0]],
                    gap_share: vec![[1e-3 * (i + 1) as f64, 0.0, 0.0]],
                    axes: vec![axis(0.8 + 0.1 * i as f64)],
                    saturation: vec![("F_T_1".to_owned(), 0.0)],
                    effort: Vec::new(),
                    loop_largest_modulus: Some(0.99),
                    requirement_met: true,
                    pass: true,
                };
                (i, run(i, Some(m)))
            })
            .collect();
        runs.insert(8, run(8, None));
        let identity: Identity = serde_json::from_value(serde_json::json!({
            "name": "test",
            "campaign_sha256": "",
            "scenario_sha256": "",
            "runs": 9,
            "dispersions": [],
            "requirement": {"band": [1e-4, 3e-2], "test_masses": [1], "axes": ["x"]},
            "program_version": "",
            "model_derive_sha256": "",
        }))
        .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let list: Vec<&CampaignRun> = runs.values().collect();
        let stems = figures(dir.path(), &identity, &list, &metric_columns(&list)).unwrap();
        assert_eq!(stems, ["metrics", "worst-asd"]);
        for file in [
            "metrics.png",
            "metrics.svg",
            "worst-asd.png",
            "worst-asd.svg",
        ] {
            assert!(dir.path().join(file).is_file(), "{file}");
        }
    }
}
