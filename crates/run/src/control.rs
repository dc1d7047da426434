//! A scenario's control law built: a linear feedback held or continuous,
//! or a discrete controller flown with its sensors and delays, the LQG
//! designed here on the linear model (the scenario only describes it).

use core::fmt;

use dfacs_analysis::control::design::{Design, DesignError, Structure, design};
use dfacs_analysis::control::flight::{Flight, TelemetryLayout};
use dfacs_analysis::control::loop_model::{LoopError, SampledPlant, output_entries};
use dfacs_analysis::control::loop_shapes::grid_size;
use dfacs_analysis::control::state_space::StateSpace;
use dfacs_analysis::linear::discrete::DiscreteError;
use dfacs_analysis::linear::{LinearizeError, Reduction};
use dfacs_core::inputs::{ControlLaw, ZeroOrderHold};
use dfacs_core::params::Params;
use dfacs_core::simulate::ControlInput;
use dfacs_core::state::nominal;
use dfacs_core::{Classified, Kind as ErrorKind};
use dfacs_scenario::{ControllerSource, Law, Limits, LoopSpec};

use crate::linear::fastest_parameter;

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
    /// The loop's sample time cannot discretise the plant (refused before
    /// any work, the scenario's field named).
    Sampling {
        /// `controller.Ts` (a controller file's) or
        /// `controller.sample_period` (the LQG's).
        field: &'static str,
        /// Why.
        error: DiscreteError,
        /// The parameter that sets the model's rate, where one does
        /// (`; the rate is set by params....`).
        parameter: String,
    },
}

impl ControlError {
    /// A design's or sampled plant's error at `params`, a discretisation's
    /// refusal with the sample time's `field`.
    fn sampling(field: &'static str, params: &Params<f64>) -> impl Fn(DesignError) -> Self {
        move |e| match e {
            DesignError::Discrete(error) => ControlError::Sampling {
                field,
                parameter: fastest_parameter(params, &error),
                error,
            },
            e => ControlError::Design(e),
        }
    }
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControlError::Design(e) => e.fmt(f),
            ControlError::Loop(e) => e.fmt(f),
            ControlError::Sampling {
                field,
                error,
                parameter,
            } => write!(f, "{field}: {error}{parameter}"),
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
            ControlError::Sampling { error, .. } => match error {
                DiscreteError::NonFinite => ErrorKind::Failure,
                _ => ErrorKind::Input,
            },
        }
    }
}

/// That a `[controller]` loop's size is within `limits`, before its
/// design and its run: the analysis after the run solves a system of the
/// loop's size (plant, delay stages, controller) at each of its
/// frequencies, a cost that grows as the cube of the size.
pub(crate) fn check_size(
    spec: &LoopSpec,
    params: &Params<f64>,
    limits: &Limits,
) -> Result<(), String> {
    let (commands, designed) = match &spec.source {
        ControllerSource::File { controller, .. } => (controller.outputs.len(), None),
        ControllerSource::Lqg(_) => {
            let structure = Structure::of(&spec.design_params);
            (structure.inputs.len(), Some(structure.states.len()))
        }
    };
    let stages: usize =
        spec.sensors.delays().iter().sum::<usize>() + spec.computation_delay * commands;
    let controller_states = match (&spec.source, designed) {
        (ControllerSource::File { controller, .. }, _) => controller.a.nrows(),
        (_, designed) => designed.unwrap_or(0) + stages,
    };
    let size = Structure::of(params).states.len() + stages + controller_states;
    let frequencies = grid_size(spec.period);
    #[allow(clippy::cast_precision_loss)]
    let cost = format!(
        "the analysis after the run solves the {size}-state loop at each of about \
         {frequencies} frequencies, about {:.1e} operations, growing as the cube of its states (issue 28 \
         measured 307 s for the 302-state loop of a 100-sample sensor delay)",
        (size as f64).powi(3) * frequencies as f64
    );
    #[allow(clippy::cast_precision_loss)]
    for (field, count, limit, what) in [
        (
            "delay_stages",
            stages,
            limits.delay_stages,
            "delay stages (the sensors' delays and the computation delay per command)",
        ),
        (
            "controller_states",
            controller_states,
            limits.controller_states,
            "controller states",
        ),
    ] {
        if count as f64 > limit {
            return Err(format!(
                "the loop has {count} {what}, more than limits.{field} = {limit}: {cost}; raise \
                 it in [limits] or make the loop smaller"
            ));
        }
    }
    Ok(())
}

/// The LQG's sample time in the scenario.
const LQG_PERIOD: &str = "controller.sample_period";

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
                    .map_err(ControlError::sampling(LQG_PERIOD, &spec.design_params))?;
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
            .map_err(ControlError::sampling(
                match spec.source {
                    ControllerSource::Lqg(_) => LQG_PERIOD,
                    ControllerSource::File { .. } => "controller.Ts",
                },
                params,
            ))?;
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
