//! What a scenario resolves to: the record of everything the run used
//! ([`Resolved`]) and the driver's inputs ([`RunInputs`]), the control law
//! described ([`Law`]), not yet built.

use dfacs_core::inputs::{Disturbances, LinearFeedback};
use dfacs_core::noise::HeldWhiteNoise;
use dfacs_core::params::Params;
use dfacs_core::simulate::Integrator;
use dfacs_core::state::NX;
use serde::Serialize;
use serde::ser::Serializer;

use crate::control::ControlSpec;
use crate::environment::{DisturbanceSpec, Housing, NoiseSpec};
use crate::figures::PlotSpec;
use crate::initial::Initial;
use crate::integrator::IntegratorSpec;
use crate::limits::Limits;
use crate::loop_spec::{ControllerSpec, Judged, LoopSpec, RequirementSpec, SensorSpec};
use crate::params::ParamsJson;

/// The scenario as resolved: everything the run used, for `run.json`, and
/// the models the driver runs.
#[derive(Serialize)]
pub struct Resolved {
    /// Names the run.
    pub name: String,
    /// Simulated time from t = 0 [s].
    pub span: f64,
    /// Time between output rows [s].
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
    /// `[control]` as given.
    pub control: Option<ControlSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// `[controller]` as given.
    pub controller: Option<ControllerSpec>,
    #[serde(rename = "sensor", skip_serializing_if = "Vec::is_empty")]
    /// `[[sensor]]` as given.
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
    /// `[noise]` as given.
    pub noise: Option<NoiseSpec>,
    /// `[[disturbance]]` as given.
    pub disturbances: Vec<DisturbanceSpec>,
    /// The test-mass gaps.
    pub housing: Housing,
    /// The bounds on the run's work.
    pub limits: Limits,
    /// The figures asked for.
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
        /// The feedback law.
        law: Box<LinearFeedback>,
        /// Its sample period [s]; continuous without one.
        period: Option<f64>,
    },
    /// `[controller]`: a discrete controller flown with its sensors (the
    /// LQG to be designed on the linear model before the run).
    Loop(Box<LoopSpec>),
}

impl Law {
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
    /// The integrator with its settings.
    pub integrator: Integrator,
    /// The initial state.
    pub x0: [f64; NX],
    /// The control law, described (an LQG not yet designed).
    pub law: Law,
    /// Seeded noise held over the control samples.
    pub noise: Option<HeldWhiteNoise>,
    /// The disturbance models, added up.
    pub disturbances: Disturbances,
    /// A `[controller]` run's requirement.
    pub judged: Option<Judged>,
}
