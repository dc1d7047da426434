//! A scenario's linear model, as `dfacs linearize [SCENARIO] [--design]`
//! writes it and the Python package returns it: the model at the nominal
//! operating point of its truth (or, with `design`, its LQG's design)
//! parameters, its zero-order-hold form, its modes, and its outputs (the
//! scenario's sensors with their delays, or every state).

use dfacs_analysis::linear::discrete::{self, Discrete, DiscreteError};
use dfacs_analysis::linear::modes::{self, Mode};
use dfacs_analysis::linear::{Linearization, OperatingPoint, linearize};
use dfacs_core::blocks::{self, entries_mut};
use dfacs_core::params::Params;
use dfacs_files::Sensing;
use dfacs_scenario::Law;

use crate::error::Error;
use crate::source::{Resolution, Source};

/// The linear model of a scenario (or of given parameters).
pub struct LinearModel {
    /// The scenario the parameters and sensors came from (`None`: given
    /// parameters, every state an output).
    pub origin: Option<String>,
    /// The linear model at the operating point.
    pub linearization: Linearization,
    /// Its zero-order-hold form at the sample period.
    pub discrete: Discrete,
    /// Its modes.
    pub modes: Vec<Mode>,
    /// Its outputs: the scenario's sensors with their delays, or every state.
    pub sensing: Sensing,
}

impl LinearModel {
    /// The model of `source`'s truth parameters, or with `design` of its
    /// `[design.params]` over them (a `[controller]` scenario's), with its
    /// sensors and delays as outputs where it flies a `[controller]`.
    pub fn of_scenario(source: &Source<'_>, design: bool, t0: f64, ts: f64) -> Result<Self, Error> {
        let resolution = Resolution::of(source)?;
        let origin = resolution.origin;
        let (params, sensing) = match resolution.inputs.law {
            Law::Loop(spec) => {
                let params = if design {
                    spec.design_params
                } else {
                    resolution.resolved.params
                };
                (params, Some((spec.sensors, spec.computation_delay)))
            }
            _ if design => {
                return Err(Error::input(format!(
                    "--design: {origin} has no [controller] to design"
                )));
            }
            _ => (resolution.resolved.params, None),
        };
        let mut model = Self::of_params(&params, t0, ts)?;
        if let Some((sensors, computation_delay)) = sensing {
            let states: Vec<usize> = (0..model.linearization.reduced.a.nrows()).collect();
            model.sensing = Sensing {
                c: sensors.matrix(&states),
                outputs: sensors.outputs(),
                delays: sensors.delays(),
                computation_delay,
            };
        }
        model.origin = Some(origin);
        Ok(model)
    }

    /// The model of `params`, every reduced state an output.
    pub fn of_params(params: &Params<f64>, t0: f64, ts: f64) -> Result<Self, Error> {
        if !t0.is_finite() {
            return Err(Error::input(format!("--t0: must be finite, got {t0}")));
        }
        let point = OperatingPoint::nominal(params, t0);
        let lin = linearize(params, &point).map_err(|e| Error::of(&e))?;
        let discrete = discrete::zoh(&lin.reduced, ts).map_err(|e| match e {
            DiscreteError::NonFinite => Error::failed(e.to_string()),
            _ => Error::input(format!("--ts: {e}{}", fastest_parameter(params, &e))),
        })?;
        let modes = modes::analyse(&lin.reduced, &modes::dofs(params))
            .map_err(|e| Error::failed(format!("modal analysis: {e}")))?;
        Ok(Self {
            origin: None,
            sensing: Sensing::states(&lin),
            linearization: lin,
            discrete,
            modes,
        })
    }
}

/// The rate |A| (largest column 1-norm) of the reduced model at `params`
/// (`None`: not linearised).
fn rate(params: &Params<f64>) -> Option<f64> {
    let lin = linearize(params, &OperatingPoint::nominal(params, 0.0)).ok()?;
    let a = &lin.reduced.a;
    Some(a.column_iter().map(|c| c.abs().sum()).fold(0.0, f64::max))
}

/// For a discretisation refused as too fast: the parameter block that
/// sets the model's rate (halving it moves |A| the most, by more than a
/// tenth), as `; the rate is set by params.assemblies[0].c_p = 1e50`; empty
/// otherwise. A search over the blocks, made on refusal only.
pub(crate) fn fastest_parameter(params: &Params<f64>, e: &DiscreteError) -> String {
    if !matches!(e, DiscreteError::TooFast { .. }) {
        return String::new();
    }
    let Some(base) = rate(params) else {
        return String::new();
    };
    let flat = params.to_flat();
    let moved = |block: &blocks::Block| {
        let mut halved = flat;
        entries_mut(&mut halved, block)
            .iter_mut()
            .for_each(|v| *v *= 0.5);
        rate(&Params::from_flat(&halved)).map(|r| (r / base).ln().abs())
    };
    blocks::P
        .iter()
        .filter_map(|b| moved(b).map(|m| (b, m)))
        .filter(|(_, m)| *m > 0.1)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map_or_else(String::new, |(block, _)| {
            let values: Vec<String> = blocks::entries(&flat, block)
                .iter()
                .map(|v| dfacs_core::error::Num(*v).to_string())
                .collect();
            format!(
                "; the rate is set by params.{} = {}",
                blocks::path(block),
                values.join(", ")
            )
        })
}
