//! One run of a campaign, from its index alone: the dispersed scenario
//! resolved and flown in-process, and what is kept of it.

use std::sync::atomic::AtomicBool;

use dfacs_analysis::closed_loop::{analyse, excursions};
use dfacs_core::blocks;
use dfacs_core::simulate::Sample;
use dfacs_core::state::NU;
use dfacs_io::output::Status;
use dfacs_io::scenario::Scenario;
use dfacs_io::scenario_run::{FlownRun, ScenarioRun};
use serde::{Deserialize, Serialize};

use crate::spec::Campaign;

/// A judged axis of one run: its worst log bin against the requirement,
/// and the log-binned ASD in the band the run resolves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisMetric {
    pub test_mass: usize,
    /// 0, 1, 2 for x, y, z (ORF).
    pub axis: usize,
    /// The largest ASD over the requirement among the bins judged.
    pub worst_ratio: f64,
    pub worst_at_hz: f64,
    /// No bin violates (`compliance.json`'s rule).
    pub pass: bool,
    /// The bins judged: centre [Hz] and ASD [m/s^2/sqrt(Hz)].
    pub frequency: Vec<f64>,
    pub asd: Vec<f64>,
}

/// What a finished run is judged by.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Largest |r_M| per ORF axis, per test mass [m].
    pub excursion: Vec<[f64; 3]>,
    /// `excursion / gap` per axis, per test mass.
    pub gap_share: Vec<[f64; 3]>,
    pub axes: Vec<AxisMetric>,
    /// Per controller output: the share of control samples it was saturated.
    pub saturation: Vec<(String, f64)>,
    /// Per block of u: the RMS over the control samples of its norm as
    /// applied (command and noise) [its unit].
    pub effort: Vec<f64>,
    /// Every judged axis passes.
    pub requirement_met: bool,
    /// The requirement met and no test mass reaching its gap.
    pub pass: bool,
}

/// One run as its file `runs/NNNNNN.json` holds it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignRun {
    pub index: u64,
    /// Each dispersion's value, in campaign order.
    pub values: Vec<Vec<f64>>,
    /// Why the run did not finish (an inadmissible draw, a failed design
    /// or integration); the campaign goes on.
    pub error: Option<String>,
    pub metrics: Option<Metrics>,
}

impl CampaignRun {
    /// Whether the run passes; one that did not finish does not.
    pub fn passes(&self) -> bool {
        self.metrics.as_ref().is_some_and(|m| m.pass)
    }
}

impl Campaign {
    /// Run `index`, flown in this thread; `None` where `stop` interrupted it.
    pub fn fly(&self, index: u64, stop: &AtomicBool) -> Option<CampaignRun> {
        let failed = |values: Vec<Vec<f64>>, error: String| {
            Some(CampaignRun {
                index,
                values,
                error: Some(error),
                metrics: None,
            })
        };
        let (values, doc) = match self.scenario(index) {
            Ok(s) => s,
            Err(e) => return failed(Vec::new(), e),
        };
        let origin = format!("{} run {index}", self.scenario_origin);
        let resolved = Scenario::from_json(&doc.to_string(), &origin)
            .and_then(|s| s.resolve(&origin, &self.scenario_folder));
        let (resolved, inputs) = match resolved {
            Ok(r) => r,
            Err(e) => return failed(values, e.to_string()),
        };
        let ready = match ScenarioRun::new(&resolved, inputs, &origin) {
            Ok(r) => r,
            Err(e) => return failed(values, e),
        };
        let mut effort = [0.0_f64; NU];
        let mut add = |s: &Sample<'_>| {
            for (sum, u) in effort.iter_mut().zip(s.u) {
                *sum += u * u;
            }
        };
        let run = ready.fly(&mut |_| {}, stop, Some(&mut add));
        match Status::of(run.outcome.error.as_ref()) {
            Status::Complete => {}
            Status::Interrupted(_) => return None,
            Status::Failed(why) => return failed(values, why),
        }
        match metrics(&run, &effort, &resolved.housing.gap) {
            Ok(metrics) => Some(CampaignRun {
                index,
                values,
                error: None,
                metrics: Some(metrics),
            }),
            Err(e) => failed(values, e),
        }
    }
}

/// A complete run's metrics; `effort` holds each entry of u's sum of
/// squares over the control samples.
fn metrics(run: &FlownRun, effort: &[f64; NU], gap: &[f64; 3]) -> Result<Metrics, String> {
    let (Some(flown), Some(judged)) = (&run.flown, &run.judged) else {
        return Err("the run flies no [controller] with a [requirement]".to_owned());
    };
    let samples = run.residual.t.len().max(1) as f64;
    let rate = 1.0 / flown.controller.ts;
    let report = analyse(
        &run.residual,
        rate,
        &judged.requirement,
        &judged.axes,
        judged.alpha,
    )
    .map_err(|e| format!("no spectrum: {e}"))?;
    let axes: Vec<AxisMetric> = report
        .axes
        .iter()
        .map(|a| AxisMetric {
            test_mass: a.test_mass,
            axis: a.axis,
            worst_ratio: a.verdict.worst_ratio,
            worst_at_hz: a.verdict.worst_at_hz,
            pass: a.verdict.pass,
            frequency: a.verdict.bins.iter().map(|b| b.frequency).collect(),
            asd: a.verdict.bins.iter().map(|b| b.asd).collect(),
        })
        .collect();
    let excursion: Vec<[f64; 3]> = excursions(&run.residual, gap)
        .iter()
        .map(|e| e.offset)
        .collect();
    let gap_share: Vec<[f64; 3]> = excursion
        .iter()
        .map(|e| core::array::from_fn(|i| e[i] / gap[i]))
        .collect();
    let saturation = flown
        .controller
        .outputs
        .iter()
        .cloned()
        .zip(run.saturated().iter().map(|n| n / samples))
        .collect();
    let effort = blocks::U
        .iter()
        .map(|b| {
            let sum: f64 = effort
                .get(b.start..b.start + b.len)
                .unwrap_or(&[])
                .iter()
                .sum();
            (sum / samples).sqrt()
        })
        .collect();
    let requirement_met = report.pass();
    let inside = gap_share.iter().flatten().all(|s| *s < 1.0);
    Ok(Metrics {
        excursion,
        gap_share,
        axes,
        saturation,
        effort,
        requirement_met,
        pass: requirement_met && inside,
    })
}
