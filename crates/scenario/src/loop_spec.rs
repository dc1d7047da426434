//! The scenario's closed-loop tables: `[[sensor]]` (what the controller
//! measures), `[controller]` (the built-in LQG, or any discrete controller
//! from a file) and `[design]` (the parameters the LQG is designed on,
//! over the truth's `[params]`). Each is read strictly; [`LoopSpec::build`]
//! checks the values and names the field of any it refuses.

use std::path::{Path, PathBuf};

use dfacs_analysis::compliance::{ComplianceError, Curve, Requirement};
use dfacs_analysis::control::design::{
    Bandwidths, DesignError, Limits as LqgLimits, LqgSpec, Structure,
};
use dfacs_analysis::control::loop_model::{MAX_COMPUTATION_DELAY, output_entries};
use dfacs_analysis::control::sensors::{Sensor, Sensors, entries_named};
use dfacs_analysis::control::state_space::StateSpace;
use dfacs_core::error::{Echo, Num};
use dfacs_core::params::Params;
use dfacs_core::shaped_noise::{AsdTable, ShapedNoise};
use dfacs_core::state::{ASSEMBLIES, NU};
use serde::{Deserialize, Serialize};

use crate::controller_file::ReadController;
use crate::error::{AXES, FieldError, positive};
use crate::named::{InputBlocks, NamedBlocks};
use crate::params::ParamsOverride;

/// Most `[[sensor]]` tables.
pub const MAX_SENSORS: usize = 100;

/// A sensor's white-noise ASD: one for every entry, or one per entry.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Asd {
    /// One ASD for every entry read.
    All(f64),
    /// One ASD per entry read, in order.
    Each(Vec<f64>),
}

/// `[[sensor]]`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// The sensor's label in `controller.json`.
    pub name: String,
    /// Entries of the reduced state, by the linear model's output names
    /// (`r_M1_1`) or whole blocks (`r_M2`, `dth_s`).
    pub reads: Vec<String>,
    /// White noise [unit/sqrt(Hz)] per entry.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub asd: Option<Asd>,
    /// Coloured noise, the same for every entry: `[[frequency Hz, ASD], ...]`,
    /// log-log interpolated, realised by a shaping filter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub asd_table: Option<Vec<[f64; 2]>>,
    /// Sample period [s], an integer multiple of the controller's; the
    /// controller's without it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_period: Option<f64>,
    /// Controller samples between a reading and its use.
    #[serde(default)]
    pub delay: u32,
    /// Seed of the noise; the sensor's position in the list without it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

/// Which controller `[controller]` flies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The built-in LQG, designed on the linear model.
    #[default]
    Lqg,
    /// Any discrete controller, from a file.
    StateSpace,
}

/// `[controller]`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    #[serde(rename = "type", default)]
    /// `lqg` (the default) or `state-space`.
    pub kind: ControllerKind,
    /// Samples between a command's computation and its application (a
    /// file's own where it gives one and this does not; 0 without either).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub computation_delay: Option<u32>,
    /// LQG: the sample period [s] (a file's controller has its own `Ts`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_period: Option<f64>,
    /// LQG: estimator bandwidth over control bandwidth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator_ratio: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// LQG: the control bandwidth per loop [Hz].
    pub bandwidth: Option<Bandwidths>,
    /// LQG: authority per actuator kind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<LqgLimits>,
    /// State space: the file (`.npz`, `.json`, `.mat`), relative to the
    /// scenario's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// State space: names of the file's inputs and outputs, where the file
    /// has none (`.mat`) or to override them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input_names: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// State space: names of the file's outputs (commands), as `input_names`.
    pub output_names: Option<Vec<String>>,
    /// State space: authority per entry of u, by block, over the file's
    /// own `saturation` (without either: unlimited).
    #[serde(default, skip_serializing_if = "NamedBlocks::is_empty")]
    pub saturation: NamedBlocks<InputBlocks>,
}

/// `[design]` (`run.json` records the parameters it gives).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// Overrides over the truth's parameters: the model the LQG is designed on.
    #[serde(default)]
    pub params: ParamsOverride,
}

/// What `[controller]` resolves to.
#[derive(Clone, Debug)]
pub enum ControllerSource {
    /// The built-in LQG, to be designed with these settings.
    Lqg(LqgSpec),
    /// The file's controller (names in signal spelling) and each output's
    /// authority.
    File {
        /// The file: its name in the scenario, joined to the scenario's folder.
        path: PathBuf,
        /// The controller read from it.
        controller: Box<StateSpace>,
        /// Each output's authority (inf: unlimited).
        limits: Vec<f64>,
    },
}

/// The loop a scenario flies.
#[derive(Clone, Debug)]
pub struct LoopSpec {
    /// The controller flown: the LQG to design, or a file's.
    pub source: ControllerSource,
    /// What the controller measures.
    pub sensors: Sensors,
    /// Samples between a command's computation and its application.
    pub computation_delay: usize,
    /// The parameters the LQG is designed on.
    pub design_params: Params<f64>,
    /// The controller's sample period [s].
    pub period: f64,
}

/// `value` as a whole number of `period`s.
fn multiple_of(value: f64, period: f64) -> Result<u32, String> {
    positive(value)?;
    let k = (value / period).round();
    if k < 1.0 || (k * period - value).abs() > 1e-9 * value || k > f64::from(u32::MAX) {
        return Err(format!(
            "must be a whole number of controller periods ({} s), got {} s",
            Num(period),
            Num(value)
        ));
    }
    // Checked above to be a positive whole number within u32.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    Ok(k as u32)
}

impl SensorSpec {
    fn build(&self, index: usize, period: f64, field: &str) -> Result<Sensor, FieldError> {
        let f = |name: &str| format!("{field}.{name}");
        let mut reads = Vec::new();
        for (k, name) in self.reads.iter().enumerate() {
            let entries = entries_named(name).ok_or_else(|| {
                (
                    format!("{field}.reads[{k}]"),
                    format!(
                        "unknown entry `{}`: a reduced-state block (r_M1, dth_s, zeta1, ...) or \
                         one of its entries as the linear model names it (r_M1_1, dth_s_2)",
                        Echo(name)
                    ),
                )
            })?;
            reads.extend(entries);
        }
        let n = reads.len();
        let white: Vec<Option<f64>> = match &self.asd {
            None => vec![None; n],
            Some(Asd::All(a)) => vec![Some(*a); n],
            Some(Asd::Each(each)) if each.len() == n => each.iter().copied().map(Some).collect(),
            Some(Asd::Each(each)) => {
                return Err((
                    f("asd"),
                    format!("gives {} values for the {n} entries read", each.len()),
                ));
            }
        };
        let noise = match (&self.asd_table, self.asd.is_some()) {
            (Some(_), true) => {
                return Err((f("asd"), "give asd (white) or asd_table, not both".into()));
            }
            (Some(points), false) => {
                let table = AsdTable::new(points).map_err(|e| (f("asd_table"), e.to_string()))?;
                vec![Some(table); n]
            }
            (None, _) => white
                .iter()
                .enumerate()
                .map(|(k, a)| match a {
                    None => Ok(None),
                    Some(a) if *a == 0.0 => Ok(None),
                    Some(a) => AsdTable::new(&[[1.0, *a]]).map(Some).map_err(|_| {
                        (
                            if n == 1 {
                                f("asd")
                            } else {
                                format!("{field}.asd[{k}]")
                            },
                            format!("an ASD must be non-negative and finite, got {}", Num(*a)),
                        )
                    }),
                })
                .collect::<Result<_, _>>()?,
        };
        let every = match self.sample_period {
            None => 1,
            Some(t) => multiple_of(t, period).map_err(|m| (f("sample_period"), m))?,
        };
        // A table's points must lie below the sensor's Nyquist frequency.
        if let Some(Some(table)) = noise.first().filter(|_| self.asd_table.is_some()) {
            let rate = 1.0 / (period * f64::from(every));
            ShapedNoise::new(table, rate, 0).map_err(|e| (f("asd_table"), e.to_string()))?;
        }
        Ok(Sensor {
            label: self.name.clone(),
            reads,
            noise,
            every,
            delay: self.delay as usize,
            seed: self.seed.unwrap_or(index as u64),
        })
    }
}

/// Requires `given` absent for `kind`.
fn unused(given: bool, field: &str, kind: &str) -> Result<(), FieldError> {
    if given {
        Err((
            format!("controller.{field}"),
            format!("is not used by type = \"{kind}\""),
        ))
    } else {
        Ok(())
    }
}

impl ControllerSpec {
    /// The LQG spec or the file's controller (read by `read`), and the
    /// computation delay flown; `folder` is the scenario's. A setting of the
    /// scenario that overrides a different one of the file is noted in
    /// `notes`.
    fn source(
        &self,
        folder: &Path,
        read: ReadController<'_>,
        notes: &mut Vec<String>,
    ) -> Result<(ControllerSource, usize), FieldError> {
        let delay = self.computation_delay.map(|d| d as usize);
        let f = |name: &str| format!("controller.{name}");
        match self.kind {
            ControllerKind::Lqg => {
                unused(self.file.is_some(), "file", "lqg")?;
                unused(self.input_names.is_some(), "input_names", "lqg")?;
                unused(self.output_names.is_some(), "output_names", "lqg")?;
                unused(!self.saturation.is_empty(), "saturation", "lqg")?;
                let missing = |name: &str| (f(name), "required with type = \"lqg\"".to_owned());
                let spec = LqgSpec {
                    sample_period: self.sample_period.ok_or_else(|| missing("sample_period"))?,
                    bandwidth: self.bandwidth.clone().ok_or_else(|| missing("bandwidth"))?,
                    estimator_ratio: self
                        .estimator_ratio
                        .ok_or_else(|| missing("estimator_ratio"))?,
                    limits: self.limits.clone().ok_or_else(|| missing("limits"))?,
                };
                spec.check().map_err(|e| match e {
                    DesignError::Setting { field, value } => (
                        f(field),
                        format!("must be positive and finite, got {}", Num(value)),
                    ),
                    other => (f("type"), other.to_string()),
                })?;
                Ok((ControllerSource::Lqg(spec), delay.unwrap_or(0)))
            }
            ControllerKind::StateSpace => {
                for (given, name) in [
                    (self.sample_period.is_some(), "sample_period"),
                    (self.estimator_ratio.is_some(), "estimator_ratio"),
                    (self.bandwidth.is_some(), "bandwidth"),
                    (self.limits.is_some(), "limits"),
                ] {
                    unused(given, name, "state-space")?;
                }
                let file = self.file.as_ref().ok_or_else(|| {
                    (f("file"), "required with type = \"state-space\"".to_owned())
                })?;
                let path = folder.join(file);
                let read = read(&path).map_err(|e| {
                    let field = if e.variable.is_empty() {
                        f("file")
                    } else {
                        format!("controller.file: {}", e.variable)
                    };
                    (field, e.message)
                })?;
                let mut controller = read.controller;
                if let Some(names) = &self.input_names {
                    controller.inputs.clone_from(names);
                }
                if let Some(names) = &self.output_names {
                    controller.outputs.clone_from(names);
                }
                if !read.has_names && (self.input_names.is_none() || self.output_names.is_none()) {
                    return Err((
                        f("input_names"),
                        format!(
                            "{} has no names: give input_names and output_names",
                            Echo(file)
                        ),
                    ));
                }
                let controller = controller.with_signal_names();
                controller
                    .check()
                    .map_err(|e| (format!("controller.file: {}", e.field), e.message))?;
                let entries =
                    output_entries(&controller).map_err(|e| (f("output_names"), e.to_string()))?;
                // The scenario's authority where it names the block.
                let authority: [Option<f64>; NU] = {
                    let mut a = [None; NU];
                    let given: [f64; NU] = self.saturation.flat();
                    for (block, _) in &self.saturation.entries {
                        for i in dfacs_core::blocks::range(block) {
                            a[i] = Some(given[i]);
                        }
                    }
                    a
                };
                if let Some((k, v)) = authority
                    .iter()
                    .enumerate()
                    .find_map(|(k, v)| v.filter(|v| v.is_nan() || *v <= 0.0).map(|v| (k, v)))
                {
                    return Err((
                        f("saturation"),
                        format!(
                            "entry {}: an authority must be positive, got {}",
                            dfacs_core::blocks::entry_name(&dfacs_core::layout::names::U, k),
                            Num(v)
                        ),
                    ));
                }
                let mut overridden = Vec::new();
                let limits = entries
                    .iter()
                    .enumerate()
                    .map(|(j, &i)| {
                        let own = read.saturation.as_ref().and_then(|s| s.get(j).copied());
                        match (authority[i], own) {
                            (Some(given), Some(own)) => {
                                if given != own {
                                    overridden.push(format!(
                                        "{} ({} there, {} here)",
                                        controller.outputs.get(j).map_or("?", String::as_str),
                                        Num(own),
                                        Num(given)
                                    ));
                                }
                                given
                            }
                            (given, own) => given.or(own).unwrap_or(f64::INFINITY),
                        }
                    })
                    .collect();
                if !overridden.is_empty() {
                    notes.push(format!(
                        "controller.saturation overrides the saturation of {}: {}",
                        Echo(file),
                        overridden.join(", ")
                    ));
                }
                let delay = match (delay, read.computation_delay) {
                    (Some(given), Some(own)) => {
                        if given != own {
                            notes.push(format!(
                                "controller.computation_delay = {given} overrides the {own} \
                                 samples of {}",
                                Echo(file)
                            ));
                        }
                        given
                    }
                    (given, own) => given.or(own).unwrap_or(0),
                };
                Ok((
                    ControllerSource::File {
                        path,
                        controller: Box::new(controller),
                        limits,
                    },
                    delay,
                ))
            }
        }
    }
}

impl LoopSpec {
    /// Checks `[controller]`, `[[sensor]]` and `[design]` against each other
    /// and the truth's parameters; what is given but not used goes to
    /// `notes`. A controller file is read by `read`.
    pub fn build(
        controller: &ControllerSpec,
        sensors: &[SensorSpec],
        design: Option<&DesignSpec>,
        truth: &Params<f64>,
        folder: &Path,
        read: ReadController<'_>,
        notes: &mut Vec<String>,
    ) -> Result<Self, FieldError> {
        if sensors.len() > MAX_SENSORS {
            return Err((
                "sensor".to_owned(),
                format!(
                    "{} tables, more than the {MAX_SENSORS} a scenario may hold",
                    sensors.len()
                ),
            ));
        }
        let (source, computation_delay) = controller.source(folder, read, notes)?;
        let period = match &source {
            ControllerSource::Lqg(spec) => spec.sample_period,
            ControllerSource::File { controller, .. } => controller.ts,
        };
        if computation_delay > MAX_COMPUTATION_DELAY {
            return Err((
                "controller.computation_delay".to_owned(),
                format!("{computation_delay} samples, more than {MAX_COMPUTATION_DELAY}"),
            ));
        }
        let structure = Structure::of(truth);
        let sensors = if sensors.is_empty() {
            Sensors::exact(&structure)
        } else {
            Sensors(
                sensors
                    .iter()
                    .enumerate()
                    .map(|(i, s)| s.build(i, period, &format!("sensor[{i}]")))
                    .collect::<Result<_, _>>()?,
            )
        };
        sensors
            .check(&structure)
            .map_err(|(i, e)| (format!("sensor[{i}].{}", e.field), e.message))?;
        let design_params = match design {
            Some(d) => d
                .params
                .apply(truth)
                .map_err(|e| ("design.params".to_owned(), e.to_string()))?,
            None => *truth,
        };
        Ok(Self {
            source,
            sensors,
            computation_delay,
            design_params,
            period,
        })
    }
}

/// `[requirement]`: the curve (`level`, `f_low`, `f_high` of the shaped
/// form, or a `table`), its band, the test masses and axes it applies to,
/// and the level of the compliance rule. Without the table: the
/// LISA/Taiji test-mass acceleration noise on both test masses' x axes.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RequirementSpec {
    /// [Hz]
    pub band: [f64; 2],
    /// Shaped: `level sqrt(1 + (f_low/f)^2) sqrt(1 + (f/f_high)^4)`
    /// [m/s^2/sqrt(Hz)], corners [Hz].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The low corner [Hz] of the shaped form (none without it).
    pub f_low: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The high corner [Hz] of the shaped form (none without it).
    pub f_high: Option<f64>,
    /// `[[frequency Hz, ASD], ...]`, log-log interpolated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<Vec<[f64; 2]>>,
    /// 1-based.
    pub test_masses: Vec<usize>,
    /// `x`, `y`, `z` (ORF).
    pub axes: Vec<String>,
    /// The rule's family-wise false-fail probability per axis.
    #[serde(default = "default_alpha")]
    pub alpha: f64,
}

fn default_alpha() -> f64 {
    0.05
}

impl Default for RequirementSpec {
    fn default() -> Self {
        let Requirement { curve, band } = Requirement::tm_acceleration();
        let (level, f_low, f_high) = match curve {
            Curve::Shaped {
                level,
                f_low,
                f_high,
            } => (Some(level), Some(f_low), Some(f_high)),
            Curve::Table(_) => (None, None, None),
        };
        Self {
            band: [band.0, band.1],
            level,
            f_low,
            f_high,
            table: None,
            test_masses: vec![1, 2],
            axes: vec!["x".to_owned()],
            alpha: default_alpha(),
        }
    }
}

/// A requirement as judged: the curve and band, the (test mass, axis)
/// pairs, the level.
#[derive(Clone, Debug)]
pub struct Judged {
    /// The curve and its band.
    pub requirement: Requirement,
    /// (test mass, 1-based; axis, 0 to 2) pairs judged.
    pub axes: Vec<(usize, usize)>,
    /// The rule's family-wise false-fail probability per axis.
    pub alpha: f64,
}

impl RequirementSpec {
    /// The requirement as judged, each value checked; a refusal names the field.
    pub fn build(&self) -> Result<Judged, FieldError> {
        let f = |name: &str| format!("requirement.{name}");
        let curve = match (&self.table, self.level) {
            (Some(_), Some(_)) => {
                return Err((
                    f("table"),
                    "give table or level (the shaped form), not both".into(),
                ));
            }
            (Some(points), None) => {
                for (given, name) in [
                    (self.f_low.is_some(), "f_low"),
                    (self.f_high.is_some(), "f_high"),
                ] {
                    if given {
                        return Err((
                            f(name),
                            "belongs to the shaped form (level), not a table".into(),
                        ));
                    }
                }
                Curve::table(points).map_err(|e| (f("table"), e.to_string()))?
            }
            (None, Some(level)) => Curve::Shaped {
                level,
                f_low: self.f_low.unwrap_or(0.0),
                f_high: self.f_high.unwrap_or(f64::INFINITY),
            },
            (None, None) => {
                return Err((f("level"), "give level (the shaped form) or table".into()));
            }
        };
        let requirement = Requirement {
            curve,
            band: (self.band[0], self.band[1]),
        };
        requirement.validate().map_err(|e| match e {
            ComplianceError::Field { field, rule } => {
                (f(field.strip_prefix("curve.").unwrap_or(&field)), rule)
            }
            other => (f("band"), other.to_string()),
        })?;
        if !(self.alpha > 0.0 && self.alpha < 1.0) {
            return Err((
                f("alpha"),
                format!("must be within (0, 1), got {}", Num(self.alpha)),
            ));
        }
        if self.test_masses.is_empty() || self.axes.is_empty() {
            return Err((
                f("test_masses"),
                "name at least one test mass and one axis".into(),
            ));
        }
        let mut axes = Vec::new();
        for (i, &tm) in self.test_masses.iter().enumerate() {
            if !(1..=ASSEMBLIES).contains(&tm) {
                return Err((
                    format!("requirement.test_masses[{i}]"),
                    format!("the test masses are 1 to {ASSEMBLIES}, got {tm}"),
                ));
            }
            for (k, axis) in self.axes.iter().enumerate() {
                let a = AXES.iter().position(|x| x == axis).ok_or_else(|| {
                    (
                        format!("requirement.axes[{k}]"),
                        format!("an axis is x, y or z, got `{}`", Echo(axis)),
                    )
                })?;
                if axes.contains(&(tm, a)) {
                    return Err((f("axes"), format!("TM{tm} {axis} is named twice")));
                }
                axes.push((tm, a));
            }
        }
        Ok(Judged {
            requirement,
            axes,
            alpha: self.alpha,
        })
    }
}
