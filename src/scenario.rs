//! The scenario file of `dfacs simulate`: what to simulate, as TOML.
//!
//! A scenario names the parameters (partial overrides of the Taiji default,
//! the names of the `dfacs rhs` JSON), the initial state (offsets from the
//! nominal operating point), the integrator and its tolerances, the span
//! and output interval, the control law (a linear feedback, or the LQG
//! controller designed on the linear model), the disturbance models and
//! seeded noise.
//! [`Scenario::parse`] reads it strictly (unknown fields are errors that
//! name the line); [`Scenario::resolve`] checks the physics and builds what
//! the driver runs. The embedded default is `scenarios/taiji-default.toml`.

use core::fmt;
use core::marker::PhantomData;
use core::ops::Range;

use dfacs_layout::blocks::{self, Block};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

use crate::control::design::{Design, LqgSpec, design};
use crate::control::lqg::Lqg;
use crate::inputs::{
    ConstantDisturbance, ControlLaw, Disturbances, Feature, FeedbackTerm, LinearFeedback,
    SolarRadiationPressure,
};
use crate::integrate::{Adaptive, Method};
use crate::noise::HeldWhiteNoise;
use crate::params::{Params, ParamsOverride};
use crate::simulate::Integrator;
use crate::state::{NU, NW, NX, State};

/// The embedded default scenario, as `dfacs scenario --print-default` writes it.
pub const TAIJI_DEFAULT_TOML: &str = include_str!("../scenarios/taiji-default.toml");

/// Most output rows a run may ask for (the history is held in memory).
pub const MAX_OUTPUT_ROWS: f64 = 1e7;

/// Most control samples of an LQG run (each is logged for the spectra,
/// 24 bytes).
pub const MAX_LOGGED_SAMPLES: f64 = 1e7;

/// How far a quaternion offset may be from unit length.
pub const UNIT_TOLERANCE: f64 = 1e-9;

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
    /// The LQG controller designed on the linear model, instead of `[control]`.
    #[serde(default)]
    pub controller: Option<LqgSpec>,
    /// Seeded white noise held with the controller's samples.
    #[serde(default)]
    pub noise: Option<NoiseSpec>,
    /// Disturbance models; their inputs add up.
    #[serde(default, rename = "disturbance")]
    pub disturbances: Vec<DisturbanceSpec>,
    #[serde(default)]
    pub housing: Housing,
}

/// Offsets of the initial state from the nominal operating point
/// (docs/model.md section 8), in the state's frames and units. Attitudes take a
/// rotation vector `dtheta_*` [rad] or a unit quaternion `dq_*`, applied in
/// the body frame after the nominal attitude (`q = q_nominal (x) dq`).
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub r_s: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v_s: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dtheta_s: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dq_s: Option<[f64; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub w_s: Option<[f64; 3]>,
    #[serde(rename = "r_M1", skip_serializing_if = "Option::is_none")]
    pub r_m1: Option<[f64; 3]>,
    #[serde(rename = "v_M1", skip_serializing_if = "Option::is_none")]
    pub v_m1: Option<[f64; 3]>,
    #[serde(rename = "dtheta_M1", skip_serializing_if = "Option::is_none")]
    pub dtheta_m1: Option<[f64; 3]>,
    #[serde(rename = "dq_M1", skip_serializing_if = "Option::is_none")]
    pub dq_m1: Option<[f64; 4]>,
    #[serde(rename = "w_M1", skip_serializing_if = "Option::is_none")]
    pub w_m1: Option<[f64; 3]>,
    #[serde(rename = "r_M2", skip_serializing_if = "Option::is_none")]
    pub r_m2: Option<[f64; 3]>,
    #[serde(rename = "v_M2", skip_serializing_if = "Option::is_none")]
    pub v_m2: Option<[f64; 3]>,
    #[serde(rename = "dtheta_M2", skip_serializing_if = "Option::is_none")]
    pub dtheta_m2: Option<[f64; 3]>,
    #[serde(rename = "dq_M2", skip_serializing_if = "Option::is_none")]
    pub dq_m2: Option<[f64; 4]>,
    #[serde(rename = "w_M2", skip_serializing_if = "Option::is_none")]
    pub w_m2: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zeta1: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dzeta1: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zeta2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dzeta2: Option<f64>,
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

/// Default absolute tolerance of state block `name`, in its unit: far below
/// the scale of each block (positions of 1.7e9 m, test-mass offsets of
/// micrometres, angles of microradians).
pub fn default_atol(name: &str) -> f64 {
    match name {
        "r_s" => 1e-3,
        "v_s" => 1e-9,
        "r_M1" | "r_M2" | "q_s" | "q_M1" | "q_M2" | "zeta1" | "zeta2" => 1e-12,
        _ => 1e-15,
    }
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

/// The blocks a [`NamedBlocks`] map may name.
pub trait BlockSet {
    /// The blocks, in layout order.
    const BLOCKS: &'static [Block];
    /// Their names, for "expected one of" messages.
    const NAMES: &'static [&'static str];
    /// Whether each block takes one number for all its entries (tolerances).
    const SCALAR: bool;
}

const fn block_names<const N: usize>(list: &[Block; N]) -> [&'static str; N] {
    let mut out = [""; N];
    let mut i = 0;
    while i < N {
        out[i] = list[i].name;
        i += 1;
    }
    out
}

/// Blocks of x, one number each (tolerances).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StateBlocks;
/// Blocks of u.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InputBlocks;
/// Blocks of w.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisturbanceBlocks;

const X_NAMES: [&str; 16] = block_names(&blocks::X);
const U_NAMES: [&str; 8] = block_names(&blocks::U);
const W_NAMES: [&str; 8] = block_names(&blocks::W);

impl BlockSet for StateBlocks {
    const BLOCKS: &'static [Block] = &blocks::X;
    const NAMES: &'static [&'static str] = &X_NAMES;
    const SCALAR: bool = true;
}

impl BlockSet for InputBlocks {
    const BLOCKS: &'static [Block] = &blocks::U;
    const NAMES: &'static [&'static str] = &U_NAMES;
    const SCALAR: bool = false;
}

impl BlockSet for DisturbanceBlocks {
    const BLOCKS: &'static [Block] = &blocks::W;
    const NAMES: &'static [&'static str] = &W_NAMES;
    const SCALAR: bool = false;
}

/// A table of values by block name, e.g. `{ F_T = [0, 0, 1e-5], tau_1 = 0 }`.
/// Names and sizes are checked while reading, so errors carry the line.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NamedBlocks<S> {
    /// (block, values) in file order; a block appears at most once.
    pub entries: Vec<(Block, Vec<f64>)>,
    set: PhantomData<S>,
}

impl<S> NamedBlocks<S> {
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The value given for `name`, if any.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.entries
            .iter()
            .find(|(b, _)| b.name == name)
            .map(|(_, v)| v.as_slice())
    }

    /// The flat vector with the given blocks filled in, zero elsewhere.
    fn flat<const N: usize>(&self) -> [f64; N] {
        let mut out = [0.0; N];
        for (block, values) in &self.entries {
            out[block.start..block.start + block.len].copy_from_slice(values);
        }
        out
    }
}

/// The value of one block: one number or a list of numbers, checked
/// against the block inside the visitor, so that errors carry the value's
/// position in the file.
struct BlockValues<S> {
    key: String,
    set: PhantomData<S>,
}

impl<S: BlockSet> BlockValues<S> {
    fn check<E: de::Error>(self, values: Vec<f64>) -> Result<(Block, Vec<f64>), E> {
        let Some(block) = S::BLOCKS.iter().find(|b| b.name == self.key) else {
            return Err(de::Error::unknown_field(&self.key, S::NAMES));
        };
        let (key, n) = (&self.key, values.len());
        match (S::SCALAR, n) {
            (true, 1) => Ok((*block, vec![values[0]; block.len])),
            (true, _) => Err(de::Error::custom(format!(
                "`{key}` takes one number, got {n}"
            ))),
            (false, _) if n == block.len => Ok((*block, values)),
            (false, _) => Err(de::Error::custom(format!(
                "`{key}` has {} entries, got {n}",
                block.len
            ))),
        }
    }
}

impl<'de, S: BlockSet> de::DeserializeSeed<'de> for BlockValues<S> {
    type Value = (Block, Vec<f64>);
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de, S: BlockSet> Visitor<'de> for BlockValues<S> {
    type Value = (Block, Vec<f64>);
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number or a list of numbers")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
        self.check(vec![v])
    }
    #[allow(clippy::cast_precision_loss)] // TOML integers as numbers
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
        self.check(vec![v as f64])
    }
    #[allow(clippy::cast_precision_loss)]
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
        self.check(vec![v as f64])
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut values = Vec::new();
        while let Some(v) = seq.next_element::<f64>()? {
            values.push(v);
        }
        self.check(values)
    }
}

impl<'de, S: BlockSet> Deserialize<'de> for NamedBlocks<S> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<S>(PhantomData<S>);
        impl<'de, S: BlockSet> Visitor<'de> for V<S> {
            type Value = NamedBlocks<S>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table of values by block name")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut entries = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    entries.push(map.next_value_seed(BlockValues::<S> {
                        key,
                        set: PhantomData,
                    })?);
                }
                Ok(NamedBlocks {
                    entries,
                    set: PhantomData,
                })
            }
        }
        d.deserialize_map(V(PhantomData))
    }
}

impl<S: BlockSet> Serialize for NamedBlocks<S> {
    fn serialize<Z: Serializer>(&self, s: Z) -> Result<Z::Ok, Z::Error> {
        let mut map = s.serialize_map(Some(self.entries.len()))?;
        for (block, values) in &self.entries {
            if S::SCALAR || values.len() == 1 {
                map.serialize_entry(block.name, &values[0])?;
            } else {
                map.serialize_entry(block.name, values)?;
            }
        }
        map.end()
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
    pub params: Params,
    /// The offsets as given.
    pub initial: Initial,
    /// The initial state x(0) (layout of docs/model.md section 4).
    pub x0: Vec<f64>,
    /// The integrator with every default filled in.
    pub integrator: IntegratorSpec,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control: Option<ControlSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub controller: Option<LqgSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseSpec>,
    pub disturbances: Vec<DisturbanceSpec>,
    pub housing: Housing,
    /// Settings given but not used, and similar notes for the user.
    pub notes: Vec<String>,
}

/// The driver's inputs built from a scenario.
pub struct RunInputs {
    pub integrator: Integrator,
    pub x0: [f64; NX],
    /// The control law and its sample period (`None`: continuous).
    pub control: Option<(Box<dyn ControlLaw>, Option<f64>)>,
    /// The designed controller, when the law is the LQG one.
    pub design: Option<Design>,
    pub noise: Option<HeldWhiteNoise>,
    pub disturbances: Disturbances,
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

    /// The embedded default: the Taiji default with drag-free control and
    /// solar radiation pressure (see the file for why).
    pub fn taiji_default() -> Result<Self, ScenarioError> {
        Self::parse(TAIJI_DEFAULT_TOML, "embedded default scenario")
    }

    /// Checks the values against the physics and builds the run.
    pub fn resolve(&self, origin: &str) -> Result<(Resolved, RunInputs), ScenarioError> {
        let bad = |field: &str, message: String| ScenarioError {
            origin: origin.to_owned(),
            position: None,
            field: field.to_owned(),
            message,
        };
        positive(self.span).map_err(|m| bad("span", m))?;
        positive(self.output_interval).map_err(|m| bad("output_interval", m))?;
        if self.output_interval > self.span {
            return Err(bad(
                "output_interval",
                format!(
                    "must be at most the span ({} s), got {} s",
                    self.span, self.output_interval
                ),
            ));
        }
        let rows = (self.span / self.output_interval).floor() + 2.0;
        if rows > MAX_OUTPUT_ROWS {
            return Err(bad(
                "output_interval",
                format!("gives {rows:e} output rows, more than {MAX_OUTPUT_ROWS:e}"),
            ));
        }
        let params = self
            .params
            .clone()
            .apply(Params::taiji())
            .map_err(|e| bad("params", e.to_string()))?;
        let x0 = self.initial.state(&params).map_err(|(f, m)| bad(&f, m))?;
        let mut notes = Vec::new();
        let (integrator_spec, integrator) = self
            .integrator
            .build(&mut notes)
            .map_err(|(f, m)| bad(&f, m))?;
        let x_nominal = State::nominal(&params).to_array();
        let (control, design) = match (&self.control, &self.controller) {
            (Some(_), Some(_)) => {
                return Err(bad(
                    "controller",
                    "give either [control] (a linear feedback) or [controller] (the LQG design), not both"
                        .to_owned(),
                ));
            }
            (Some(c), None) => {
                let (law, period) = c.build(&x_nominal).map_err(|(f, m)| bad(&f, m))?;
                (Some((Box::new(law) as Box<dyn ControlLaw>, period)), None)
            }
            (None, Some(spec)) => {
                // Every sample of the LQG law is logged for the spectra.
                let samples = self.span / spec.sample_period;
                if samples > MAX_LOGGED_SAMPLES {
                    return Err(bad(
                        "controller.sample_period",
                        format!(
                            "gives {samples:e} control samples over the span, more than the \
                             {MAX_LOGGED_SAMPLES:e} a closed-loop run logs"
                        ),
                    ));
                }
                let d = design(&params, spec).map_err(|e| bad("controller", e.to_string()))?;
                let law = Box::new(Lqg::new(d.clone())) as Box<dyn ControlLaw>;
                (Some((law, Some(spec.sample_period))), Some(d))
            }
            (None, None) => (None, None),
        };
        let noise = match &self.noise {
            None => None,
            Some(n) => {
                let Some((_, Some(period))) = &control else {
                    return Err(bad(
                        "noise",
                        "noise is held over control samples: it needs a sampled control law \
                         ([controller], or [control] with sample_period)"
                            .to_owned(),
                    ));
                };
                let (asd_u, asd_w): ([f64; NU], [f64; NW]) = (n.u.flat(), n.w.flat());
                for (field, values) in [("noise.u", &asd_u[..]), ("noise.w", &asd_w[..])] {
                    if let Some(k) = values.iter().position(|v| !(*v >= 0.0 && v.is_finite())) {
                        return Err(bad(
                            field,
                            format!(
                                "entry {k}: an ASD must be non-negative and finite, got {}",
                                values[k]
                            ),
                        ));
                    }
                }
                Some(HeldWhiteNoise::new(n.seed, *period, &asd_u, &asd_w))
            }
        };
        let mut models = Disturbances::default();
        for (i, d) in self.disturbances.iter().enumerate() {
            models.0.push(
                d.build()
                    .map_err(|(f, m)| bad(&format!("disturbance[{i}].{f}"), m))?,
            );
        }
        for (axis, g) in ["x", "y", "z"].iter().zip(self.housing.gap) {
            positive(g).map_err(|m| bad(&format!("housing.gap.{axis}"), m))?;
        }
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
            noise: self.noise.clone(),
            disturbances: self.disturbances.clone(),
            housing: self.housing.clone(),
            notes,
        };
        let run = RunInputs {
            integrator,
            x0,
            control,
            design,
            noise,
            disturbances: models,
        };
        Ok((resolved, run))
    }
}

/// A field error before the origin is known: (field, message).
type FieldError = (String, String);

fn positive(v: f64) -> Result<(), String> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(format!("must be positive and finite, got {v}"))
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

/// The attitude offset from `dtheta` (rotation vector) or `dq` (unit
/// quaternion); at most one may be given.
fn attitude_offset(
    names: [&str; 2],
    dtheta: Option<[f64; 3]>,
    dq: Option<[f64; 4]>,
) -> Result<Quaternion<f64>, FieldError> {
    let [theta_name, q_name] = names.map(|n| format!("initial.{n}"));
    match (dtheta, dq) {
        (Some(_), Some(_)) => Err((
            q_name,
            format!("give at most one of {} and {}", names[0], names[1]),
        )),
        (Some(v), None) => {
            finite(&theta_name, &v)?;
            Ok(UnitQuaternion::from_scaled_axis(Vector3::from(v)).into_inner())
        }
        (None, Some(q)) => {
            finite(&q_name, &q)?;
            let q = Quaternion::new(q[0], q[1], q[2], q[3]);
            let norm = q.norm();
            if (norm - 1.0).abs() > UNIT_TOLERANCE {
                return Err((
                    q_name,
                    format!(
                        "must be a unit quaternion (| |q| - 1 | <= {UNIT_TOLERANCE:e}), got |q| = {norm}"
                    ),
                ));
            }
            Ok(q)
        }
        (None, None) => Ok(Quaternion::identity()),
    }
}

impl Initial {
    /// The nominal state of `params` with the offsets applied.
    fn state(&self, params: &Params) -> Result<[f64; NX], FieldError> {
        let mut s = State::nominal(params);
        let add = |slot: &mut Vector3<f64>, name: &str, v: Option<[f64; 3]>| {
            if let Some(v) = v {
                finite(&format!("initial.{name}"), &v)?;
                *slot += Vector3::from(v);
            }
            Ok::<(), FieldError>(())
        };
        add(&mut s.r_s, "r_s", self.r_s)?;
        add(&mut s.v_s, "v_s", self.v_s)?;
        add(&mut s.w_s, "w_s", self.w_s)?;
        s.q_s *= attitude_offset(["dtheta_s", "dq_s"], self.dtheta_s, self.dq_s)?;
        let tms = [
            (
                ["r_M1", "v_M1", "w_M1", "dtheta_M1", "dq_M1"],
                [self.r_m1, self.v_m1, self.w_m1],
                self.dtheta_m1,
                self.dq_m1,
            ),
            (
                ["r_M2", "v_M2", "w_M2", "dtheta_M2", "dq_M2"],
                [self.r_m2, self.v_m2, self.w_m2],
                self.dtheta_m2,
                self.dq_m2,
            ),
        ];
        for (tm, (names, [r, v, w], dtheta, dq)) in s.tm.iter_mut().zip(tms) {
            add(&mut tm.r, names[0], r)?;
            add(&mut tm.v, names[1], v)?;
            add(&mut tm.w, names[2], w)?;
            tm.q *= attitude_offset([names[3], names[4]], dtheta, dq)?;
        }
        let joints = [
            (["zeta1", "dzeta1"], self.zeta1, self.dzeta1),
            (["zeta2", "dzeta2"], self.zeta2, self.dzeta2),
        ];
        for (oa, (names, zeta, dzeta)) in s.oa.iter_mut().zip(joints) {
            for (slot, name, v) in [
                (&mut oa.zeta, names[0], zeta),
                (&mut oa.dzeta, names[1], dzeta),
            ] {
                if let Some(v) = v {
                    finite(&format!("initial.{name}"), &[v])?;
                    *slot += v;
                }
            }
        }
        Ok(s.to_array())
    }
}

impl IntegratorSpec {
    /// The spec with its defaults filled in, and the driver's integrator.
    fn build(&self, notes: &mut Vec<String>) -> Result<(IntegratorSpec, Integrator), FieldError> {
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
            let value = self
                .atol
                .get(block.name)
                .map_or(default_atol(block.name), |v| v[0]);
            positive(value).map_err(|m| (field(&format!("atol.{}", block.name)), m))?;
            atol_blocks.entries.push((*block, vec![value; block.len]));
        }
        let mut settings = Adaptive::new(rtol, atol_blocks.flat());
        if let Some(h) = self.max_step {
            positive(h).map_err(|m| (field("max_step"), m))?;
            settings.max_step = h;
        }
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

/// A state feature by name: a non-quaternion block of x or an attitude error.
fn state_feature(name: &str) -> Option<Feature> {
    let attitude = [
        ("dtheta_s", "q_s"),
        ("dtheta_M1", "q_M1"),
        ("dtheta_M2", "q_M2"),
    ];
    if let Some((_, q)) = attitude.iter().find(|(n, _)| *n == name) {
        let at = blocks::X.iter().find(|b| b.name == *q)?.start;
        return Some(Feature::Attitude { at });
    }
    let block = blocks::X
        .iter()
        .find(|b| b.name == name && !b.name.starts_with("q_"))?;
    Some(Feature::Offset(block.start..block.start + block.len))
}

/// Names a [`FeedbackSpec::state`] may take, for messages.
fn state_feature_names() -> String {
    let mut names: Vec<&str> = X_NAMES
        .iter()
        .copied()
        .filter(|n| !n.starts_with("q_"))
        .collect();
    names.extend(["dtheta_s", "dtheta_M1", "dtheta_M2"]);
    names.join(", ")
}

impl FeedbackSpec {
    fn build(&self, field: &str) -> Result<FeedbackTerm, FieldError> {
        let f = |name: &str| format!("{field}.{name}");
        let input: Range<usize> = blocks::U
            .iter()
            .find(|b| b.name == self.input)
            .map(|b| b.start..b.start + b.len)
            .ok_or_else(|| {
                (
                    f("input"),
                    format!(
                        "unknown input block `{}`, expected one of {}",
                        self.input,
                        U_NAMES.join(", ")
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
    fn build(&self) -> Result<Box<dyn crate::inputs::DisturbanceModel>, FieldError> {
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
                        format!("must be non-negative and finite, got {area}"),
                    ));
                }
                if !(0.0..=1.0).contains(reflectivity) {
                    return Err((
                        "reflectivity".into(),
                        format!("must be within [0, 1], got {reflectivity}"),
                    ));
                }
                finite("centre_of_pressure", centre_of_pressure)?;
                Ok(Box::new(SolarRadiationPressure {
                    area: *area,
                    reflectivity: *reflectivity,
                    centre_of_pressure: Vector3::from(*centre_of_pressure),
                }))
            }
        }
    }
}
