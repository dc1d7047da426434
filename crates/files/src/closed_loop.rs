//! The closed-loop part of a run folder, written when the scenario flies
//! a `[controller]`: `controller.json` (the loop flown: measurements,
//! closed-loop poles and margins on the truth model; an LQG's design),
//! `controller.npz` (the controller as flown, which a scenario flies again
//! bit for bit), `residual.npz` (the test masses' residual accelerations at
//! every control sample), `compliance.json`, `asd.csv` and the `asd` plots
//! against the requirement.

use std::io::{self, Write};
use std::path::Path;

use dfacs_analysis::closed_loop::{BINS_PER_DECADE, ComplianceReport, DesignRecord, LoopFigures};
use dfacs_analysis::compliance::Requirement;
use dfacs_core::residual::ResidualLog;
use serde::Serialize;

use dfacs_analysis::control::state_space::StateSpace;
use dfacs_scenario::{AXES, ControllerSource, LoopSpec, RequirementSpec};

use crate::atomic::{write_atomic, write_json};
use crate::npz;
use crate::record::model_hash;

/// The controller flown, in brief (its matrices are in `controller.npz`).
#[derive(Serialize)]
pub struct ControllerSummary<'a> {
    /// `lqg` or `state-space`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// A state-space controller's file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Its states.
    pub states: usize,
    /// Sample period [s].
    pub ts: f64,
    /// Its inputs (the measurements), by signal name.
    pub inputs: &'a [String],
    /// Its outputs (the commands), by signal name.
    pub outputs: &'a [String],
    /// Each output's authority (null: unlimited).
    pub limits: Vec<Option<f64>>,
    /// Samples between a command's computation and its application.
    pub computation_delay: usize,
}

/// One measurement as flown.
#[derive(Serialize)]
pub struct MeasurementRecord {
    /// The measured signal.
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// The sensor that reads it.
    pub sensor: String,
    /// [s]
    pub sample_period: f64,
    /// [controller samples]
    pub delay: usize,
    /// `exact`, `white` or `table`.
    pub noise: &'static str,
}

/// `controller.json`: the loop flown and, for the built-in LQG, its design.
#[derive(Serialize)]
pub struct LoopRecord<'a> {
    /// The controller flown.
    pub controller: ControllerSummary<'a>,
    /// Each measurement as flown.
    pub measurements: Vec<MeasurementRecord>,
    /// The flown controller on the truth's linear model (its parameters,
    /// sensors and delays): the run's closed-loop poles and margins. Null
    /// where a sensor samples slower than the controller (the loop is then
    /// periodic, not time-invariant at the controller's rate).
    pub flown: Option<LoopFigures>,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// The built-in LQG's design.
    pub design: Option<DesignRecord<'a>>,
}

impl<'a> LoopRecord<'a> {
    /// The record of the loop `spec` flown with `controller` and each
    /// output's authority `limits`, with its figures on the truth model
    /// (`None` where the loop is not time-invariant at the controller's
    /// rate) and an LQG's design, as the run judged them.
    pub fn new(
        spec: &'a LoopSpec,
        controller: &'a StateSpace,
        limits: &[f64],
        truth: Option<LoopFigures>,
        design: Option<DesignRecord<'a>>,
    ) -> Self {
        let c = controller;
        let (kind, file) = match &spec.source {
            ControllerSource::Lqg(_) => ("lqg", None),
            ControllerSource::File { path, .. } => {
                ("state-space", Some(path.display().to_string()))
            }
        };
        let sensors = &spec.sensors;
        let measurements = sensors
            .measurements()
            .zip(sensors.outputs())
            .map(|(m, signal)| MeasurementRecord {
                name: signal.name,
                unit: signal.unit,
                sensor: m.sensor.label.clone(),
                sample_period: c.ts * f64::from(m.sensor.every),
                delay: m.sensor.delay,
                noise: match m.sensor.noise.get(m.entry) {
                    Some(Some(table)) if table.is_white() => "white",
                    Some(Some(_)) => "table",
                    _ => "exact",
                },
            })
            .collect();
        Self {
            controller: ControllerSummary {
                kind,
                file,
                states: c.a.nrows(),
                ts: c.ts,
                inputs: &c.inputs,
                outputs: &c.outputs,
                limits: limits.iter().map(|l| l.is_finite().then_some(*l)).collect(),
                computation_delay: spec.computation_delay,
            },
            measurements,
            flown: truth,
            design,
        }
    }
}

impl LoopRecord<'_> {
    /// Where the flown controller came from, for `controller.npz`: the
    /// program, the generated model, and an LQG's weights and design model.
    pub fn provenance(&self) -> Vec<(&'static str, String)> {
        let model = model_hash();
        let mut notes = vec![
            ("program", "dfacs".to_owned()),
            ("program_version", env!("CARGO_PKG_VERSION").to_owned()),
            ("model_derive_sha256", model.derive_sha256.to_owned()),
        ];
        match &self.design {
            Some(design) => notes.push((
                "design",
                format!(
                    "LQG designed by dfacs on the reduced model at the nominal operating point of \
                     the run's design parameters (run.json: design_params, else params), with the \
                     sensors and delays of controller.json; weights {}",
                    serde_json::to_string(design.spec).unwrap_or_default()
                ),
            )),
            None => notes.push((
                "design",
                format!(
                    "flown as read from {}",
                    self.controller.file.as_deref().unwrap_or("?")
                ),
            )),
        }
        notes
    }
}

/// Writes `controller.json`.
pub fn write_controller(path: &Path, record: &LoopRecord<'_>) -> io::Result<()> {
    write_json(path, record)
}

/// Writes `asd.csv`: per judged axis, the plain Welch ASD of the total and
/// of the coupling part, and the requirement in its band, at each Welch
/// frequency.
pub fn write_spectra(
    path: &Path,
    report: &ComplianceReport,
    requirement: &Requirement,
) -> io::Result<()> {
    write_atomic(path, |out| {
        let unit = "m/s^2/sqrt(Hz)";
        let mut header = vec!["frequency [Hz]".to_owned()];
        for a in &report.axes {
            let axis = AXES[a.axis];
            header.push(format!("TM{} {axis} total [{unit}]", a.test_mass));
            header.push(format!("TM{} {axis} coupling [{unit}]", a.test_mass));
        }
        header.push(format!("requirement [{unit}]"));
        writeln!(out, "{}", header.join(","))?;
        let Some(first) = report.axes.first() else {
            return Ok(());
        };
        let (low, high) = requirement.band;
        for (k, f) in first.total.frequency.iter().enumerate() {
            let mut row = vec![format!("{f:e}")];
            for a in &report.axes {
                let at = |s: &[f64]| s.get(k).map_or(String::new(), |v| format!("{v:e}"));
                row.push(at(&a.total.asd));
                row.push(at(&a.coupling.asd));
            }
            row.push(if (low..=high).contains(f) {
                format!("{:e}", requirement.curve.asd(*f))
            } else {
                String::new()
            });
            writeln!(out, "{}", row.join(","))?;
        }
        Ok(())
    })
}

/// One axis of `compliance.json`.
#[derive(Serialize)]
struct AxisCompliance<'a> {
    test_mass: usize,
    axis: &'static str,
    pass: bool,
    worst_ratio: f64,
    worst_at_hz: f64,
    pass_probability: f64,
    bins: &'a [dfacs_analysis::compliance::BinVerdict],
}

/// `compliance.json`'s document.
#[derive(Serialize)]
pub struct ComplianceFile<'a> {
    quantity: &'static str,
    requirement: &'a RequirementSpec,
    estimate: String,
    rule: String,
    pass: bool,
    /// That a run with the spectra estimated here passes on every axis.
    pass_probability: f64,
    axes: Vec<AxisCompliance<'a>>,
}

/// Writes `compliance.json`: the rule, and per axis the verdict and each
/// log bin's ratio to the requirement.
pub fn write_compliance(
    path: &Path,
    report: &ComplianceReport,
    requirement: &RequirementSpec,
    rate: f64,
) -> io::Result<()> {
    write_json(path, &compliance_document(report, requirement, rate))
}

/// What `compliance.json` holds of `report` (sampled at `rate` [Hz]).
pub fn compliance_document<'a>(
    report: &'a ComplianceReport,
    requirement: &'a RequirementSpec,
    rate: f64,
) -> ComplianceFile<'a> {
    ComplianceFile {
        quantity: "residual acceleration F_M / m_M of each test mass along its ORF axes [m/s^2/sqrt(Hz)]",
        requirement,
        estimate: format!(
            "Welch (periodic Hann, half overlap, segments of {} samples at {} Hz), its PSD \
             averaged into {BINS_PER_DECADE} log bins per decade (DC, the first and the top two \
             Welch bins left out); each bin's equivalent degrees of freedom `dof` count the \
             segments' overlap and the neighbouring bins' correlation",
            report.segment, rate
        ),
        rule: format!(
            "a bin violates when its PSD over the requirement's exceeds the chi-square(dof) \
             quantile 1 - alpha/n over dof (threshold_ratio is that bound on the ASD ratio), n \
             the axis's bins in the band, alpha = {}: a noise exactly at the requirement fails \
             an axis with probability at most alpha (Bonferroni); an axis passes with no bin \
             violating; pass_probability is that of a run whose true spectrum is the one \
             estimated here",
            report.alpha
        ),
        pass: report.pass(),
        pass_probability: report.pass_probability(),
        axes: report
            .axes
            .iter()
            .map(|a| AxisCompliance {
                test_mass: a.test_mass,
                axis: AXES[a.axis],
                pass: a.verdict.pass,
                worst_ratio: a.verdict.worst_ratio,
                worst_at_hz: a.verdict.worst_at_hz,
                pass_probability: a.verdict.pass_probability,
                bins: &a.verdict.bins,
            })
            .collect(),
    }
}

/// Writes `residual.npz`: `t` (N,) and `total`, `coupling` (test masses,
/// 3 ORF axes, N) at every sample [m/s^2].
pub fn write_log(path: &Path, log: &ResidualLog) -> io::Result<()> {
    let n = log.t.len() as u64;
    let flat =
        |s: &[[Vec<f64>; 3]]| -> Vec<f64> { s.iter().flatten().flatten().copied().collect() };
    let (total, coupling) = (flat(&log.total), flat(&log.coupling));
    let shape = [log.total.len() as u64, 3, n];
    write_atomic(path, |out| {
        npz::write(
            out,
            &[
                npz::Array {
                    name: "t",
                    shape: &[n],
                    data: &log.t,
                },
                npz::Array {
                    name: "total",
                    shape: &shape,
                    data: &total,
                },
                npz::Array {
                    name: "coupling",
                    shape: &shape,
                    data: &coupling,
                },
            ],
            &[],
        )
        .map(drop)
    })
}
