//! The sampled loop as a linear model: the plant as a discrete controller
//! sees it (the design states' zero-order-hold model at the controller's
//! period, its sensors and their delays, the computation delay) and the
//! loop closed with any [`StateSpace`] controller, whose poles and margins
//! are those of the run.
//!
//! Delays are states: a measurement delayed by d samples is a chain
//! `z1[k+1] = C_j x[k]`, `z(i+1)[k+1] = zi[k]`, `y_j = zd`; a command applied
//! m samples late is a chain `v1[k+1] = u[k]`, ..., with `v_m` driving the
//! plant. The state is `[x; z; v]`, the z chains in measurement order.

use core::fmt;

use dfacs_core::blocks::{entry_name, signal_name};
use dfacs_core::error::Echo;
use dfacs_core::layout::names;
use dfacs_core::params::Params;
use dfacs_core::state::NU;
use nalgebra::{Complex, DMatrix, DVector};

use super::design_error::DesignError;
use super::eigen::eigenvalues;
use super::sensors::Sensors;
use super::state_space::StateSpace;
use super::structure::Structure;
use crate::linear::discrete::zoh;
use crate::linear::{Affine, OperatingPoint, Signal, linearize};

/// Most samples of computation delay.
pub const MAX_COMPUTATION_DELAY: usize = 100;

/// The plant at the controller's samples.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledPlant {
    /// `X[k+1] = A X[k] + B u[k] + c`, `y[k] = C X[k]`.
    pub a: DMatrix<f64>,
    /// B: the loop inputs' columns.
    pub b: DMatrix<f64>,
    /// c: the held affine term's step (f at the operating point, sampled).
    pub c: DVector<f64>,
    /// C: the measurements, after their delays.
    pub measure: DMatrix<f64>,
    /// Every entry of u (`NU` columns: noise added to u as applied) and of
    /// w (`NW` columns) on the plant states, zero on the delays.
    pub b_all: DMatrix<f64>,
    /// The held disturbance input's map on the design states, zero on the delays.
    pub e: DMatrix<f64>,
    /// The commands applied now, rows of the state: the oldest of the
    /// computation delay's chain; `None` without one (the command computed
    /// at a sample is applied at it).
    pub applied: Option<DMatrix<f64>>,
    /// The reduced-state entries the first states are (the design
    /// states), before the delays.
    pub states: Vec<usize>,
    /// What each state is: a design state's signal name (`r_M1_1`), then
    /// the delay stages, `delay_r_M1_1_1` for the first of measurement
    /// `r_M1_1`'s and `delay_F_T_1_1` for the first of command `F_T_1`'s
    /// (the layout of [`with_delays`]).
    pub state_names: Vec<String>,
    /// The entries of u the columns of `b` are.
    pub inputs: Vec<usize>,
    /// The measurements, rows of `measure`.
    pub outputs: Vec<Signal>,
    /// Sample period [s].
    pub ts: f64,
}

/// The delay chains added to a discrete model `(a, b, c, measure)`: each
/// measurement's `delays[j]` samples and `computation` samples on every input.
pub fn with_delays(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DVector<f64>,
    measure: &DMatrix<f64>,
    delays: &[usize],
    computation: usize,
) -> [DMatrix<f64>; 4] {
    let (n, m, p) = (a.nrows(), b.ncols(), measure.nrows());
    let z: usize = delays.iter().sum();
    let v = computation * m;
    let size = n + z + v;
    let mut big_a = DMatrix::zeros(size, size);
    let mut big_b = DMatrix::zeros(size, m);
    let mut big_c = DMatrix::zeros(size, 1);
    let mut big_m = DMatrix::zeros(p, size);
    big_a.view_mut((0, 0), (n, n)).copy_from(a);
    big_c.view_mut((0, 0), (n, 1)).copy_from(c);
    let mut at = n;
    for (j, &d) in delays.iter().enumerate() {
        if d == 0 {
            big_m.view_mut((j, 0), (1, n)).copy_from(&measure.row(j));
            continue;
        }
        big_a.view_mut((at, 0), (1, n)).copy_from(&measure.row(j));
        for i in 1..d {
            big_a[(at + i, at + i - 1)] = 1.0;
        }
        big_m[(j, at + d - 1)] = 1.0;
        at += d;
    }
    if computation == 0 {
        big_b.view_mut((0, 0), (n, m)).copy_from(b);
    } else {
        // v1 = the newest command, v_m the one applied now.
        for k in 0..m {
            big_b[(at + k, k)] = 1.0;
        }
        for stage in 1..computation {
            for k in 0..m {
                big_a[(at + stage * m + k, at + (stage - 1) * m + k)] = 1.0;
            }
        }
        let last = at + (computation - 1) * m;
        big_a.view_mut((0, last), (n, m)).copy_from(b);
    }
    [big_a, big_b, big_c, big_m]
}

/// The continuous model of the design states and the given inputs.
pub(crate) fn design_states_model(
    reduced: &Affine,
    structure: &Structure,
    inputs: &[usize],
) -> Affine {
    let rows = &structure.states;
    Affine {
        a: reduced.a.select_rows(rows).select_columns(rows),
        b: reduced.b.select_rows(rows).select_columns(inputs),
        e: DMatrix::zeros(rows.len(), 0),
        c: reduced.c.select_rows(rows),
        states: rows
            .iter()
            .filter_map(|&r| reduced.states.get(r).cloned())
            .collect(),
    }
}

impl SampledPlant {
    /// The plant of `params` at the nominal operating point, driven by the
    /// entries `inputs` of u, read by `sensors`, at period `ts`.
    pub fn new(
        params: &Params<f64>,
        structure: &Structure,
        inputs: &[usize],
        sensors: &Sensors,
        computation_delay: usize,
        ts: f64,
    ) -> Result<Self, DesignError> {
        let point = OperatingPoint::nominal(params, 0.0);
        let lin = linearize(params, &point).map_err(DesignError::Linearize)?;
        let continuous = design_states_model(&lin.reduced, structure, inputs);
        let discrete = zoh(&continuous, ts).map_err(DesignError::Discrete)?;
        // The noise's inputs: every entry of u and w, held as the commands.
        let every: Vec<usize> = (0..NU).collect();
        let noisy = zoh(
            &Affine {
                e: lin.reduced.e.select_rows(&structure.states),
                ..design_states_model(&lin.reduced, structure, &every)
            },
            ts,
        )
        .map_err(DesignError::Discrete)?;
        let (outputs, delays) = (sensors.outputs(), sensors.delays());
        let [a, b, c, measure] = with_delays(
            &discrete.a,
            &discrete.b,
            &discrete.c,
            &sensors.matrix(&structure.states),
            &delays,
            computation_delay,
        );
        let stages = |name: &str, count: usize| {
            (1..=count)
                .map(|i| format!("delay_{name}_{i}"))
                .collect::<Vec<_>>()
        };
        let commands = command_names(inputs);
        let state_names = continuous
            .states
            .iter()
            .map(|s| s.name.clone())
            .chain(
                outputs
                    .iter()
                    .zip(&delays)
                    .flat_map(|(y, &d)| stages(&y.name, d)),
            )
            .chain(
                (1..=computation_delay)
                    .flat_map(|stage| commands.iter().map(move |u| format!("delay_{u}_{stage}"))),
            )
            .collect();
        let (n, size, m) = (discrete.a.nrows(), a.nrows(), inputs.len());
        let padded = |on_plant: &DMatrix<f64>| {
            let mut full = DMatrix::zeros(size, on_plant.ncols());
            full.view_mut((0, 0), (n, on_plant.ncols()))
                .copy_from(on_plant);
            full
        };
        let applied = (computation_delay > 0).then(|| {
            let mut rows = DMatrix::zeros(m, size);
            let oldest = size - m;
            for k in 0..m {
                rows[(k, oldest + k)] = 1.0;
            }
            rows
        });
        Ok(Self {
            a,
            b,
            c: c.column(0).into_owned(),
            measure,
            b_all: padded(&noisy.b),
            e: padded(&noisy.e),
            applied,
            states: structure.states.clone(),
            state_names,
            inputs: inputs.to_vec(),
            outputs,
            ts,
        })
    }

    /// The names of the inputs (signal names of u).
    pub fn input_names(&self) -> Vec<String> {
        command_names(&self.inputs)
    }
}

/// The signal names of the entries `inputs` of u.
fn command_names(inputs: &[usize]) -> Vec<String> {
    inputs.iter().map(|&i| entry_name(&names::U, i)).collect()
}

/// Why a controller cannot close the loop on a plant.
#[derive(Clone, Debug, PartialEq)]
pub enum LoopError {
    /// A controller input that is no measurement.
    UnknownInput {
        /// The name the controller gives.
        name: String,
        /// The measurements' names.
        expected: Vec<String>,
    },
    /// A controller output that is no entry of u.
    UnknownOutput {
        /// The name the controller gives.
        name: String,
    },
    /// The controller's period is not the plant's.
    Period {
        /// The controller's sample period [s].
        controller: f64,
        /// The plant's sample period [s].
        plant: f64,
    },
    /// A sensor's noise cannot be realised at its rate.
    Noise {
        /// The sensor's name.
        sensor: String,
        /// Why its noise is refused.
        message: String,
    },
    /// The closed-loop eigenvalues did not converge.
    Eigen,
    /// The stop flag was found set: the analysis ended early.
    Interrupted,
}

impl fmt::Display for LoopError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoopError::UnknownInput { name, expected } => write!(
                f,
                "controller input `{}` is not a measurement; the measurements are {}",
                Echo(name),
                expected.join(", ")
            ),
            LoopError::UnknownOutput { name } => write!(
                f,
                "controller output `{}` is not an entry of u (F_T_1, ..., named as in the linear model)",
                Echo(name)
            ),
            LoopError::Period { controller, plant } => write!(
                f,
                "the controller's Ts = {controller} s is not the loop's sample period {plant} s"
            ),
            LoopError::Noise { sensor, message } => {
                write!(f, "sensor `{}`: noise: {message}", Echo(sensor))
            }
            LoopError::Eigen => write!(f, "the closed-loop eigenvalues did not converge"),
            LoopError::Interrupted => write!(f, "the loop's analysis was interrupted"),
        }
    }
}

impl std::error::Error for LoopError {}

/// The entries of u a controller's outputs command, in its order.
pub fn output_entries(controller: &StateSpace) -> Result<Vec<usize>, LoopError> {
    controller
        .outputs
        .iter()
        .map(|name| {
            names::U
                .iter()
                .position(|u| signal_name(u) == signal_name(name))
                .ok_or_else(|| LoopError::UnknownOutput { name: name.clone() })
        })
        .collect()
}

/// The measurement each controller input reads, in its order.
pub fn input_measurements(
    controller: &StateSpace,
    outputs: &[Signal],
) -> Result<Vec<usize>, LoopError> {
    controller
        .inputs
        .iter()
        .map(|name| {
            outputs
                .iter()
                .position(|s| s.name == signal_name(name))
                .ok_or_else(|| LoopError::UnknownInput {
                    name: name.clone(),
                    expected: outputs.iter().map(|s| s.name.clone()).collect(),
                })
        })
        .collect()
}

/// The plant's output matrix as the controller reads it (its inputs' rows).
pub fn read_by(plant: &SampledPlant, controller: &StateSpace) -> Result<DMatrix<f64>, LoopError> {
    let rows = input_measurements(controller, &plant.outputs)?;
    Ok(plant.measure.select_rows(&rows))
}

/// The closed loop's state matrix, state `[X; xc]`, for a plant whose
/// inputs are the controller's outputs in order.
pub fn closed_loop(
    plant: &SampledPlant,
    controller: &StateSpace,
) -> Result<DMatrix<f64>, LoopError> {
    if (controller.ts - plant.ts).abs() > 1e-9 * plant.ts {
        return Err(LoopError::Period {
            controller: controller.ts,
            plant: plant.ts,
        });
    }
    let cy = read_by(plant, controller)?;
    let (np, nc) = (plant.a.nrows(), controller.a.nrows());
    let mut m = DMatrix::zeros(np + nc, np + nc);
    m.view_mut((0, 0), (np, np))
        .copy_from(&(&plant.a + &plant.b * &controller.d * &cy));
    m.view_mut((0, np), (np, nc))
        .copy_from(&(&plant.b * &controller.c));
    m.view_mut((np, 0), (nc, np))
        .copy_from(&(&controller.b * &cy));
    m.view_mut((np, np), (nc, nc)).copy_from(&controller.a);
    Ok(m)
}

/// The closed loop's poles, by modulus.
pub fn closed_loop_poles(
    plant: &SampledPlant,
    controller: &StateSpace,
) -> Result<Vec<Complex<f64>>, LoopError> {
    eigenvalues(&closed_loop(plant, controller)?).ok_or(LoopError::Eigen)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scalar plant `x+ = a x + b u`, read with one sample of delay and
    /// driven one sample late: `y[k] = x[k-1]`, `x[k+1] = a x[k] + b u[k-1]`,
    /// stepped by hand against the augmented model.
    #[test]
    fn delay_chains_delay() {
        let (a, b) = (0.9, 0.5);
        let [big_a, big_b, _, big_m] = with_delays(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b),
            &DVector::zeros(1),
            &DMatrix::from_element(1, 1, 1.0),
            &[1],
            1,
        );
        let u = [1.0, -2.0, 0.5, 3.0, 0.0];
        let mut big = DVector::zeros(3);
        let (mut x, mut x_prev, mut u_prev) = (0.0, 0.0, 0.0);
        for &uk in &u {
            assert_eq!((&big_m * &big)[0], x_prev);
            assert_eq!(big[0], x);
            big = &big_a * big + &big_b * uk;
            let next = a * x + b * u_prev;
            (x_prev, x, u_prev) = (x, next, uk);
        }
    }
}
