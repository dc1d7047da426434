//! The scenario file of `dfacs simulate`: what to simulate, as TOML.
//!
//! A scenario names the parameters (partial overrides of the Taiji default,
//! the names of the `dfacs rhs` JSON), the initial state (offsets from the
//! nominal operating point), the integrator and its tolerances, the span
//! and output interval, the control law (a linear feedback, or a discrete
//! controller flown with its sensors and delays: the LQG designed on the
//! linear model, or one from a file; `crate::loop_spec`), the requirement
//! a closed-loop run is judged against, the disturbance models and seeded
//! noise.
//! [`Scenario::parse`] reads it strictly (unknown fields are errors that
//! name the line); [`Scenario::resolve`] checks the physics and builds what
//! the driver runs. The embedded default is `scenarios/taiji-default.toml`.

use core::fmt;
use core::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use dfacs_analysis::control::design::{Design, DesignError, Structure, design};
use dfacs_analysis::control::flight::{Flight, TelemetryLayout};
use dfacs_analysis::control::loop_model::{LoopError, SampledPlant, output_entries};
use dfacs_analysis::control::state_space::StateSpace;
use dfacs_analysis::linear::{LinearizeError, Reduction};
use dfacs_core::blocks::{self, Block, Kind};
use dfacs_core::error::Num;
use dfacs_core::inputs::{
    ConstantDisturbance, ControlLaw, DisturbanceModel, Disturbances, Feature, FeedbackTerm,
    LinearFeedback, SolarRadiationPressure, ZeroOrderHold,
};
use dfacs_core::integrate::{Adaptive, Method};
use dfacs_core::layout::names;
use dfacs_core::model::Model;
use dfacs_core::noise::HeldWhiteNoise;
use dfacs_core::params::Params;
use dfacs_core::rotation::{from_rotation_vector, mul};
use dfacs_core::simulate::{ControlInput, Integrator};
use dfacs_core::state::{NU, NW, NX, nominal, quaternion};
use dfacs_core::{Classified, Kind as ErrorKind};
use nalgebra::{Vector3, Vector4};
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

use crate::loop_spec::{
    ControllerSource, ControllerSpec, DesignSpec, Judged, LoopSpec, RequirementSpec, SensorSpec,
};
use crate::named::{DisturbanceBlocks, InputBlocks, NamedBlocks, StateBlocks};
use crate::params::{ParamsJson, ParamsOverride};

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

/// How far an initial quaternion offset (`dq_*`) may be from unit length.
pub const OFFSET_QUATERNION_TOLERANCE: f64 = 1e-9;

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
    pub housing: Housing,
    #[serde(default)]
    pub limits: Limits,
    #[serde(default)]
    pub plots: PlotSpec,
}

/// `[limits]`: bounds on a run's memory and work, checked before it
/// starts; a scenario that needs more raises them here.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// Most output rows: the history is held in memory (8 bytes a value:
    /// t, x, u, w, 672 bytes, and a flown controller's telemetry, 816 more
    /// for the shipped LQG) and written as CSV and `.npz` (about four
    /// times as much).
    pub output_rows: f64,
    /// Most integrator steps: RK4's span / step, an adaptive run's span /
    /// max_step and one per control sample; also the adaptive methods'
    /// step budget over the whole run.
    pub steps: f64,
    /// Most control samples (span / sample period).
    pub control_samples: f64,
    /// Most bytes of `dfacs simulate --per-sample`'s log in memory (and
    /// about as many in `samples.npz`).
    pub per_sample_bytes: f64,
}

impl Default for Limits {
    /// Room for every shipped scenario (the closed-loop day takes 864,000
    /// samples and about as many steps): a history of at most 1.5 GB with
    /// the shipped LQG's telemetry, and minutes of work at the model's speed.
    fn default() -> Self {
        Limits {
            output_rows: 1e6,
            steps: 2e7,
            control_samples: 1e7,
            per_sample_bytes: 1e9,
        }
    }
}

/// Offsets of the initial state from the nominal operating point
/// (docs/model.md section 8), in the state's frames and units, by block of
/// x: `r_M1 = [1e-6, 0, 0]`, `zeta1 = 1e-4`. An attitude takes a rotation
/// vector [rad] named after its small angles (`dtheta_s`, also spelt
/// `dth_s` as in the linear model), or a unit quaternion `dq_s`, applied in
/// the body frame after the nominal attitude (`q = q_nominal (x) dq`).
/// Angles (rotation vectors, the OA angles) are at most pi rad.
/// Names and sizes are checked while reading, so errors carry the line.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Initial {
    /// (name as given, what it sets, values) in file order.
    pub entries: Vec<(String, Offset, Vec<f64>)>,
}

/// What an entry of `[initial]` sets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Offset {
    /// Added to a block of x.
    Add(&'static Block),
    /// A rotation vector turning a quaternion block.
    Rotation(&'static Block),
    /// A unit quaternion turning a quaternion block.
    Quaternion(&'static Block),
}

/// The spelling of a quaternion block's rotation-vector offset: its small
/// angles' name with `dth_` written out as `dtheta_` (`dtheta_s`).
fn rotation_name(angles: &str) -> String {
    match angles.strip_prefix("dth_") {
        Some(rest) => format!("dtheta_{rest}"),
        None => angles.to_owned(),
    }
}

/// The block of x a state or feature name picks: `Add` for a block that is
/// not a quaternion, `Rotation` for a quaternion's small angles (`dth_s`,
/// `dtheta_s`), `Quaternion` for `d` and its name (`dq_s`, where `quaternion`
/// allows it).
fn state_entry(name: &str, quaternion: bool) -> Option<Offset> {
    blocks::X.iter().find_map(|b| match (b.kind, b.angles) {
        (Kind::Quaternion, Some(angles)) => {
            if name == angles || name == rotation_name(angles) {
                Some(Offset::Rotation(b))
            } else if quaternion && name.strip_prefix('d') == Some(b.name) {
                Some(Offset::Quaternion(b))
            } else {
                None
            }
        }
        _ => (name == b.name).then_some(Offset::Add(b)),
    })
}

/// The names `[initial]` takes, for messages.
fn initial_names() -> &'static [&'static str] {
    static NAMES: OnceLock<Vec<&'static str>> = OnceLock::new();
    NAMES.get_or_init(|| {
        let mut names = Vec::new();
        for b in &blocks::X {
            match (b.kind, b.angles) {
                (Kind::Quaternion, Some(angles)) => {
                    names.push(&*Box::leak(rotation_name(angles).into_boxed_str()));
                    names.push(&*Box::leak(format!("d{}", b.name).into_boxed_str()));
                }
                _ => names.push(b.name),
            }
        }
        names
    })
}

/// One `[initial]` value, checked against what it sets.
struct InitialValue(Offset);

impl<'de> de::DeserializeSeed<'de> for InitialValue {
    type Value = Vec<f64>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Vec<f64>, D::Error> {
        match self.0 {
            Offset::Add(b) if b.len == 1 => f64::deserialize(d).map(|v| vec![v]),
            Offset::Add(b) => {
                let values = Vec::<f64>::deserialize(d)?;
                if values.len() == b.len {
                    Ok(values)
                } else {
                    Err(de::Error::invalid_length(
                        values.len(),
                        &&*format!("{} entries", b.len),
                    ))
                }
            }
            Offset::Rotation(_) => <[f64; 3]>::deserialize(d).map(|v| v.to_vec()),
            Offset::Quaternion(_) => <[f64; 4]>::deserialize(d).map(|v| v.to_vec()),
        }
    }
}

/// A key of `[initial]`, refused while it is read so that the error
/// carries the key's position.
struct InitialKey;

impl<'de> de::DeserializeSeed<'de> for InitialKey {
    type Value = (String, Offset);
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        let key = String::deserialize(d)?;
        match state_entry(&key, true) {
            Some(offset) => Ok((key, offset)),
            None => Err(de::Error::unknown_field(&key, initial_names())),
        }
    }
}

impl<'de> Deserialize<'de> for Initial {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Initial;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table of offsets by block of x")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Initial, A::Error> {
                let mut entries: Vec<(String, Offset, Vec<f64>)> = Vec::new();
                while let Some((key, offset)) = map.next_key_seed(InitialKey)? {
                    if entries.iter().any(|(k, _, _)| *k == key) {
                        return Err(de::Error::custom(format!("duplicate field `{key}`")));
                    }
                    let values = map.next_value_seed(InitialValue(offset))?;
                    entries.push((key, offset, values));
                }
                Ok(Initial { entries })
            }
        }
        d.deserialize_map(V)
    }
}

impl Serialize for Initial {
    fn serialize<Z: Serializer>(&self, s: Z) -> Result<Z::Ok, Z::Error> {
        let mut map = s.serialize_map(Some(self.entries.len()))?;
        for (key, _, values) in &self.entries {
            match values.as_slice() {
                [one] => map.serialize_entry(key, one)?,
                _ => map.serialize_entry(key, values)?,
            }
        }
        map.end()
    }
}

/// Which integrator runs the scenario.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MethodName {
    /// Classic RK4 with a fixed step.
    Rk4,
    /// Dormand-Prince 5(4), adaptive.
    #[default]
    Dopri5,
    /// Dormand-Prince 8(5,3), adaptive.
    Dop853,
}

/// `[integrator]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSpec {
    #[serde(default)]
    pub method: MethodName,
    /// RK4: the largest step [s]. Steps are equal between consecutive
    /// output and sample instants.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    /// Adaptive: relative tolerance (default [`DEFAULT_RTOL`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// Adaptive: absolute tolerance per state block, in the block's unit
    /// (defaults in [`default_atol`]).
    #[serde(default, skip_serializing_if = "NamedBlocks::is_empty")]
    pub atol: NamedBlocks<StateBlocks>,
    /// Adaptive: the largest step [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_step: Option<f64>,
}

/// Default relative tolerance of the adaptive methods.
pub const DEFAULT_RTOL: f64 = 1e-10;

/// Default absolute tolerance of a state block, in its unit: far below the
/// scale of each block (positions of 1.7e9 m, test-mass offsets of
/// micrometres, angles of microradians); `None` for a block the defaults do
/// not know (a scenario must then give it).
pub fn default_atol(block: &Block) -> Option<f64> {
    if block.kind == Kind::Quaternion {
        return Some(1e-12);
    }
    Some(match blocks::key(block) {
        "r_s" => 1e-3,
        "v_s" => 1e-9,
        "r_M" | "zeta" => 1e-12,
        "w_s" | "v_M" | "w_M" | "dzeta" => 1e-15,
        _ => return None,
    })
}

/// `[control]`: `u = u0 + sum of feedback terms`, sampled every
/// `sample_period` and held (zero-order hold), or evaluated continuously
/// without one.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_period: Option<f64>,
    /// Constant part, by block of u (`F_T`, `M_T`, `F_E1`, ..., `tau_2`).
    #[serde(default, skip_serializing_if = "NamedBlocks::is_empty")]
    pub u0: NamedBlocks<InputBlocks>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub feedback: Vec<FeedbackSpec>,
}

/// `[[control.feedback]]`: `u[input] += gain * (state - nominal)`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FeedbackSpec {
    /// A block of u.
    pub input: String,
    /// A non-quaternion block of x, or an attitude error `dtheta_s`,
    /// `dtheta_M1`, `dtheta_M2` (small angles from the nominal attitude).
    pub state: String,
    /// Full gain, one row per entry of `input`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gain: Option<Vec<Vec<f64>>>,
    /// Diagonal gain, when `input` and `state` have the same size.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diagonal: Option<Vec<f64>>,
}

/// `[noise]`: white noise of one-sided ASD per entry, drawn at each
/// control sample and held over it.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Seed of the ChaCha8 generator: equal seeds give equal runs.
    pub seed: u64,
    /// Actuator noise added to u, by block [unit of u / sqrt(Hz)].
    #[serde(default, skip_serializing_if = "NamedBlocks::is_empty")]
    pub u: NamedBlocks<InputBlocks>,
    /// External noise added to w, by block [unit of w / sqrt(Hz)].
    #[serde(default, skip_serializing_if = "NamedBlocks::is_empty")]
    pub w: NamedBlocks<DisturbanceBlocks>,
}

impl NoiseSpec {
    /// The one-sided ASD on each entry of u and of w, zero where none.
    pub fn asd(&self) -> ([f64; NU], [f64; NW]) {
        (self.u.flat(), self.w.flat())
    }
}

/// `[[disturbance]]`, by `type`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum DisturbanceSpec {
    /// A constant w, by block (`F_DS`, `M_DS`, `F_DM1`, ..., `tau_D2`).
    Constant { w: NamedBlocks<DisturbanceBlocks> },
    /// Solar radiation pressure on a Sun-facing panel.
    Srp {
        /// Panel area [m^2].
        area: f64,
        /// Specular reflectivity [0, 1].
        reflectivity: f64,
        /// Centre of pressure from the spacecraft CoM, SRF [m].
        #[serde(default)]
        centre_of_pressure: [f64; 3],
    },
}

/// `[housing]`: the test-mass gaps, for the warning when a test mass
/// leaves its housing (the model has no contact).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Housing {
    /// Gap between a centred test mass and its electrode housing along the
    /// ORF axes x, y, z [m].
    pub gap: [f64; 3],
}

impl Default for Housing {
    /// LPF: 4.0 mm along x; 2.9 mm, the smaller of the y/z values (docs/parameters.md).
    fn default() -> Self {
        Housing {
            gap: [4.0e-3, 2.9e-3, 2.9e-3],
        }
    }
}

/// Narrowest and widest figure [px].
pub const FIGURE_PIXELS: core::ops::RangeInclusive<u32> = 320..=8000;

/// `[plots]`: which figures a run draws, over which time window, at what
/// size, and how much of the start the y autoscale leaves out.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    /// The figures' stems (`crate::plots::figure_names`); all when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub figures: Option<Vec<String>>,
    /// `[t0, t1]` [s] drawn, within the span; the whole span when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<[f64; 2]>,
    /// Every figure's size [px]; each figure's own when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<u32>,
    /// Time [s] before which samples are left out of the y autoscale;
    /// found from each panel's data when absent (`crate::plots`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle: Option<f64>,
}

impl PlotSpec {
    fn check(&self, span: f64) -> Result<(), FieldError> {
        let bad = |field: &str, message: String| Err((format!("plots.{field}"), message));
        let known = crate::plots::figure_names();
        for (i, name) in self.figures.iter().flatten().enumerate() {
            if !known.contains(name) {
                return bad(
                    &format!("figures[{i}]"),
                    format!("unknown figure {name:?}; known: {}", known.join(", ")),
                );
            }
        }
        if let Some([t0, t1]) = self.window {
            finite("plots.window", &[t0, t1])?;
            if !(0.0 <= t0 && t0 < t1 && t1 <= span) {
                return bad(
                    "window",
                    format!(
                        "must be [t0, t1] with 0 <= t0 < t1 <= the span ({} s), got [{}, {}]",
                        Num(span),
                        Num(t0),
                        Num(t1)
                    ),
                );
            }
        }
        for (field, pixels) in [("width", self.width), ("height", self.height)] {
            if let Some(p) = pixels.filter(|p| !FIGURE_PIXELS.contains(p)) {
                return bad(
                    field,
                    format!(
                        "must be {} to {} pixels, got {p}",
                        FIGURE_PIXELS.start(),
                        FIGURE_PIXELS.end()
                    ),
                );
            }
        }
        if let Some(s) = self.settle.filter(|s| !(*s >= 0.0 && *s < span)) {
            return bad(
                "settle",
                format!(
                    "must be at least 0 and below the span ({} s), got {}",
                    Num(span),
                    Num(s)
                ),
            );
        }
        Ok(())
    }
}

/// Why a scenario is refused. `Display` gives `ORIGIN[:LINE:COL]: FIELD: RULE`.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The file (or "embedded default").
    pub origin: String,
    /// 1-based line and column, for errors found while reading.
    pub position: Option<(usize, usize)>,
    /// The field's path, e.g. `initial.dq_s` or `disturbance[0].area`.
    pub field: String,
    /// What is wrong: the rule it breaks, and the value.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        if let Some((line, col)) = self.position {
            write!(f, ":{line}:{col}")?;
        }
        if self.field.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": {}: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for ScenarioError {}

/// 1-based line and column of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// The scenario as resolved: everything the run used, for `run.json`, and
/// the models the driver runs.
#[derive(Serialize)]
pub struct Resolved {
    pub name: String,
    pub span: f64,
    pub output_interval: f64,
    /// All parameters, the overrides applied.
    #[serde(serialize_with = "params_json")]
    pub params: Params<f64>,
    /// The offsets as given.
    pub initial: Initial,
    /// The initial state x(0) (layout of docs/model.md section 4).
    pub x0: Vec<f64>,
    /// The integrator with every default filled in.
    pub integrator: IntegratorSpec,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control: Option<ControlSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub controller: Option<ControllerSpec>,
    #[serde(rename = "sensor", skip_serializing_if = "Vec::is_empty")]
    pub sensors: Vec<SensorSpec>,
    /// All parameters of the LQG's design model, where `[design]` gives any.
    #[serde(
        skip_serializing_if = "Option::is_none",
        serialize_with = "design_params_json"
    )]
    pub design_params: Option<Params<f64>>,
    /// The requirement, defaults filled in (a `[controller]` run's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub requirement: Option<RequirementSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseSpec>,
    pub disturbances: Vec<DisturbanceSpec>,
    pub housing: Housing,
    pub limits: Limits,
    pub plots: PlotSpec,
    /// Settings given but not used, and similar notes for the user.
    pub notes: Vec<String>,
}

fn params_json<S: Serializer>(p: &Params<f64>, s: S) -> Result<S::Ok, S::Error> {
    ParamsJson(p).serialize(s)
}

fn design_params_json<S: Serializer>(p: &Option<Params<f64>>, s: S) -> Result<S::Ok, S::Error> {
    p.as_ref().map(ParamsJson).serialize(s)
}

/// The control law a scenario asks for.
pub enum Law {
    /// u = 0.
    None,
    /// `[control]`: a linear feedback, sampled every `period` or continuous.
    Feedback {
        law: Box<LinearFeedback>,
        period: Option<f64>,
    },
    /// `[controller]`: a discrete controller flown with its sensors (the
    /// LQG to be designed on the linear model before the run).
    Loop(Box<LoopSpec>),
}

/// The loop as flown, for what the run records of it.
pub struct FlownLoop {
    pub spec: LoopSpec,
    /// The LQG's design, where the controller is the built-in one.
    pub design: Option<Design>,
    /// The controller flown and each output's authority.
    pub controller: StateSpace,
    pub limits: Vec<f64>,
    /// What the flown law's telemetry holds.
    pub telemetry: TelemetryLayout,
    /// The truth's sampled plant, its inputs the controller's outputs.
    pub plant: SampledPlant,
}

/// Why a scenario's loop cannot be flown.
#[derive(Clone, Debug, PartialEq)]
pub enum ControlError {
    Design(DesignError),
    Loop(LoopError),
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControlError::Design(e) => e.fmt(f),
            ControlError::Loop(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for ControlError {}

impl Classified for ControlError {
    /// A design's own kind (a setting refused is input, a Riccati equation
    /// without solution a failure); a loop the controller cannot close is
    /// input, but for an eigenvalue iteration that did not converge.
    fn kind(&self) -> ErrorKind {
        match self {
            ControlError::Design(e) => e.kind(),
            ControlError::Loop(LoopError::Eigen) => ErrorKind::Failure,
            ControlError::Loop(_) => ErrorKind::Input,
        }
    }
}

impl Law {
    /// What the driver flies, and the loop behind a `[controller]` (an LQG
    /// designed here on the linear model at the design parameters); the
    /// truth is `params`.
    pub fn into_control(
        self,
        params: &Params<f64>,
    ) -> Result<(ControlInput, Option<FlownLoop>), ControlError> {
        Ok(match self {
            Law::None => (ControlInput::None, None),
            Law::Feedback {
                law,
                period: Some(period),
            } => (
                ControlInput::Sampled(ZeroOrderHold::new(law as Box<dyn ControlLaw>, period)),
                None,
            ),
            Law::Feedback { law, period: None } => (ControlInput::Continuous(law), None),
            Law::Loop(spec) => {
                let (design, controller, limits) = match &spec.source {
                    ControllerSource::Lqg(lqg) => {
                        let d = design(
                            &spec.design_params,
                            lqg,
                            &spec.sensors,
                            spec.computation_delay,
                        )
                        .map_err(ControlError::Design)?;
                        let limits = d
                            .structure
                            .inputs
                            .iter()
                            .map(|i| lqg.limit(i.actuator))
                            .collect();
                        let controller = d.controller.clone();
                        (Some(d), controller, limits)
                    }
                    ControllerSource::File {
                        controller, limits, ..
                    } => (None, (**controller).clone(), limits.clone()),
                };
                let structure = Structure::of(params);
                let inputs = output_entries(&controller).map_err(ControlError::Loop)?;
                let plant = SampledPlant::new(
                    params,
                    &structure,
                    &inputs,
                    &spec.sensors,
                    spec.computation_delay,
                    controller.ts,
                )
                .map_err(ControlError::Design)?;
                let reduction = Reduction::at(&nominal(params).to_flat()).map_err(|e| {
                    ControlError::Design(DesignError::Linearize(LinearizeError::Reduction(e)))
                })?;
                let flight = Flight::new(
                    controller.clone(),
                    &spec.sensors,
                    reduction,
                    limits.clone(),
                    spec.computation_delay,
                )
                .map_err(ControlError::Loop)?;
                let telemetry = flight.layout().clone();
                let law = Box::new(flight) as Box<dyn ControlLaw>;
                let period = controller.ts;
                (
                    ControlInput::Sampled(ZeroOrderHold::new(law, period)),
                    Some(FlownLoop {
                        spec: *spec,
                        design,
                        controller,
                        limits,
                        telemetry,
                        plant,
                    }),
                )
            }
        })
    }

    /// The sample period of a sampled law.
    pub fn period(&self) -> Option<f64> {
        match self {
            Law::None | Law::Feedback { period: None, .. } => None,
            Law::Feedback { period, .. } => *period,
            Law::Loop(spec) => Some(spec.period),
        }
    }
}

/// The driver's inputs built from a scenario.
pub struct RunInputs {
    pub integrator: Integrator,
    pub x0: [f64; NX],
    pub law: Law,
    pub noise: Option<HeldWhiteNoise>,
    pub disturbances: Disturbances,
    /// A `[controller]` run's requirement.
    pub judged: Option<Judged>,
}

impl Scenario {
    /// Reads a scenario from TOML text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        let fail = |e: toml::de::Error, field: String| ScenarioError {
            origin: origin.to_owned(),
            position: e.span().map(|s| line_col(text, s.start)),
            field,
            message: e.message().trim_end().to_owned(),
        };
        let de = toml::Deserializer::parse(text).map_err(|e| fail(e, String::new()))?;
        serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let field = if path == "." { String::new() } else { path };
            fail(e.into_inner(), field)
        })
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
    /// an LQG controller is left to design ([`Law::into_control`]). Files
    /// the scenario names are found from `folder`.
    pub fn resolve(
        &self,
        origin: &str,
        folder: &Path,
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
                    "gives {rows:.2e} output rows ({:.1} GB of history in memory, about {:.1} GB \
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
        for (axis, g) in crate::AXES.iter().zip(self.housing.gap) {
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

/// A field error before the origin is known: (field, message).
pub(crate) type FieldError = (String, String);

pub(crate) fn positive(v: f64) -> Result<(), String> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(format!("must be positive and finite, got {}", Num(v)))
    }
}

fn finite(field: &str, values: &[f64]) -> Result<(), FieldError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(k) if values.len() == 1 => Err((
            field.to_owned(),
            format!("not a finite number ({})", values[k]),
        )),
        Some(k) => Err((
            format!("{field}[{k}]"),
            format!("not a finite number ({})", values[k]),
        )),
        None => Ok(()),
    }
}

impl Limits {
    fn check(&self) -> Result<(), FieldError> {
        for (name, v) in [
            ("output_rows", self.output_rows),
            ("steps", self.steps),
            ("control_samples", self.control_samples),
            ("per_sample_bytes", self.per_sample_bytes),
        ] {
            positive(v).map_err(|m| (format!("limits.{name}"), m))?;
        }
        Ok(())
    }
}

/// The first non-finite entry of `values`, by its name in `names`.
fn non_finite(values: &[f64], names: &[&str]) -> Option<String> {
    values
        .iter()
        .position(|v| !v.is_finite())
        .map(|i| dfacs_core::blocks::entry_name(names, i))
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

impl Initial {
    /// The nominal state of `params` with the offsets applied.
    fn state(&self, params: &Params<f64>) -> Result<[f64; NX], FieldError> {
        let mut x = nominal(params).to_flat();
        for (k, (key, offset, values)) in self.entries.iter().enumerate() {
            let field = format!("initial.{key}");
            finite(&field, values)?;
            match offset {
                Offset::Add(block) => {
                    for (slot, v) in blocks::entries_mut(&mut x, block).iter_mut().zip(values) {
                        *slot += v;
                    }
                }
                Offset::Rotation(block) | Offset::Quaternion(block) => {
                    let turns_it = |o: &Offset| match o {
                        Offset::Rotation(b) | Offset::Quaternion(b) => b.name == block.name,
                        Offset::Add(_) => false,
                    };
                    if self.entries.iter().take(k).any(|(_, o, _)| turns_it(o)) {
                        // Named at the quaternion spelling, whatever the
                        // order the file's table is read in.
                        let rotation = block.angles.map_or(String::new(), rotation_name);
                        let quaternion = format!("d{}", block.name);
                        return Err((
                            format!("initial.{quaternion}"),
                            format!("give at most one of {rotation} and {quaternion}"),
                        ));
                    }
                    let dq = match offset {
                        Offset::Rotation(_) => {
                            from_rotation_vector(&Vector3::from_column_slice(values))
                        }
                        _ => {
                            let q = Vector4::from_column_slice(values);
                            let norm = q.norm();
                            if (norm - 1.0).abs() > OFFSET_QUATERNION_TOLERANCE {
                                return Err((
                                    field,
                                    format!(
                                        "must be a unit quaternion (| |q| - 1 | <= \
                                         {OFFSET_QUATERNION_TOLERANCE:e}), got |q| = {}",
                                        Num(norm)
                                    ),
                                ));
                            }
                            q
                        }
                    };
                    let slot = blocks::entries_mut(&mut x, block);
                    let q0 = quaternion(<[f64; 4]>::try_from(&*slot).unwrap_or([f64::NAN; 4]));
                    for (s, v) in slot.iter_mut().zip(mul(&q0, &dq).iter()) {
                        *s = *v;
                    }
                }
            }
            let (Offset::Add(block) | Offset::Rotation(block) | Offset::Quaternion(block)) = offset;
            let turn = match offset {
                Offset::Rotation(_) => Vector3::from_column_slice(values).norm(),
                Offset::Add(b) if b.unit == "rad" => blocks::entries(&x, b)
                    .iter()
                    .fold(0.0, |m: f64, v| m.max(v.abs())),
                _ => 0.0,
            };
            if turn > core::f64::consts::PI {
                return Err((
                    field,
                    format!(
                        "an angle of at most pi rad is admitted (a larger turn is a smaller \
                         one, or beyond what a flexure joint turns), got {} rad",
                        Num(turn)
                    ),
                ));
            }
            if blocks::entries(&x, block).iter().any(|v| !v.is_finite()) {
                return Err((
                    field,
                    format!("gives a non-finite {}: the offset is too large", block.name),
                ));
            }
        }
        Ok(x)
    }
}

impl IntegratorSpec {
    /// The spec with its defaults filled in, and the driver's integrator.
    fn build(
        &self,
        limits: &Limits,
        notes: &mut Vec<String>,
    ) -> Result<(IntegratorSpec, Integrator), FieldError> {
        let field = |f: &str| format!("integrator.{f}");
        if self.method == MethodName::Rk4 {
            let Some(step) = self.step else {
                return Err((field("step"), "required with method = \"rk4\"".into()));
            };
            positive(step).map_err(|m| (field("step"), m))?;
            for (name, given) in [
                ("rtol", self.rtol.is_some()),
                ("atol", !self.atol.is_empty()),
                ("max_step", self.max_step.is_some()),
            ] {
                if given {
                    notes.push(format!("integrator.{name} is not used by rk4"));
                }
            }
            let spec = IntegratorSpec {
                method: MethodName::Rk4,
                step: Some(step),
                rtol: None,
                atol: NamedBlocks::default(),
                max_step: None,
            };
            return Ok((spec, Integrator::Rk4 { step }));
        }
        if self.step.is_some() {
            notes.push(
                "integrator.step is used by rk4 only; adaptive methods choose their steps".into(),
            );
        }
        let rtol = self.rtol.unwrap_or(DEFAULT_RTOL);
        positive(rtol).map_err(|m| (field("rtol"), m))?;
        let mut atol_blocks = NamedBlocks::<StateBlocks>::default();
        for block in &blocks::X {
            let name = field(&format!("atol.{}", block.name));
            let value = match self.atol.get(block.name) {
                Some(v) => v.first().copied().unwrap_or(f64::NAN),
                None => default_atol(block).ok_or_else(|| {
                    (
                        name.clone(),
                        "has no default for this block: give one".to_owned(),
                    )
                })?,
            };
            positive(value).map_err(|m| (name, m))?;
            atol_blocks.entries.push((*block, vec![value; block.len]));
        }
        let mut settings = Adaptive::new(rtol, atol_blocks.flat());
        if let Some(h) = self.max_step {
            positive(h).map_err(|m| (field("max_step"), m))?;
            if h < settings.min_step {
                return Err((
                    field("max_step"),
                    format!(
                        "must be at least the step floor {} s, got {} s",
                        Num(settings.min_step),
                        Num(h)
                    ),
                ));
            }
            settings.max_step = h;
        }
        // The limit is a positive finite count.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let budget = limits.steps as u64;
        settings.max_steps = budget;
        let method = match self.method {
            MethodName::Dop853 => Method::Dop853,
            _ => Method::DormandPrince5,
        };
        let spec = IntegratorSpec {
            method: self.method,
            step: None,
            rtol: Some(rtol),
            atol: atol_blocks,
            max_step: self.max_step,
        };
        Ok((
            spec,
            Integrator::Adaptive {
                method,
                settings: Box::new(settings),
            },
        ))
    }
}

/// A state feature by name: a non-quaternion block of x, or the small-angle
/// attitude error of a quaternion block (`dtheta_s`, also spelt `dth_s`).
fn state_feature(name: &str) -> Option<Feature> {
    match state_entry(name, false)? {
        Offset::Add(block) => Some(Feature::Offset(blocks::range(block))),
        Offset::Rotation(block) => Some(Feature::Attitude { at: block.start }),
        Offset::Quaternion(_) => None,
    }
}

/// Names a [`FeedbackSpec::state`] may take, for messages.
fn state_feature_names() -> String {
    let names: Vec<String> = blocks::X
        .iter()
        .map(|b| match (b.kind, b.angles) {
            (Kind::Quaternion, Some(angles)) => rotation_name(angles),
            _ => b.name.to_owned(),
        })
        .collect();
    names.join(", ")
}

impl FeedbackSpec {
    fn build(&self, field: &str) -> Result<FeedbackTerm, FieldError> {
        let f = |name: &str| format!("{field}.{name}");
        let input: Range<usize> = blocks::named(&blocks::U, &self.input)
            .map(blocks::range)
            .map_err(|e| {
                (
                    f("input"),
                    format!(
                        "unknown input block `{}`, expected one of {}",
                        e.name,
                        e.expected.join(", ")
                    ),
                )
            })?;
        let feature = state_feature(&self.state).ok_or_else(|| {
            (
                f("state"),
                format!(
                    "unknown state `{}`, expected one of {}",
                    self.state,
                    state_feature_names()
                ),
            )
        })?;
        let (rows, cols) = (input.len(), feature.len());
        let shape = format!("{} from {}", self.input, self.state);
        let gain = match (&self.gain, &self.diagonal) {
            (Some(g), None) => {
                if g.len() != rows || g.iter().any(|r| r.len() != cols) {
                    return Err((
                        f("gain"),
                        format!("must be {rows} x {cols} ({shape}), as rows"),
                    ));
                }
                g.concat()
            }
            (None, Some(d)) => {
                if rows != cols || d.len() != rows {
                    return Err((
                        f("diagonal"),
                        format!(
                            "needs input and state of one size and {rows} entries ({shape}, {rows} x {cols})"
                        ),
                    ));
                }
                let mut g = vec![0.0; rows * cols];
                for (i, v) in d.iter().enumerate() {
                    g[i * cols + i] = *v;
                }
                g
            }
            _ => {
                return Err((
                    field.to_owned(),
                    "give exactly one of gain and diagonal".into(),
                ));
            }
        };
        finite(
            &f(if self.gain.is_some() {
                "gain"
            } else {
                "diagonal"
            }),
            &gain,
        )?;
        Ok(FeedbackTerm {
            input,
            feature,
            gain,
        })
    }
}

impl ControlSpec {
    fn build(&self, x_ref: &[f64; NX]) -> Result<(LinearFeedback, Option<f64>), FieldError> {
        if let Some(t) = self.sample_period {
            positive(t).map_err(|m| ("control.sample_period".to_owned(), m))?;
        }
        let u0: [f64; NU] = self.u0.flat();
        finite("control.u0", &u0)?;
        let terms = self
            .feedback
            .iter()
            .enumerate()
            .map(|(i, t)| t.build(&format!("control.feedback[{i}]")))
            .collect::<Result<_, _>>()?;
        let law = LinearFeedback {
            u0,
            x_ref: *x_ref,
            terms,
        };
        Ok((law, self.sample_period))
    }
}

impl DisturbanceSpec {
    fn build(&self) -> Result<Box<dyn DisturbanceModel>, FieldError> {
        match self {
            DisturbanceSpec::Constant { w } => {
                let w: [f64; NW] = w.flat();
                finite("w", &w)?;
                Ok(Box::new(ConstantDisturbance(w)))
            }
            DisturbanceSpec::Srp {
                area,
                reflectivity,
                centre_of_pressure,
            } => {
                if !(*area >= 0.0 && area.is_finite()) {
                    return Err((
                        "area".into(),
                        format!("must be non-negative and finite, got {}", Num(*area)),
                    ));
                }
                if !(0.0..=1.0).contains(reflectivity) {
                    return Err((
                        "reflectivity".into(),
                        format!("must be within [0, 1], got {}", Num(*reflectivity)),
                    ));
                }
                finite("centre_of_pressure", centre_of_pressure)?;
                Ok(Box::new(SolarRadiationPressure {
                    area: *area,
                    reflectivity: *reflectivity,
                    centre_of_pressure: *centre_of_pressure,
                }))
            }
        }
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
