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
//! The 17 loops, each an input block and the measured coordinate it holds:
//! F_T on r_M1 (drag-free), M_T on dth_s (spacecraft attitude in FRF),
//! F_E2 on r_M2 (suspension), M_E1 and M_E2 on dth_M1 and dth_M2 (test-mass
//! attitudes), tau_1 and tau_2 on zeta_1 and zeta_2 (OA angles). Weights:
//! in inputs scaled to accelerations (`u / I` with the loop's mass or
//! inertia I) `R = 1`, and `Q` weighs each measured coordinate by `w^4`,
//! so that an isolated rigid loop would close at natural frequency w with
//! damping 1/sqrt(2) (the LQR of a double integrator). The estimator is
//! the dual problem: unit process noise on the scaled inputs and
//! measurement noise `1/(ratio w)^4`, which places an isolated loop's
//! estimator poles at `ratio` times its control bandwidth.

use core::fmt;
use core::ops::Range;

use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::eigenvalues;
use super::riccati::{RiccatiError, gain, solve_dare};
use crate::linear::discrete::{DiscreteError, zoh};
use crate::linear::{Affine, LinearizeError, OperatingPoint, Reduction, linearize};
use crate::params::Params;
use crate::state::{NU, NX};

/// Natural frequencies the loops are designed for [rad/s].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LqgSpec {
    /// Controller sample period, with zero-order hold [s].
    pub sample_period: f64,
    pub bandwidth: Bandwidths,
    /// Estimator bandwidth over control bandwidth, per loop.
    pub estimator_ratio: f64,
    pub limits: Limits,
}

/// The reduced states of the design model (all but r_s, v_s).
pub const DESIGN_STATES: Range<usize> = 6..40;
/// Number of design states.
pub const ND: usize = 34;
/// The entries of u the loops drive (all but F_E1).
pub const LOOP_INPUTS: [usize; NL] = [0, 1, 2, 3, 4, 5, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19];
/// Number of loops (inputs, and measured coordinates).
pub const NL: usize = 17;
/// The measured coordinates, as indices into the design state:
/// dth_s, r_M1, dth_M1, r_M2, dth_M2, zeta_1, zeta_2.
pub const MEASURED: [usize; NL] = [0, 1, 2, 6, 7, 8, 12, 13, 14, 18, 19, 20, 24, 25, 26, 30, 32];

/// Why no controller was designed.
#[derive(Clone, Debug, PartialEq)]
pub enum DesignError {
    /// A setting is not a positive finite number.
    Setting {
        field: &'static str,
        value: f64,
    },
    Linearize(LinearizeError),
    Discrete(DiscreteError),
    /// The regulator or the estimator equation.
    Riccati {
        problem: &'static str,
        error: RiccatiError,
    },
    /// The closed loop has a pole on or outside the unit circle.
    Unstable {
        largest_modulus: f64,
    },
    /// The eigenvalue iteration failed.
    Eigen,
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DesignError::Setting { field, value } => {
                write!(f, "{field} must be positive and finite, got {value}")
            }
            DesignError::Linearize(e) => write!(f, "linearisation: {e}"),
            DesignError::Discrete(e) => write!(f, "discretisation: {e}"),
            DesignError::Riccati { problem, error } => write!(f, "{problem}: {error}"),
            DesignError::Unstable { largest_modulus } => write!(
                f,
                "the designed closed loop is unstable (a pole of modulus {largest_modulus})"
            ),
            DesignError::Eigen => write!(f, "the closed-loop eigenvalues did not converge"),
        }
    }
}

impl std::error::Error for DesignError {}

/// The discrete design model `dx[k+1] = A dx[k] + B du[k] + c`, `y = C dx`,
/// in the reduced error coordinates about the nominal operating point.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignModel {
    pub a: DMatrix<f64>,
    /// Columns for the inputs of [`LOOP_INPUTS`], physical units.
    pub b: DMatrix<f64>,
    /// The affine term over one sample.
    pub c: DVector<f64>,
    /// Selects [`MEASURED`].
    pub measure: DMatrix<f64>,
}

/// A designed LQG controller.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    pub spec: LqgSpec,
    /// The nominal state the errors are measured from.
    pub x_op: [f64; NX],
    /// Maps of the reduced coordinates at `x_op`.
    pub reduction: Reduction,
    pub model: DesignModel,
    /// The regulator `du = -K dx` (physical units).
    pub gain: DMatrix<f64>,
    /// The estimator's measurement update `dx+ = dx- + L (y - C dx-)`.
    pub estimator: DMatrix<f64>,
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
    fn check(&self) -> Result<(), DesignError> {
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

    /// Each loop's bandwidth, in [`MEASURED`] order.
    fn loop_bandwidths(&self) -> [f64; NL] {
        let b = &self.bandwidth;
        let mut w = [0.0; NL];
        for (j, v) in w.iter_mut().enumerate() {
            *v = match j {
                0..=2 => b.spacecraft_attitude,
                3..=5 => b.drag_free,
                6..=8 | 12..=14 => b.tm_attitude,
                9..=11 => b.suspension,
                _ => b.oa,
            };
        }
        w
    }

    /// Each loop input's saturation, in [`LOOP_INPUTS`] order.
    pub fn input_limits(&self) -> [f64; NL] {
        let l = &self.limits;
        let mut m = [0.0; NL];
        for (j, v) in m.iter_mut().enumerate() {
            *v = match j {
                0..=2 => l.thrust_force,
                3..=5 => l.thrust_torque,
                6..=8 | 12..=14 => l.electrostatic_torque,
                9..=11 => l.electrostatic_force,
                _ => l.oa_torque,
            };
        }
        m
    }
}

/// The mass or inertia each loop input acts on, in [`LOOP_INPUTS`] order:
/// it scales the input to an acceleration.
fn input_inertias(p: &Params) -> [f64; NL] {
    let mut s = [0.0; NL];
    for (j, v) in s.iter_mut().enumerate() {
        *v = match j {
            0..=2 => p.m_s,
            3..=5 => p.j_s[(j - 3, j - 3)],
            6..=8 => p.j_m[(j - 6, j - 6)],
            9..=11 => p.m_m,
            12..=14 => p.j_m[(j - 12, j - 12)],
            _ => p.assemblies[j - 15].j_oa[(2, 2)],
        };
    }
    s
}

/// The continuous design model: rows and columns of the reduced model.
fn continuous_design_model(reduced: &Affine) -> Affine {
    let rows: Vec<usize> = DESIGN_STATES.collect();
    let a = reduced.a.select_rows(&rows).select_columns(&rows);
    let b = reduced.b.select_rows(&rows).select_columns(&LOOP_INPUTS);
    Affine {
        a,
        e: DMatrix::zeros(ND, 0),
        c: reduced.c.select_rows(&rows),
        b,
        states: reduced.states[DESIGN_STATES].to_vec(),
    }
}

fn measurement_matrix() -> DMatrix<f64> {
    let mut c = DMatrix::zeros(NL, ND);
    for (j, &i) in MEASURED.iter().enumerate() {
        c[(j, i)] = 1.0;
    }
    c
}

fn riccati(problem: &'static str) -> impl Fn(RiccatiError) -> DesignError {
    move |error| DesignError::Riccati { problem, error }
}

/// Designs the controller for `params` at the nominal operating point.
pub fn design(params: &Params, spec: &LqgSpec) -> Result<Design, DesignError> {
    spec.check()?;
    let ts = spec.sample_period;
    let point = OperatingPoint::nominal(params, 0.0);
    let lin = linearize(params, &point).map_err(DesignError::Linearize)?;
    let continuous = continuous_design_model(&lin.reduced);
    let discrete = zoh(&continuous, ts).map_err(DesignError::Discrete)?;
    let measure = measurement_matrix();

    // Inputs scaled to accelerations: u = S u'.
    let scale = DMatrix::from_diagonal(&DVector::from_row_slice(&input_inertias(params)));
    let b_scaled = &discrete.b * &scale;
    let w4 = spec.loop_bandwidths().map(|w| w.powi(4));
    let q = measure.transpose() * DMatrix::from_diagonal(&DVector::from_row_slice(&w4)) * &measure;
    let r = DMatrix::identity(NL, NL);
    let x_reg = solve_dare(&discrete.a, &b_scaled, &q, &r).map_err(riccati("regulator"))?;
    let gain_scaled = gain(&discrete.a, &b_scaled, &r, &x_reg).map_err(riccati("regulator"))?;
    let regulator = &scale * gain_scaled;

    // Estimator: W = Ts B' B'^T, V = 1/(Ts (ratio w)^4) (continuous
    // intensities over one sample).
    let b_cont_scaled = &continuous.b * &scale;
    let w_process = &b_cont_scaled * b_cont_scaled.transpose() * ts;
    let v_meas = DMatrix::from_diagonal(&DVector::from_iterator(
        NL,
        spec.loop_bandwidths()
            .iter()
            .map(|w| 1.0 / (ts * (spec.estimator_ratio * w).powi(4))),
    ));
    let p_prior = solve_dare(
        &discrete.a.transpose(),
        &measure.transpose(),
        &w_process,
        &v_meas,
    )
    .map_err(riccati("estimator"))?;
    let innovation = &measure * &p_prior * measure.transpose() + &v_meas;
    let estimator = innovation
        .lu()
        .solve(&(&measure * &p_prior))
        .ok_or(DesignError::Riccati {
            problem: "estimator",
            error: RiccatiError::Singular("C P C' + V"),
        })?
        .transpose();

    let model = DesignModel {
        a: discrete.a,
        b: discrete.b,
        c: discrete.c,
        measure,
    };
    let closed_loop = eigenvalues(&closed_loop_matrix(&model, &regulator, &estimator))
        .ok_or(DesignError::Eigen)?;
    let largest_modulus = closed_loop.last().map_or(0.0, |l| l.norm());
    if largest_modulus >= 1.0 {
        return Err(DesignError::Unstable { largest_modulus });
    }
    let orbit =
        eigenvalues(&lin.reduced.a.view((0, 0), (6, 6)).into_owned()).ok_or(DesignError::Eigen)?;
    Ok(Design {
        spec: spec.clone(),
        x_op: point.x,
        reduction: lin.reduction,
        model,
        gain: regulator,
        estimator,
        closed_loop,
        orbit,
    })
}

/// Plant and controller in one discrete system, state `[dx; dx-]` (the
/// plant's and the estimator's prediction):
/// `u = -K (dx- + L (C dx - C dx-))`, `dx-[k+1] = A dx+ + B u`.
pub fn closed_loop_matrix(
    model: &DesignModel,
    gain: &DMatrix<f64>,
    estimator: &DMatrix<f64>,
) -> DMatrix<f64> {
    let (a, b, c) = (&model.a, &model.b, &model.measure);
    let n = a.nrows();
    let lc = estimator * c;
    let i_lc = DMatrix::identity(n, n) - &lc;
    let a_bk = a - b * gain;
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(&(a - b * gain * &lc));
    m.view_mut((0, n), (n, n)).copy_from(&(-(b * gain * &i_lc)));
    m.view_mut((n, 0), (n, n)).copy_from(&(&a_bk * &lc));
    m.view_mut((n, n), (n, n)).copy_from(&(&a_bk * &i_lc));
    m
}

impl Design {
    /// The names of the loop inputs, in [`LOOP_INPUTS`] order.
    pub fn loop_names() -> [&'static str; NL] {
        LOOP_INPUTS.map(|i| dfacs_layout::names::U[i])
    }

    /// Scatters loop inputs into a full u (F_E1 stays zero).
    pub fn full_input(du: &DVector<f64>) -> [f64; NU] {
        let mut u = [0.0; NU];
        for (j, &i) in LOOP_INPUTS.iter().enumerate() {
            u[i] = du[j];
        }
        u
    }
}
