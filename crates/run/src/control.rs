//! A scenario's control law built: a linear feedback held or continuous,
//! or a discrete controller flown with its sensors and delays, the LQG
//! designed here on the linear model (the scenario only describes it).

use core::fmt;

use dfacs_analysis::control::design::{Design, DesignError, Structure, design};
use dfacs_analysis::control::flight::{Flight, TelemetryLayout};
use dfacs_analysis::control::loop_model::{LoopError, SampledPlant, output_entries};
use dfacs_analysis::control::state_space::StateSpace;
use dfacs_analysis::linear::{LinearizeError, Reduction};
use dfacs_core::inputs::{ControlLaw, ZeroOrderHold};
use dfacs_core::params::Params;
use dfacs_core::simulate::ControlInput;
use dfacs_core::state::nominal;
use dfacs_core::{Classified, Kind as ErrorKind};
use dfacs_scenario::{ControllerSource, Law, LoopSpec};

/// The loop as flown, for what the run records of it.
pub struct FlownLoop {
    /// The loop the scenario describes.
    pub spec: LoopSpec,
    /// The LQG's design, where the controller is the built-in one.
    pub design: Option<Design>,
    /// The controller flown.
    pub controller: StateSpace,
    /// Each of its outputs' authority (inf: unlimited).
    pub limits: Vec<f64>,
    /// What the flown law's telemetry holds.
    pub telemetry: TelemetryLayout,
    /// The truth's sampled plant, its inputs the controller's outputs.
    pub plant: SampledPlant,
}

/// Why a scenario's loop cannot be flown.
#[derive(Clone, Debug, PartialEq)]
pub enum ControlError {
    /// The LQG's design, or the sampled plant the loop closes on, refused.
    Design(DesignError),
    /// The controller cannot fly the loop.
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

/// What the driver flies for `law`, and the loop behind a `[controller]`
/// (an LQG designed here on the linear model at the design parameters);
/// the truth is `params`.
pub(crate) fn build(
    law: Law,
    params: &Params<f64>,
) -> Result<(ControlInput, Option<FlownLoop>), ControlError> {
    Ok(match law {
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
