//! The DFACS controller design on the reduced linear model: discrete LQR
//! state feedback and a steady-state Kalman estimator (LQG), both from
//! [`solve_dare`], at the zero-order-hold sample time of the thrusters.
//!
//! Design model: the 40-state reduced model at the nominal operating point
//! without its first six states (r_s, v_s). In drag-free flight the
//! spacecraft follows TM_1's geodesic, so its orbit is TM_1's and no input
//! of the loops changes it (F_E1 = 0: TM_1 is free in translation); its
//! coupling back into the other 34 states is the tidal gradient across a
//! few decimetres, below 1e-13 s^-2.
//!
//! The loops, each an input block and the measured coordinate it holds,
//! found in the generated layout ([`Structure`]): F_T on r_M1 (drag-free,
//! test mass 1), M_T on dth_s (spacecraft attitude in FRF), F_E_i on r_M_i
//! of every other test mass (suspension), M_E_i on dth_M_i (test-mass
//! attitudes), tau_i on zeta_i (OA angles); 17 with two assemblies. Weights:
//! in inputs scaled to accelerations (`u / I` with the loop's mass or
//! inertia I) `R = 1`, and `Q` weighs each measured coordinate by `w^4`,
//! so that an isolated rigid loop would close at natural frequency w with
//! damping 1/sqrt(2) (the LQR of a double integrator). The estimator is
//! the dual problem: unit process noise on the scaled inputs and
//! measurement noise `1/(ratio w)^4`, which places an isolated loop's
//! estimator poles at `ratio` times its control bandwidth.

use dfacs_core::params::Params;
use dfacs_core::state::NX;
use nalgebra::{Complex, DMatrix, DVector};

pub use super::design_error::DesignError;
use super::eigen::eigenvalues;
use super::loop_model::{SampledPlant, closed_loop_poles, design_states_model};
use super::riccati::{RiccatiError, gain, solve_dare};
use super::sensors::Sensors;
use super::state_space::StateSpace;
pub use super::structure::{Actuator, Loop, LoopInput, Measured, Structure};
use crate::linear::{OperatingPoint, Reduction, linearize};

/// Natural frequencies the loops are designed for [rad/s].
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Bandwidths {
    /// Thrusters on TM_1's offset from its housing (drag-free).
    pub drag_free: f64,
    /// Thrust torque on the spacecraft attitude in FRF.
    pub spacecraft_attitude: f64,
    /// Electrostatic force on TM_2's offset from its housing.
    pub suspension: f64,
    /// Electrostatic torques on both test-mass attitudes.
    pub tm_attitude: f64,
    /// Drive motors on the OA angles.
    pub oa: f64,
}

/// Actuator authority, per axis, with which commands saturate.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Limits {
    /// Thrust force on the spacecraft, each SRF axis [N].
    pub thrust_force: f64,
    /// Thrust torque on the spacecraft, each SRF axis [N m].
    pub thrust_torque: f64,
    /// Electrostatic force on a test mass, each ORF axis [N].
    pub electrostatic_force: f64,
    /// Electrostatic torque on a test mass, each ORF axis [N m].
    pub electrostatic_torque: f64,
    /// OA drive-motor torque [N m].
    pub oa_torque: f64,
}

/// What the design takes: sample time, bandwidths, estimator speed, limits.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct LqgSpec {
    /// Controller sample period, with zero-order hold [s].
    pub sample_period: f64,
    /// Each loop's control bandwidth.
    pub bandwidth: Bandwidths,
    /// Estimator bandwidth over control bandwidth, per loop.
    pub estimator_ratio: f64,
    /// The commands' limits, which weight the regulator.
    pub limits: Limits,
}

/// A designed LQG controller.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    /// What it was designed to.
    pub spec: LqgSpec,
    /// The design states, loop inputs and the coordinates the loops hold.
    pub structure: Structure,
    /// The nominal state the errors are measured from.
    pub x_op: [f64; NX],
    /// Maps of the reduced coordinates at `x_op`.
    pub reduction: Reduction,
    /// The sampled design model with the sensors and delays: `X[k+1] =
    /// A X + B du + c`, `y = C X`, its inputs the loop inputs.
    pub model: SampledPlant,
    /// The regulator `du = -K X` (physical units).
    pub gain: DMatrix<f64>,
    /// The estimator's measurement update `X+ = X- + L (y - C X-)`.
    pub estimator: DMatrix<f64>,
    /// Both as one state-space controller, the form it is flown and
    /// written in (state `X-`, the prediction).
    pub controller: StateSpace,
    /// Poles of plant and controller together (discrete), by modulus.
    pub closed_loop: Vec<Complex<f64>>,
    /// The six orbit states' own continuous-time eigenvalues [1/s]: no
    /// loop acts on them.
    pub orbit: Vec<Complex<f64>>,
}

fn positive(field: &'static str, value: f64) -> Result<(), DesignError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(DesignError::Setting { field, value })
    }
}

impl LqgSpec {
    /// Checks that every setting is a positive finite number.
    pub fn check(&self) -> Result<(), DesignError> {
        let b = &self.bandwidth;
        let l = &self.limits;
        for (field, value) in [
            ("sample_period", self.sample_period),
            ("estimator_ratio", self.estimator_ratio),
            ("bandwidth.drag_free", b.drag_free),
            ("bandwidth.spacecraft_attitude", b.spacecraft_attitude),
            ("bandwidth.suspension", b.suspension),
            ("bandwidth.tm_attitude", b.tm_attitude),
            ("bandwidth.oa", b.oa),
            ("limits.thrust_force", l.thrust_force),
            ("limits.thrust_torque", l.thrust_torque),
            ("limits.electrostatic_force", l.electrostatic_force),
            ("limits.electrostatic_torque", l.electrostatic_torque),
            ("limits.oa_torque", l.oa_torque),
        ] {
            positive(field, value)?;
        }
        Ok(())
    }

    /// The bandwidth of the loop a measured coordinate closes.
    fn bandwidth(&self, closes: Loop) -> f64 {
        let b = &self.bandwidth;
        match closes {
            Loop::DragFree => b.drag_free,
            Loop::SpacecraftAttitude => b.spacecraft_attitude,
            Loop::Suspension => b.suspension,
            Loop::TmAttitude => b.tm_attitude,
            Loop::Oa => b.oa,
        }
    }

    /// The authority of an actuator, with which its commands saturate.
    pub fn limit(&self, actuator: Actuator) -> f64 {
        let l = &self.limits;
        match actuator {
            Actuator::ThrustForce => l.thrust_force,
            Actuator::ThrustTorque => l.thrust_torque,
            Actuator::ElectrostaticForce => l.electrostatic_force,
            Actuator::ElectrostaticTorque => l.electrostatic_torque,
            Actuator::OaTorque => l.oa_torque,
        }
    }
}

fn riccati(problem: &'static str) -> impl Fn(RiccatiError) -> DesignError {
    move |error| DesignError::Riccati { problem, error }
}

/// The predicting estimator and regulator as one controller from y to du:
/// `X-[k+1] = (A - B K)(I - L C) X- + (A - B K) L y + c`,
/// `du = -K (I - L C) X- - K L y`.
fn as_state_space(
    model: &SampledPlant,
    gain: &DMatrix<f64>,
    estimator: &DMatrix<f64>,
) -> StateSpace {
    let n = model.a.nrows();
    let i_lc = DMatrix::identity(n, n) - estimator * &model.measure;
    let a_bk = &model.a - &model.b * gain;
    StateSpace {
        a: &a_bk * &i_lc,
        b: &a_bk * estimator,
        c: -(gain * &i_lc),
        d: -(gain * estimator),
        affine: model.c.clone(),
        ts: model.ts,
        inputs: model.outputs.iter().map(|s| s.name.clone()).collect(),
        outputs: model.input_names(),
        // The estimator's estimate of each state of the sampled plant.
        states: model
            .state_names
            .iter()
            .map(|s| format!("xhat_{s}"))
            .collect(),
    }
}

/// Designs the controller for `params` at the nominal operating point,
/// on the measurements of `sensors` with their delays and commands applied
/// `computation_delay` samples late.
pub fn design(
    params: &Params<f64>,
    spec: &LqgSpec,
    sensors: &Sensors,
    computation_delay: usize,
) -> Result<Design, DesignError> {
    spec.check()?;
    let ts = spec.sample_period;
    let structure = Structure::of(params);
    let point = OperatingPoint::nominal(params, 0.0);
    let lin = linearize(params, &point).map_err(DesignError::Linearize)?;
    let loop_inputs: Vec<usize> = structure.inputs.iter().map(|i| i.index).collect();
    let model = SampledPlant::new(
        params,
        &structure,
        &loop_inputs,
        sensors,
        computation_delay,
        ts,
    )?;
    let (n, nx) = (model.a.nrows(), structure.states.len());
    let n_inputs = structure.inputs.len();

    // Inputs scaled to accelerations: u = S u'. The regulator weighs the
    // coordinates the loops hold, w^4 each; delay states carry no weight.
    let inertias: Vec<f64> = structure.inputs.iter().map(|i| i.inertia).collect();
    let scale = DMatrix::from_diagonal(&DVector::from_vec(inertias));
    let b_scaled = &model.b * &scale;
    let mut q = DMatrix::zeros(n, n);
    for m in &structure.measured {
        q[(m.index, m.index)] = spec.bandwidth(m.closes).powi(4);
    }
    let r = DMatrix::identity(n_inputs, n_inputs);
    let x_reg = solve_dare(&model.a, &b_scaled, &q, &r).map_err(riccati("regulator"))?;
    let gain_scaled = gain(&model.a, &b_scaled, &r, &x_reg).map_err(riccati("regulator"))?;
    let regulator = &scale * gain_scaled;

    // Estimator: W = Ts B' B'^T on the plant states (continuous
    // intensities over one sample), none on the delays; V = 1/(Ts (ratio
    // w)^4) per measurement, w the bandwidth of the loop its coordinate is in.
    let continuous = design_states_model(&lin.reduced, &structure, &loop_inputs);
    let b_cont_scaled = &continuous.b * &scale;
    let mut w_process = DMatrix::zeros(n, n);
    w_process
        .view_mut((0, 0), (nx, nx))
        .copy_from(&(&b_cont_scaled * b_cont_scaled.transpose() * ts));
    let closes = |state: usize| {
        structure
            .measured
            .iter()
            .find(|m| structure.states.get(m.index) == Some(&state))
            .map(|m| spec.bandwidth(m.closes))
    };
    let v_diagonal = sensors.measurements().map(|m| {
        closes(m.state).map_or(f64::NAN, |w| {
            1.0 / (ts * (spec.estimator_ratio * w).powi(4))
        })
    });
    let v_meas = DMatrix::from_diagonal(&DVector::from_iterator(sensors.len(), v_diagonal));
    let measure = &model.measure;
    let p_prior = solve_dare(
        &model.a.transpose(),
        &measure.transpose(),
        &w_process,
        &v_meas,
    )
    .map_err(riccati("estimator"))?;
    let innovation = measure * &p_prior * measure.transpose() + &v_meas;
    let estimator = innovation
        .lu()
        .solve(&(measure * &p_prior))
        .ok_or(DesignError::Riccati {
            problem: "estimator",
            error: RiccatiError::Singular("C P C' + V"),
        })?
        .transpose();

    let controller = as_state_space(&model, &regulator, &estimator);
    let closed_loop = closed_loop_poles(&model, &controller).map_err(|_| DesignError::Eigen)?;
    let largest_modulus = closed_loop.last().map_or(0.0, |l| l.norm());
    if largest_modulus >= 1.0 {
        return Err(DesignError::Unstable { largest_modulus });
    }
    let orbit_states: Vec<usize> = (0..lin.reduced.a.nrows())
        .filter(|r| !structure.states.contains(r))
        .collect();
    let orbit = eigenvalues(
        &lin.reduced
            .a
            .select_rows(&orbit_states)
            .select_columns(&orbit_states),
    )
    .ok_or(DesignError::Eigen)?;
    Ok(Design {
        spec: spec.clone(),
        structure,
        x_op: point.x,
        reduction: lin.reduction,
        model,
        gain: regulator,
        estimator,
        controller,
        closed_loop,
        orbit,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two assemblies give the 17 loops of the design: their inputs and
    /// measured coordinates, by name.
    #[test]
    fn the_structure_comes_from_the_layout() {
        let s = Structure::of(&Params::taiji());
        let inputs = s.input_names();
        let expected: Vec<String> = ["F_T", "M_T", "M_E1", "F_E2", "M_E2"]
            .iter()
            .flat_map(|b| (1..=3).map(move |k| format!("{b}_{k}")))
            .chain(["tau_1".to_owned(), "tau_2".to_owned()])
            .collect();
        let mut sorted = inputs.clone();
        sorted.sort();
        let mut expected_sorted = expected.clone();
        expected_sorted.sort();
        assert_eq!(sorted, expected_sorted);
        assert_eq!(s.measured.len(), 17);
        assert_eq!(s.states.len(), crate::linear::NR - 6);
        let drag_free = s
            .measured
            .iter()
            .filter(|m| m.closes == Loop::DragFree)
            .count();
        assert_eq!(drag_free, 3);
    }
}
