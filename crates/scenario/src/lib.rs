//! The DFACS scenario: what to simulate, as TOML (or as JSON of the same
//! tables), read strictly and checked against the physics.
//!
//! A scenario names the parameters (partial overrides of the Taiji
//! default, the names of the `dfacs rhs` JSON), the initial state (offsets
//! from the nominal operating point), the integrator and its tolerances,
//! the span and output interval, the control law (a linear feedback, or a
//! discrete controller flown with its sensors and delays: the LQG to be
//! designed on the linear model, or one from a file), the requirement a
//! closed-loop run is judged against, the disturbance models, seeded noise,
//! the figures and the bounds on a run's work.
//!
//! [`Scenario::parse`] reads it (unknown fields are errors that name the
//! line); [`Scenario::resolve`] checks the values and builds the driver's
//! inputs ([`RunInputs`]) and the record of what the run used
//! ([`Resolved`]), every refusal a [`ScenarioError`] naming the field.
//! This crate describes; it does not design the LQG, fly, read controller
//! files (the caller passes a [`ReadController`]), write files or draw:
//! `dfacs-run`, `dfacs-files` and `dfacs-plots` do.

#![warn(missing_docs)]

mod control;
mod controller_file;
mod environment;
mod error;
mod figures;
mod initial;
mod input;
mod integrator;
mod limits;
mod loop_spec;
mod named;
mod params;
mod resolved;
mod scenario;

pub use control::{ControlSpec, FeedbackSpec};
pub use controller_file::{ControllerFile, FileError, ReadController};
pub use environment::{DisturbanceSpec, Housing, NoiseSpec};
pub use error::{AXES, ScenarioError, read_toml};
pub use figures::{FIGURE_PIXELS, PlotSpec, figure_names};
pub use initial::{Initial, OFFSET_QUATERNION_TOLERANCE, Offset};
pub use input::{InputError, read_text};
pub use integrator::{DEFAULT_RTOL, IntegratorSpec, MethodName, default_atol};
pub use limits::Limits;
pub use loop_spec::{
    Asd, ControllerKind, ControllerSource, ControllerSpec, DesignSpec, Judged, LoopSpec,
    MAX_SENSORS, RequirementSpec, SensorSpec,
};
pub use named::{BlockSet, DisturbanceBlocks, FlatOrNamed, InputBlocks, NamedBlocks, StateBlocks};
pub use params::{ParamsJson, ParamsOverride};
pub use resolved::{Law, Resolved, RunInputs};
pub use scenario::{
    MAX_DISTURBANCES, MAX_FEEDBACK_TERMS, MAX_SCENARIO_BYTES, Scenario, TAIJI_DEFAULT_TOML,
};
