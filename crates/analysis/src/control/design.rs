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

use core::fmt;

use dfacs_core::blocks::{self, Block};
use dfacs_core::error::Num;
use dfacs_core::layout::names;
use dfacs_core::params::Params;
use dfacs_core::state::{NU, NX};
use dfacs_core::{Classified, Kind};
use nalgebra::{Complex, DMatrix, DVector};

use super::eigenvalues;
use super::riccati::{RiccatiError, gain, solve_dare};
use crate::linear::discrete::{DiscreteError, zoh};
use crate::linear::reduction::reduced_block;
use crate::linear::{Affine, LinearizeError, OperatingPoint, Reduction, linearize};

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
    pub bandwidth: Bandwidths,
    /// Estimator bandwidth over control bandwidth, per loop.
    pub estimator_ratio: f64,
    pub limits: Limits,
}

/// What a loop input is, which fixes its limit and the mass or inertia it
/// acts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Actuator {
    ThrustForce,
    ThrustTorque,
    ElectrostaticForce,
    ElectrostaticTorque,
    OaTorque,
}

/// What loop a measured coordinate closes, which fixes its bandwidth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Loop {
    DragFree,
    SpacecraftAttitude,
    Suspension,
    TmAttitude,
    Oa,
}

/// One entry of u the loops drive.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopInput {
    /// Its index in u.
    pub index: usize,
    pub actuator: Actuator,
    /// The mass or inertia it acts on [kg or kg m^2]: it scales the input to
    /// an acceleration.
    pub inertia: f64,
}

/// One measured coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// Its index in the design state.
    pub index: usize,
    pub closes: Loop,
}

/// The design's structure, found in the generated layout: the design
/// states, the loop inputs and the measured coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Structure {
    /// The reduced states of the design model, in order: all but the
    /// spacecraft orbit (r_s, v_s).
    pub states: Vec<usize>,
    /// The entries of u the loops drive, in u order (all but TM_1's
    /// electrostatic force: TM_1 flies free in translation).
    pub inputs: Vec<LoopInput>,
    /// The measured coordinates, in design-state order: the spacecraft
    /// attitude in FRF, each test mass's position and attitude in its
    /// housing, each OA angle.
    pub measured: Vec<Measured>,
}

/// A block's member key and instance, or its name and no instance.
fn role(block: &Block) -> (&'static str, Option<usize>) {
    (blocks::key(block), block.member.map(|m| m.instance))
}

impl Structure {
    /// The structure of the loops for the parameters `p` (the inertias).
    pub fn of(p: &Params<f64>) -> Self {
        let diagonal = |m: &[[f64; 3]; 3], k: usize| m[k % 3][k % 3];
        let mut inputs = Vec::new();
        for block in &blocks::U {
            let loop_input = |k: usize| -> Option<(Actuator, f64)> {
                Some(match role(block) {
                    ("F_T", None) => (Actuator::ThrustForce, p.m_s),
                    ("M_T", None) => (Actuator::ThrustTorque, diagonal(&p.j_s, k)),
                    ("F_E", Some(i)) if i > 1 => (Actuator::ElectrostaticForce, p.m_m),
                    ("M_E", Some(_)) => (Actuator::ElectrostaticTorque, diagonal(&p.j_m, k)),
                    ("tau", Some(i)) => (Actuator::OaTorque, p.assemblies.get(i - 1)?.j_oa[2][2]),
                    _ => return None,
                })
            };
            for k in 0..block.len {
                if let Some((actuator, inertia)) = loop_input(k) {
                    inputs.push(LoopInput {
                        index: block.start + k,
                        actuator,
                        inertia,
                    });
                }
            }
        }
        let mut states = Vec::new();
        let mut measured = Vec::new();
        for block in &blocks::X {
            let Some(reduced) = reduced_block(block) else {
                continue;
            };
            let closes = match role(block) {
                ("r_s" | "v_s", None) => continue,
                ("q_s", None) => Some(Loop::SpacecraftAttitude),
                ("r_M", Some(1)) => Some(Loop::DragFree),
                ("r_M", Some(_)) => Some(Loop::Suspension),
                ("q_M", Some(_)) => Some(Loop::TmAttitude),
                ("zeta", Some(_)) => Some(Loop::Oa),
                _ => None,
            };
            for r in reduced.range {
                if let Some(closes) = closes {
                    measured.push(Measured {
                        index: states.len(),
                        closes,
                    });
                }
                states.push(r);
            }
        }
        Self {
            states,
            inputs,
            measured,
        }
    }

    /// The names of the loop inputs, in order.
    pub fn input_names(&self) -> Vec<&'static str> {
        self.inputs
            .iter()
            .map(|i| names::U.get(i.index).copied().unwrap_or("?"))
            .collect()
    }
}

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
                write!(
                    f,
                    "{field} must be positive and finite, got {}",
                    Num(*value)
                )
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

impl Classified for DesignError {
    fn kind(&self) -> Kind {
        match self {
            DesignError::Setting { .. } | DesignError::Unstable { .. } => Kind::Input,
            DesignError::Linearize(e) => e.kind(),
            _ => Kind::Failure,
        }
    }
}

/// The discrete design model `dx[k+1] = A dx[k] + B du[k] + c`, `y = C dx`,
/// in the reduced error coordinates about the nominal operating point.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignModel {
    pub a: DMatrix<f64>,
    /// Columns for the loop inputs ([`Structure::inputs`]), physical units.
    pub b: DMatrix<f64>,
    /// The affine term over one sample.
    pub c: DVector<f64>,
    /// Selects the measured coordinates ([`Structure::measured`]).
    pub measure: DMatrix<f64>,
}

/// A designed LQG controller.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    pub spec: LqgSpec,
    /// The design states, loop inputs and measurements.
    pub structure: Structure,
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

/// The continuous design model: rows and columns of the reduced model.
fn continuous_design_model(reduced: &Affine, structure: &Structure) -> Affine {
    let rows = &structure.states;
    let columns: Vec<usize> = structure.inputs.iter().map(|i| i.index).collect();
    Affine {
        a: reduced.a.select_rows(rows).select_columns(rows),
        b: reduced.b.select_rows(rows).select_columns(&columns),
        e: DMatrix::zeros(rows.len(), 0),
        c: reduced.c.select_rows(rows),
        states: rows
            .iter()
            .filter_map(|&r| reduced.states.get(r).cloned())
            .collect(),
    }
}

fn measurement_matrix(structure: &Structure) -> DMatrix<f64> {
    let mut c = DMatrix::zeros(structure.measured.len(), structure.states.len());
    for (j, m) in structure.measured.iter().enumerate() {
        c[(j, m.index)] = 1.0;
    }
    c
}

fn riccati(problem: &'static str) -> impl Fn(RiccatiError) -> DesignError {
    move |error| DesignError::Riccati { problem, error }
}

/// Designs the controller for `params` at the nominal operating point.
pub fn design(params: &Params<f64>, spec: &LqgSpec) -> Result<Design, DesignError> {
    spec.check()?;
    let ts = spec.sample_period;
    let structure = Structure::of(params);
    let point = OperatingPoint::nominal(params, 0.0);
    let lin = linearize(params, &point).map_err(DesignError::Linearize)?;
    let continuous = continuous_design_model(&lin.reduced, &structure);
    let discrete = zoh(&continuous, ts).map_err(DesignError::Discrete)?;
    let measure = measurement_matrix(&structure);
    let (n_inputs, n_measured) = (structure.inputs.len(), structure.measured.len());
    let bandwidths: Vec<f64> = structure
        .measured
        .iter()
        .map(|m| spec.bandwidth(m.closes))
        .collect();

    // Inputs scaled to accelerations: u = S u'.
    let inertias: Vec<f64> = structure.inputs.iter().map(|i| i.inertia).collect();
    let scale = DMatrix::from_diagonal(&DVector::from_vec(inertias));
    let b_scaled = &discrete.b * &scale;
    let w4 = DVector::from_iterator(n_measured, bandwidths.iter().map(|w| w.powi(4)));
    let q = measure.transpose() * DMatrix::from_diagonal(&w4) * &measure;
    let r = DMatrix::identity(n_inputs, n_inputs);
    let x_reg = solve_dare(&discrete.a, &b_scaled, &q, &r).map_err(riccati("regulator"))?;
    let gain_scaled = gain(&discrete.a, &b_scaled, &r, &x_reg).map_err(riccati("regulator"))?;
    let regulator = &scale * gain_scaled;

    // Estimator: W = Ts B' B'^T, V = 1/(Ts (ratio w)^4) (continuous
    // intensities over one sample).
    let b_cont_scaled = &continuous.b * &scale;
    let w_process = &b_cont_scaled * b_cont_scaled.transpose() * ts;
    let v_meas = DMatrix::from_diagonal(&DVector::from_iterator(
        n_measured,
        bandwidths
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
    /// Scatters loop inputs into a full u (the rest stays zero).
    pub fn full_input(&self, du: &DVector<f64>) -> [f64; NU] {
        let mut u = [0.0; NU];
        for (input, v) in self.structure.inputs.iter().zip(du.iter()) {
            if let Some(slot) = u.get_mut(input.index) {
                *slot = *v;
            }
        }
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two assemblies give the 17 loops of the design: their inputs and
    /// measured coordinates, by name.
    #[test]
    fn the_structure_comes_from_the_layout() {
        let s = Structure::of(&Params::taiji());
        let inputs: Vec<String> = s.input_names().iter().map(|n| n.to_string()).collect();
        let expected: Vec<String> = ["F_T", "M_T", "M_E1", "F_E2", "M_E2"]
            .iter()
            .flat_map(|b| (1..=3).map(move |k| format!("{b}.{k}")))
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
