//! The scenario file of `dfacs simulate`: what to simulate, as TOML.
//!
//! A scenario names the parameters (partial overrides of the Taiji default,
//! the names of the `dfacs rhs` JSON), the initial state (offsets from the
//! nominal operating point), the integrator and its tolerances, the span
//! and output interval, the control law (a linear feedback, or a discrete
//! controller flown with its sensors and delays: the LQG designed on the
//! linear model, or one from a file), the requirement
//! a closed-loop run is judged against, the disturbance models and seeded
//! noise.
//! [`Scenario::parse`] reads it strictly (unknown fields are errors that
//! name the line); [`Scenario::resolve`] checks the physics and builds what
//! the driver runs. The embedded default is `scenarios/taiji-default.toml`.

use std::path::Path;

use dfacs_core::blocks;
use dfacs_core::error::Num;
use dfacs_core::inputs::Disturbances;
use dfacs_core::layout::names;
use dfacs_core::model::Model;
use dfacs_core::noise::HeldWhiteNoise;
use dfacs_core::params::Params;
use dfacs_core::state::{NU, NW, NX, nominal};
use serde::Deserialize;

use crate::control::ControlSpec;
use crate::controller_file::ReadController;
use crate::environment::{DisturbanceSpec, Housing, NoiseSpec};
use crate::error::{AXES, FieldError, ScenarioError, positive, read_toml};
use crate::figures::PlotSpec;
use crate::initial::Initial;
use crate::integrator::{IntegratorSpec, MethodName};
use crate::limits::Limits;
use crate::loop_spec::{ControllerSpec, DesignSpec, LoopSpec, RequirementSpec, SensorSpec};
use crate::params::ParamsOverride;
use crate::resolved::{Law, Resolved, RunInputs};

/// The embedded default scenario, as `dfacs scenario --print-default` writes it.
pub const TAIJI_DEFAULT_TOML: &str = include_str!("../../../scenarios/taiji-default.toml");

/// Largest scenario file read (a scenario of every block and a full gain
/// matrix is tens of kB).
pub const MAX_SCENARIO_BYTES: u64 = 4 << 20;

/// Most `[[disturbance]]` tables (each model is evaluated with every f).
pub const MAX_DISTURBANCES: usize = 100;

/// Most `[[control.feedback]]` tables (a full gain by block pairs needs
/// blocks of u times blocks of x, a few hundred).
pub const MAX_FEEDBACK_TERMS: usize = 1000;

/// Values of a history row besides a flown controller's telemetry: t, x,
/// u and w.
const ROW_VALUES: usize = 1 + NX + NU + NW;

/// Bytes of a history row of `values` numbers in files, estimated: the
/// CSV's shortest round-trip numbers (about 23 characters with the comma)
/// and the `.npz`'s 8.
fn row_file_bytes(values: f64) -> f64 {
    (23.0 + 8.0) * values
}

/// A scenario as read from its file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Names the run (and its default output folder).
    pub name: String,
    /// Simulated time from t = 0 [s].
    pub span: f64,
    /// Time between output rows [s]; the span's end is always a row.
    pub output_interval: f64,
    /// Partial overrides of the Taiji default parameters.
    #[serde(default)]
    pub params: ParamsOverride,
    /// Offsets of the initial state from the nominal operating point.
    #[serde(default)]
    pub initial: Initial,
    #[serde(default)]
    /// The integrator and its tolerances.
    pub integrator: IntegratorSpec,
    /// The control input u; none means u = 0.
    #[serde(default)]
    pub control: Option<ControlSpec>,
    /// A discrete controller flown with its sensors (the LQG designed on
    /// the linear model, or one from a file), instead of `[control]`.
    #[serde(default)]
    pub controller: Option<ControllerSpec>,
    /// What the controller measures; without any, every coordinate the
    /// loops hold, exactly.
    #[serde(default, rename = "sensor")]
    pub sensors: Vec<SensorSpec>,
    /// The LQG's design model, where it is not the truth.
    #[serde(default)]
    pub design: Option<DesignSpec>,
    /// What a `[controller]` run is judged against.
    #[serde(default)]
    pub requirement: Option<RequirementSpec>,
    /// Seeded white noise held with the controller's samples.
    #[serde(default)]
    pub noise: Option<NoiseSpec>,
    /// Disturbance models; their inputs add up.
    #[serde(default, rename = "disturbance")]
    pub disturbances: Vec<DisturbanceSpec>,
    #[serde(default)]
    /// The test-mass gaps.
    pub housing: Housing,
    #[serde(default)]
    /// Bounds on the run's memory and work.
    pub limits: Limits,
    #[serde(default)]
    /// Which figures a run draws, and how.
    pub plots: PlotSpec,
}

impl Scenario {
    /// Reads a scenario from TOML text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        read_toml(text, origin)
    }

    /// Reads a scenario from JSON text with the TOML file's tables and keys
    /// (what a Python dict serialises to); `origin` names it in errors,
    /// which name the field but no position in the text.
    pub fn from_json(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        let fail = |path: String, e: serde_json::Error| {
            let message = e.to_string();
            let at = format!(" at line {} column {}", e.line(), e.column());
            ScenarioError {
                origin: origin.to_owned(),
                position: None,
                field: if path == "." { String::new() } else { path },
                message: message.strip_suffix(&at).unwrap_or(&message).to_owned(),
            }
        };
        let mut de = serde_json::Deserializer::from_str(text);
        let scenario = serde_path_to_error::deserialize(&mut de)
            .map_err(|e| fail(e.path().to_string(), e.into_inner()))?;
        de.end().map_err(|e| fail(String::new(), e))?;
        Ok(scenario)
    }

    /// The embedded default: the Taiji default with drag-free control and
    /// solar radiation pressure (see the file for why).
    pub fn taiji_default() -> Result<Self, ScenarioError> {
        Self::parse(TAIJI_DEFAULT_TOML, "embedded default scenario")
    }

    /// Checks the values against the physics and builds the run's inputs;
    /// an LQG controller is described, left to design (by `dfacs-run`).
    /// Files the scenario names are found from `folder`; a controller file
    /// is read by `read` (`dfacs-files` reads them).
    pub fn resolve(
        &self,
        origin: &str,
        folder: &Path,
        read: ReadController<'_>,
    ) -> Result<(Resolved, RunInputs), ScenarioError> {
        let bad = |field: &str, message: String| ScenarioError {
            origin: origin.to_owned(),
            position: None,
            field: field.to_owned(),
            message,
        };
        positive(self.span).map_err(|m| bad("span", m))?;
        positive(self.output_interval).map_err(|m| bad("output_interval", m))?;
        self.limits.check().map_err(|(f, m)| bad(&f, m))?;
        self.plots.check(self.span).map_err(|(f, m)| bad(&f, m))?;
        if self.output_interval > self.span {
            return Err(bad(
                "output_interval",
                format!(
                    "must be at most the span ({} s), got {} s",
                    Num(self.span),
                    Num(self.output_interval)
                ),
            ));
        }
        let rows = self.rows();
        if rows > self.limits.output_rows {
            return Err(bad(
                "output_interval",
                format!(
                    "gives {rows:.2e} output rows ({:.2e} GB of history in memory, about {:.2e} GB \
                     of files, before a controller's telemetry), more than \
                     limits.output_rows = {}; raise it in [limits] to run it",
                    rows * 8.0 * ROW_VALUES as f64 / 1e9,
                    rows * row_file_bytes(ROW_VALUES as f64) / 1e9,
                    Num(self.limits.output_rows)
                ),
            ));
        }
        for (field, count, most) in [
            ("disturbance", self.disturbances.len(), MAX_DISTURBANCES),
            (
                "control.feedback",
                self.control.as_ref().map_or(0, |c| c.feedback.len()),
                MAX_FEEDBACK_TERMS,
            ),
        ] {
            if count > most {
                return Err(bad(
                    field,
                    format!("{count} tables, more than the {most} a scenario may hold"),
                ));
            }
        }
        let params = self
            .params
            .apply(&Params::taiji())
            .map_err(|e| bad("params", e.to_string()))?;
        let x0 = self.initial.state(&params).map_err(|(f, m)| bad(&f, m))?;
        self.model_is_finite(&params, &x0)
            .map_err(|(f, m)| bad(&f, m))?;
        let mut notes = Vec::new();
        let (integrator_spec, integrator) = self
            .integrator
            .build(&self.limits, &mut notes)
            .map_err(|(f, m)| bad(&f, m))?;
        let x_nominal = nominal(&params).to_flat();
        let law = match (&self.control, &self.controller) {
            (Some(_), Some(_)) => {
                return Err(bad(
                    "controller",
                    "give either [control] (a linear feedback) or [controller] (the LQG design), not both"
                        .to_owned(),
                ));
            }
            (Some(c), None) => {
                let (law, period) = c.build(&x_nominal).map_err(|(f, m)| bad(&f, m))?;
                Law::Feedback {
                    law: Box::new(law),
                    period,
                }
            }
            (None, Some(spec)) => Law::Loop(Box::new(
                LoopSpec::build(
                    spec,
                    &self.sensors,
                    self.design.as_ref(),
                    &params,
                    folder,
                    read,
                    &mut notes,
                )
                .map_err(|(f, m)| bad(&f, m))?,
            )),
            (None, None) => Law::None,
        };
        self.work_is_bounded(&law).map_err(|(f, m)| bad(&f, m))?;
        let noise = match &self.noise {
            None => None,
            Some(n) => {
                let Some(period) = law.period() else {
                    return Err(bad(
                        "noise",
                        "noise is held over control samples: it needs a sampled control law \
                         ([controller], or [control] with sample_period)"
                            .to_owned(),
                    ));
                };
                let (asd_u, asd_w) = n.asd();
                for (field, values) in [("noise.u", &asd_u[..]), ("noise.w", &asd_w[..])] {
                    if let Some(k) = values.iter().position(|v| !(*v >= 0.0 && v.is_finite())) {
                        return Err(bad(
                            field,
                            format!(
                                "entry {k}: an ASD must be non-negative and finite, got {}",
                                Num(values[k])
                            ),
                        ));
                    }
                }
                Some(HeldWhiteNoise::new(n.seed, period, &asd_u, &asd_w))
            }
        };
        let mut models = Disturbances::default();
        for (i, d) in self.disturbances.iter().enumerate() {
            models.0.push(
                d.build()
                    .map_err(|(f, m)| bad(&format!("disturbance[{i}].{f}"), m))?,
            );
        }
        for (axis, g) in AXES.iter().zip(self.housing.gap) {
            positive(g).map_err(|m| bad(&format!("housing.gap.{axis}"), m))?;
        }
        if !matches!(law, Law::Loop(_)) {
            for (given, field) in [
                (!self.sensors.is_empty(), "sensor"),
                (self.design.is_some(), "design"),
            ] {
                if given {
                    return Err(bad(
                        field,
                        "belongs to a [controller], which this scenario does not have".to_owned(),
                    ));
                }
            }
        }
        let requirement = match (&law, &self.requirement) {
            (Law::Loop(_), given) => Some(given.clone().unwrap_or_default()),
            (_, Some(_)) => {
                return Err(bad(
                    "requirement",
                    "judges a [controller] run's test masses: it needs a [controller]".to_owned(),
                ));
            }
            _ => None,
        };
        let judged = requirement
            .as_ref()
            .map(RequirementSpec::build)
            .transpose()
            .map_err(|(f, m)| bad(&f, m))?;
        let resolved = Resolved {
            name: self.name.clone(),
            span: self.span,
            output_interval: self.output_interval,
            params,
            initial: self.initial.clone(),
            x0: x0.to_vec(),
            integrator: integrator_spec,
            control: self.control.clone(),
            controller: self.controller.clone(),
            sensors: self.sensors.clone(),
            design_params: match (&law, &self.design) {
                (Law::Loop(spec), Some(_)) => Some(spec.design_params),
                _ => None,
            },
            requirement,
            noise: self.noise.clone(),
            disturbances: self.disturbances.clone(),
            housing: self.housing.clone(),
            limits: self.limits.clone(),
            plots: self.plots.clone(),
            notes,
        };
        let run = RunInputs {
            integrator,
            x0,
            law,
            noise,
            disturbances: models,
            judged,
        };
        Ok((resolved, run))
    }
}

/// The first non-finite entry of `values`, by its name in `names`.
fn non_finite(values: &[f64], names: &[&str]) -> Option<String> {
    values
        .iter()
        .position(|v| !v.is_finite())
        .map(|i| blocks::entry_name(names, i))
}

impl Scenario {
    /// The output rows the run asks for, estimated before any is made:
    /// one per interval from t = 0 (the span's end is one of them or one
    /// more).
    fn rows(&self) -> f64 {
        (self.span / self.output_interval).floor() + 1.0
    }

    /// The model is finite at the initial state (u = 0, w = 0); where it is
    /// not, the override or offset that makes it so is named: the first one
    /// whose default value gives a finite model.
    fn model_is_finite(&self, params: &Params<f64>, x0: &[f64; NX]) -> Result<(), FieldError> {
        let fault = |p: &Params<f64>, x: &[f64; NX]| {
            non_finite(x, &names::X)
                .map(|e| format!("initial state entry {e}"))
                .or_else(|| {
                    let f = Model::Generated.rhs(0.0, x, &[0.0; NU], &[0.0; NW], p);
                    non_finite(&f, &names::X).map(|e| format!("f's entry d{e}/dt at t = 0"))
                })
        };
        let Some(what) = fault(params, x0) else {
            return Ok(());
        };
        let taiji = Params::taiji();
        let overrides = &(self.params.0).0;
        let culprit = (0..overrides.len())
            .find(|&k| {
                let mut without = self.params.clone();
                (without.0).0.remove(k);
                without.apply(&taiji).is_ok_and(|p| {
                    self.initial
                        .state(&p)
                        .is_ok_and(|x| fault(&p, &x).is_none())
                })
            })
            .map(|k| format!("params.{}", blocks::path(overrides[k].0)))
            .or_else(|| {
                (0..self.initial.entries.len())
                    .find(|&k| {
                        let mut without = self.initial.clone();
                        without.entries.remove(k);
                        without
                            .state(params)
                            .is_ok_and(|x| fault(params, &x).is_none())
                    })
                    .map(|k| format!("initial.{}", self.initial.entries[k].0))
            });
        Err((
            culprit.unwrap_or_else(|| "params".to_owned()),
            format!("{what} is not finite: the model is not defined there"),
        ))
    }

    /// The run's steps and samples are within [`Limits`], estimated from
    /// the span, the steps and the sample period before the run.
    fn work_is_bounded(&self, law: &Law) -> Result<(), FieldError> {
        let limits = &self.limits;
        let period_field = if self.controller.is_some() {
            "controller.sample_period"
        } else {
            "control.sample_period"
        };
        let samples = law.period().map_or(0.0, |p| self.span / p);
        if samples > limits.control_samples {
            return Err((
                period_field.to_owned(),
                format!(
                    "gives {samples:.2e} control samples over the span, more than \
                     limits.control_samples = {}; raise it in [limits] to run it",
                    Num(limits.control_samples)
                ),
            ));
        }
        let (step_field, step) = match (self.integrator.method, self.integrator.step) {
            (MethodName::Rk4, Some(h)) => ("integrator.step", Some(h)),
            _ => ("integrator.max_step", self.integrator.max_step),
        };
        let by_step = step.map_or(0.0, |h| self.span / h);
        let rows = self.rows();
        // RK4 also restarts at every output time; every method at every sample.
        let restarts = samples
            + if step_field == "integrator.step" {
                rows
            } else {
                0.0
            };
        let steps = by_step + restarts;
        if steps > limits.steps {
            let field = if by_step >= restarts {
                step_field
            } else {
                period_field
            };
            return Err((
                field.to_owned(),
                format!(
                    "gives at least {steps:.2e} integrator steps over the span, more than \
                     limits.steps = {}; raise it in [limits] to run it",
                    Num(limits.steps)
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The TOML of `text` as JSON, as a Python dict of it serialises.
    fn as_json(text: &str) -> String {
        let value: toml::Value = toml::from_str(text).expect("TOML");
        serde_json::to_string(&value).expect("JSON")
    }

    #[test]
    fn json_reads_as_the_toml_it_came_from() {
        let closed_loop = include_str!("../../../scenarios/taiji-closed-loop.toml");
        for text in [TAIJI_DEFAULT_TOML, closed_loop] {
            let toml = Scenario::parse(text, "toml").expect("parses");
            assert_eq!(Scenario::from_json(&as_json(text), "json"), Ok(toml));
        }
    }

    #[test]
    fn json_errors_name_the_field_as_toml_does() {
        let text = "span = 10.0\n[initial]\nzeta1 = \"a\"\n";
        let toml = Scenario::parse(text, "s").expect_err("a string angle");
        let json = Scenario::from_json(&as_json(text), "s").expect_err("a string angle");
        assert_eq!(
            (json.field.as_str(), json.position),
            ("initial.zeta1", None)
        );
        assert_eq!(json.field, toml.field);
        let unknown = Scenario::from_json(r#"{"spam": 1}"#, "d").expect_err("unknown");
        assert!(
            unknown
                .to_string()
                .starts_with("d: spam: unknown field `spam`"),
            "{unknown}"
        );
        let two = format!("{} {{}}", as_json(TAIJI_DEFAULT_TOML));
        let trailing = Scenario::from_json(&two, "d").expect_err("two objects");
        assert_eq!(trailing.to_string(), "d: trailing characters");
    }
}
