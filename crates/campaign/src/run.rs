//! One run of a campaign, from its index alone: the dispersed scenario
//! flown and judged in-process by the run library, and what is kept of it.

use std::sync::atomic::AtomicBool;

use dfacs_files::Status;
use dfacs_run::{
    Error, Flown, FlyOptions, Format, Prepared, Resolution, Scope, Source, Stability, Verdict,
};
use serde::{Deserialize, Serialize};

use crate::controller::ControllerSnapshot;
use crate::spec::Campaign;

/// A judged axis of one run: its worst log bin against the requirement,
/// and the log-binned ASD in the band the run resolves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisMetric {
    /// 1-based.
    pub test_mass: usize,
    /// 0, 1, 2 for x, y, z (ORF).
    pub axis: usize,
    /// The largest ASD over the requirement among the bins judged.
    #[serde(with = "crate::real")]
    pub worst_ratio: f64,
    /// Where the worst bin lies [Hz].
    #[serde(with = "crate::real")]
    pub worst_at_hz: f64,
    /// No bin violates (`compliance.json`'s rule).
    pub pass: bool,
    /// The bins judged: centre [Hz] and ASD [m/s^2/sqrt(Hz)].
    #[serde(with = "crate::real")]
    pub frequency: Vec<f64>,
    /// The bins' ASD [m/s^2/sqrt(Hz)].
    #[serde(with = "crate::real")]
    pub asd: Vec<f64>,
}

/// What a finished run is judged by.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Largest |r_M| per ORF axis, per test mass [m].
    #[serde(with = "crate::real")]
    pub excursion: Vec<[f64; 3]>,
    /// `excursion / gap` per axis, per test mass.
    #[serde(with = "crate::real")]
    pub gap_share: Vec<[f64; 3]>,
    /// Each judged axis's ASD against the requirement.
    pub axes: Vec<AxisMetric>,
    /// Per controller output: the share of control samples it was saturated.
    #[serde(with = "crate::real")]
    pub saturation: Vec<(String, f64)>,
    /// Per block of u: the RMS over the control samples of its norm as
    /// applied (command and noise) [its unit].
    #[serde(with = "crate::real")]
    pub effort: Vec<f64>,
    /// The largest closed-loop pole modulus of the loop flown on the run's
    /// truth model: 1 or more is unstable (null: not analysed, a
    /// multi-rate loop; absent from runs recorded before it was kept).
    #[serde(default, with = "crate::real")]
    pub loop_largest_modulus: Option<f64>,
    /// Every judged axis passes.
    pub requirement_met: bool,
    /// The requirement met, no test mass reaching its gap, and the loop
    /// stable on the truth model.
    pub pass: bool,
}

/// One run as its file `runs/NNNNNN.json` holds it: a value that is not
/// finite is written as `"inf"`, `"-inf"` or `"nan"` (`crate::real`), so
/// that the file is read back whatever was drawn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignRun {
    /// The run's index in its campaign.
    pub index: u64,
    /// Each dispersion's value, in campaign order.
    #[serde(with = "crate::real")]
    pub values: Vec<Vec<f64>>,
    /// Why the run did not finish (an inadmissible draw, a failed design
    /// or integration); the campaign goes on.
    pub error: Option<String>,
    /// What the run is judged by, where it finished.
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
        let text = doc.to_string();
        let ready = match self
            .resolution(&text, &origin)
            .and_then(Prepared::from_resolution)
        {
            Ok(r) => r,
            Err(e) => return failed(values, e.message),
        };
        let flown = ready.fly(FlyOptions {
            progress: &mut |_| {},
            stop,
            per_sample: false,
        });
        let verdict = flown.judge_in(Scope::Metrics);
        match &verdict.status {
            Status::Complete => {}
            Status::Interrupted(_) => return None,
            Status::Failed(why) => return failed(values, why.clone()),
        }
        match metrics(&flown, &verdict) {
            Ok(metrics) => Some(CampaignRun {
                index,
                values,
                error: None,
                metrics: Some(metrics),
            }),
            Err(e) => failed(values, e),
        }
    }

    /// A run's dispersed scenario document resolved by the run library,
    /// with the controller file read when the campaign was loaded.
    pub(crate) fn resolution(&self, text: &str, origin: &str) -> Result<Resolution, Error> {
        let source = Source::Text {
            text,
            format: Format::Json,
            origin,
            folder: &self.scenario_folder,
        };
        Resolution::of_with(
            &source,
            &ControllerSnapshot::reader(self.controller.as_ref()),
        )
    }
}

/// A complete run's metrics, from its verdict.
fn metrics(flown: &Flown, verdict: &Verdict<'_>) -> Result<Metrics, String> {
    let gap = &flown.resolved.housing.gap;
    let report = match &verdict.compliance {
        Some(Ok(report)) => report,
        Some(Err(why)) => return Err(why.clone()),
        None => return Err("the run flies no [controller] with a [requirement]".to_owned()),
    };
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
    let excursion: Vec<[f64; 3]> = verdict.excursions.iter().map(|e| e.offset).collect();
    let gap_share: Vec<[f64; 3]> = excursion
        .iter()
        .map(|e| core::array::from_fn(|i| e[i] / gap[i]))
        .collect();
    #[allow(clippy::cast_precision_loss)]
    let samples = flown.residual.t.len().max(1) as f64;
    let saturation = verdict
        .saturated
        .iter()
        .map(|(command, n)| (command.clone(), n / samples))
        .collect();
    let loop_largest_modulus = match verdict.stability {
        Stability::Stable { largest_modulus }
        | Stability::Unstable {
            largest_modulus, ..
        } => Some(largest_modulus),
        Stability::NoLoop | Stability::NotAnalysed { .. } => None,
    };
    let requirement_met = report.pass();
    let inside = gap_share.iter().flatten().all(|s| *s < 1.0);
    let stable = !verdict.stability.is_unstable();
    Ok(Metrics {
        excursion,
        gap_share,
        axes,
        saturation,
        effort: verdict.effort.clone(),
        loop_largest_modulus,
        requirement_met,
        pass: requirement_met && inside && stable,
    })
}
