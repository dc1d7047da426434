//! A flown run judged, once for every door: the loop on the truth model
//! (closed-loop poles, stability, margins) and an LQG's design, each test
//! mass's excursion against its gap, the residual acceleration against
//! the requirement, the run against its linear noise budget, and how
//! often each command saturated.

use std::sync::atomic::{AtomicBool, Ordering};

use dfacs_analysis::closed_loop::{
    BudgetReport, ComplianceReport, DesignRecord, Excursion, LoopFigures, analyse, budget_report,
    excursions,
};
use dfacs_analysis::control::loop_model::{LoopError, closed_loop_poles};
use dfacs_analysis::control::noise_budget::NoiseLoop;
use dfacs_core::blocks;
use dfacs_core::error::Num;
use dfacs_core::state::{NU, NW};
use dfacs_files::{LoopRecord, Status, budget_document, compliance_document, run_warnings};
use dfacs_scenario::{AXES, NoiseSpec};
use serde::Serialize;

use crate::control::FlownLoop;
use crate::prepare::Flown;

/// Whether the loop flown closes stably on the truth model.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "verdict", rename_all = "kebab-case")]
pub enum Stability {
    /// The run flies no `[controller]`.
    NoLoop,
    /// Every closed-loop pole inside the unit circle.
    Stable {
        /// The largest pole modulus.
        largest_modulus: f64,
    },
    /// Poles on or outside the unit circle: the loop diverges.
    Unstable {
        /// The largest pole modulus.
        largest_modulus: f64,
        /// The poles on or outside the unit circle.
        poles_outside: usize,
    },
    /// Not analysed, and why (a multi-rate loop, an interrupted run).
    NotAnalysed {
        /// Why.
        why: String,
    },
}

impl Stability {
    /// Whether the loop diverges.
    pub fn is_unstable(&self) -> bool {
        matches!(self, Stability::Unstable { .. })
    }

    /// The stability of a loop with closed-loop poles of these moduli.
    fn of(moduli: impl Iterator<Item = f64>) -> Self {
        let (largest_modulus, poles_outside) = moduli.fold((0.0_f64, 0), |(largest, n), m| {
            (largest.max(m), n + usize::from(m >= 1.0))
        });
        if poles_outside == 0 {
            Stability::Stable { largest_modulus }
        } else {
            Stability::Unstable {
                largest_modulus,
                poles_outside,
            }
        }
    }

    /// Why a loop with a sensor slower than the controller is not analysed.
    fn multi_rate() -> Self {
        Stability::NotAnalysed {
            why: "a sensor samples slower than the controller, so the loop is periodic rather \
                  than time-invariant at the controller's rate"
                .to_owned(),
        }
    }

    /// The summary's line, and the warning of an unstable loop.
    pub fn sentence(&self) -> Option<String> {
        match self {
            Stability::NoLoop | Stability::Stable { .. } => None,
            Stability::Unstable {
                largest_modulus,
                poles_outside,
            } => Some(format!(
                "the flown loop is UNSTABLE on the truth model: {poles_outside} closed-loop \
                 pole(s) on or outside the unit circle, largest modulus {largest_modulus:.6} \
                 (controller.json: flown)"
            )),
            Stability::NotAnalysed { why } => {
                Some(format!("the flown loop's stability is not analysed: {why}"))
            }
        }
    }
}

/// How far a run is judged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// Everything a run folder records: the loop's poles, margins and
    /// shapes on the truth model, an LQG's design on its own model, the
    /// noise budget, and the rest.
    Full,
    /// What a campaign run keeps: the loop's stability (its closed-loop
    /// poles alone), excursions, compliance, saturation and effort; no
    /// loop shapes, margins, design figures or noise budget, each of which
    /// costs seconds a run.
    Metrics,
}

/// What a run is judged by. Each judgement that could not be made holds
/// why (a run too short for a spectrum, a loop that is not
/// time-invariant).
pub struct Verdict<'a> {
    /// How the run ended.
    pub status: Status,
    /// The scenario's notes, each test mass that left its gap, an unstable
    /// loop.
    pub warnings: Vec<String>,
    /// The loop flown (`controller.json`): measurements, poles and margins
    /// on the truth model, an LQG's design.
    pub loops: Option<LoopRecord<'a>>,
    /// The loop's stability on the truth model.
    pub stability: Stability,
    /// Each test mass's largest excursion (a flown loop's).
    pub excursions: Vec<Excursion>,
    /// The residual acceleration against the requirement (a complete
    /// `[controller]` run's).
    pub compliance: Option<Result<ComplianceReport, String>>,
    /// The run against the loop's linear noise budget (likewise).
    pub budget: Option<Result<BudgetReport, String>>,
    /// Per controller output: the control samples it was saturated in.
    pub saturated: Vec<(String, f64)>,
    /// Per block of u: the RMS over the control samples of its norm as
    /// applied (command and noise) [its unit].
    pub effort: Vec<f64>,
    /// Why an analysis of a valid loop failed: the folder is written
    /// without it and marked incomplete.
    pub failure: Option<String>,
    /// The stop flag ended the analysis of a whole flight early: the
    /// folder is written with what was done and marked incomplete.
    pub interrupted: bool,
}

impl Verdict<'_> {
    /// The requirement met (`None`: not judged).
    pub fn requirement_met(&self) -> Option<bool> {
        match &self.compliance {
            Some(Ok(report)) => Some(report.pass()),
            _ => None,
        }
    }

    /// Why a complete run's requirement could not be judged (its band
    /// holds no bin of the run's spectrum, or no spectrum was formed).
    pub fn unjudged(&self) -> Option<&String> {
        not_judged(&self.compliance)
    }

    /// A complete run that breaks its requirement or flies an unstable
    /// loop (`--fail-on-violation`).
    pub fn violated(&self) -> bool {
        self.requirement_met() == Some(false) || self.stability.is_unstable()
    }
}

impl Flown {
    /// Judges the run in full, as its run folder records it.
    pub fn judge(&self) -> Verdict<'_> {
        self.judge_in(Scope::Full)
    }

    /// Judges the run as far as `scope` asks.
    pub fn judge_in(&self, scope: Scope) -> Verdict<'_> {
        self.judge_until(scope, &AtomicBool::new(false))
    }

    /// Judges the run as far as `scope` asks, the analysis ended early
    /// (within a frequency's work) once `stop` is found set.
    pub fn judge_until(&self, scope: Scope, stop: &AtomicBool) -> Verdict<'_> {
        let status = Status::of(self.outcome.error.as_ref());
        let mut warnings = run_warnings(&self.resolved, &self.outcome.history);
        let complete = status == Status::Complete;
        let Some(flown) = &self.flown else {
            return Verdict {
                status,
                warnings,
                loops: None,
                stability: Stability::NoLoop,
                excursions: Vec::new(),
                compliance: None,
                budget: None,
                saturated: Vec::new(),
                effort: Vec::new(),
                failure: None,
                interrupted: false,
            };
        };
        let (loops, stability, failure) = if matches!(status, Status::Interrupted(_)) {
            let why = "the run was interrupted".to_owned();
            (None, Stability::NotAnalysed { why }, None)
        } else {
            let judged = match scope {
                Scope::Full => loop_record(flown, stop).map(|(record, s)| (Some(record), s)),
                Scope::Metrics => stability(flown).map(|s| (None, s)),
            };
            match judged {
                Ok((record, stability)) => (record, stability, None),
                Err(LoopError::Interrupted) => {
                    let why = LoopError::Interrupted.to_string();
                    (None, Stability::NotAnalysed { why }, None)
                }
                Err(e) => {
                    let why = format!("the loop's analysis failed: {e}");
                    (None, Stability::NotAnalysed { why: why.clone() }, Some(why))
                }
            }
        };
        if let Some(w) = stability.sentence().filter(|_| stability.is_unstable()) {
            warnings.push(w);
        }
        let rate = 1.0 / flown.controller.ts;
        let judged = self.judged.as_ref().filter(|_| complete);
        let compliance = judged.map(|j| {
            analyse(&self.residual, rate, &j.requirement, &j.axes, j.alpha)
                .map_err(|e| format!("no spectrum: {e}"))
        });
        let band = judged.map(|j| j.requirement.band);
        if let Some(w) = compliance.as_ref().zip(band).and_then(resolution_warning) {
            warnings.push(w);
        }
        let saturated = self.saturated();
        let budget = judged.filter(|_| scope == Scope::Full).map(|j| {
            let (asd_u, asd_w) = self
                .resolved
                .noise
                .as_ref()
                .map_or(([0.0; NU], [0.0; NW]), NoiseSpec::asd);
            let noise_loop = NoiseLoop::new(
                &flown.plant,
                &flown.controller,
                &flown.spec.sensors,
                &asd_u,
                &asd_w,
                &self.resolved.params,
            )
            .map_err(|e| format!("no noise budget: {e}"))?;
            let commands = (flown.controller.outputs.as_slice(), saturated);
            budget_report(
                &noise_loop,
                &self.residual,
                rate,
                j.requirement.band,
                commands,
                stop,
            )
            .map_err(|e| format!("no noise budget: {e}"))
        });
        #[allow(clippy::cast_precision_loss)]
        let samples = self.residual.t.len().max(1) as f64;
        let effort = blocks::U
            .iter()
            .map(|b| {
                let sum: f64 = self
                    .effort
                    .get(b.start..b.start + b.len)
                    .unwrap_or(&[])
                    .iter()
                    .sum();
                (sum / samples).sqrt()
            })
            .collect();
        Verdict {
            status,
            warnings,
            loops,
            stability,
            excursions: excursions(&self.residual, &self.resolved.housing.gap),
            compliance,
            budget,
            saturated: flown
                .controller
                .outputs
                .iter()
                .cloned()
                .zip(saturated.iter().copied())
                .collect(),
            effort,
            failure,
            interrupted: complete && stop.load(Ordering::Relaxed),
        }
    }
}

/// What a judged run says of a requirement band its spectrum does not
/// cover: not judged at all (no bin in the band), or judged over part of
/// it only.
fn resolution_warning(
    (compliance, band): (&Result<ComplianceReport, String>, (f64, f64)),
) -> Option<String> {
    let report = match compliance {
        Ok(report) => report,
        Err(why) => return Some(format!("the requirement is not judged: {why}")),
    };
    let (low, high) = report.axes.first()?.binned.resolved()?;
    (band.0 < low || band.1 > high).then(|| {
        format!(
            "the requirement's band {} to {} Hz is judged over {} to {} Hz only, what the run \
             resolves (its length sets the lowest frequency, its sample rate the highest)",
            Num(band.0),
            Num(band.1),
            Num(low.max(band.0)),
            Num(high.min(band.1))
        )
    })
}

/// The stability of the loop alone, from its closed-loop poles.
fn stability(flown: &FlownLoop) -> Result<Stability, LoopError> {
    if !flown.spec.sensors.at_controller_rate() {
        return Ok(Stability::multi_rate());
    }
    let poles = closed_loop_poles(&flown.plant, &flown.controller)?;
    Ok(Stability::of(poles.iter().map(|z| z.norm())))
}

/// Why a judgement was not made, where it was tried.
fn not_judged<T>(judgement: &Option<Result<T, String>>) -> Option<&String> {
    match judgement {
        Some(Err(why)) => Some(why),
        _ => None,
    }
}

/// The loop's record (its figures on the truth model where it is
/// time-invariant at the controller's rate, an LQG's design) and its
/// stability.
fn loop_record<'a>(
    flown: &'a FlownLoop,
    stop: &AtomicBool,
) -> Result<(LoopRecord<'a>, Stability), LoopError> {
    let truth = if flown.spec.sensors.at_controller_rate() {
        Some(LoopFigures::of(&flown.plant, &flown.controller, stop)?)
    } else {
        None
    };
    let stability = truth.as_ref().map_or_else(Stability::multi_rate, |t| {
        Stability::of(t.closed_loop_poles.iter().map(|p| p.modulus))
    });
    let design = flown
        .design
        .as_ref()
        .map(|d| DesignRecord::new(d, stop))
        .transpose()?;
    Ok((
        LoopRecord::new(&flown.spec, &flown.controller, &flown.limits, truth, design),
        stability,
    ))
}

impl Verdict<'_> {
    /// The verdict as one JSON document, for a door that hands it on (the
    /// Python result): `stability`, `excursions`, `saturated`, `effort`,
    /// `warnings`, and the documents of `controller.json` (`loops`),
    /// `compliance.json` and `budget.json`, or why each was not made.
    pub fn to_json(&self, flown: &Flown) -> Result<serde_json::Value, serde_json::Error> {
        use serde_json::{Value, json, to_value};
        let made = |judged: Option<Result<Value, serde_json::Error>>, not: Option<&String>| match (
            judged, not,
        ) {
            (Some(v), _) => v,
            (None, Some(why)) => Ok(json!({ "not_judged": why })),
            (None, None) => Ok(Value::Null),
        };
        let rate = flown.flown.as_ref().map_or(0.0, |f| 1.0 / f.controller.ts);
        let compliance = match (&self.compliance, &flown.resolved.requirement) {
            (Some(Ok(report)), Some(spec)) => {
                Some(to_value(compliance_document(report, spec, rate)))
            }
            _ => None,
        };
        let budget = match &self.budget {
            Some(Ok(report)) => Some(to_value(budget_document(report))),
            _ => None,
        };
        let excursions: Vec<Value> = self
            .excursions
            .iter()
            .map(|e| {
                json!({
                    "offset": e.offset,
                    "share_of_gap": e.share_of_gap,
                    "axis": AXES[e.axis],
                })
            })
            .collect();
        let effort: serde_json::Map<String, Value> = blocks::U
            .iter()
            .zip(&self.effort)
            .map(|(b, v)| (b.name.to_owned(), json!(v)))
            .collect();
        let saturated: serde_json::Map<String, Value> = self
            .saturated
            .iter()
            .map(|(command, n)| (command.clone(), json!(n)))
            .collect();
        Ok(json!({
            "requirement_met": self.requirement_met(),
            "violated": self.violated(),
            "stability": to_value(&self.stability)?,
            "loops": self.loops.as_ref().map(to_value).transpose()?,
            "excursions": excursions,
            "compliance": made(compliance, not_judged(&self.compliance))?,
            "budget": made(budget, not_judged(&self.budget))?,
            "saturated": saturated,
            "effort": effort,
            "warnings": self.warnings,
            "failure": self.failure,
        }))
    }
}
