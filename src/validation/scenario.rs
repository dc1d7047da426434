//! The paper's validation scenario (its section 4.2, tables 1-2; docs/model.md
//! section 9): Taiji parameters free-floating and uncontrolled, a perturbed
//! nominal state, constant disturbances.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::params::Params;
use crate::relative::ConstantInputs;
use crate::state::{NU, NW, NX, State};

/// How a case integrates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    /// Classic RK4 with this step [s], on both paths.
    Rk4 { step: f64 },
    /// Dormand-Prince 5(4) on the relative path, with output every
    /// `OUTPUT_INTERVAL`; the absolute path is the DOP853 arbiter.
    DormandPrince,
}

/// One row of the paper's table 1 with its table-2 figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Case {
    pub number: u8,
    pub integrator: Integrator,
    /// Span [s].
    pub span: f64,
    /// The paper's largest TM position [m] and velocity [m/s] differences.
    pub paper_position: f64,
    pub paper_velocity: f64,
}

/// One day [s].
pub const DAY: f64 = 86_400.0;
/// 365.25 days.
pub const YEAR: f64 = 31_557_600.0;
/// Grid on which adaptive runs are compared [s].
pub const OUTPUT_INTERVAL: f64 = 1000.0;

/// docs/model.md section 9.
pub const CASES: [Case; 5] = [
    Case {
        number: 1,
        integrator: Integrator::Rk4 { step: 1000.0 },
        span: YEAR,
        paper_position: 8.477e-3,
        paper_velocity: 1.670e-9,
    },
    Case {
        number: 2,
        integrator: Integrator::Rk4 { step: 5000.0 },
        span: YEAR,
        paper_position: 5.089e-3,
        paper_velocity: 1.000e-9,
    },
    Case {
        number: 3,
        integrator: Integrator::Rk4 { step: 10000.0 },
        span: YEAR,
        paper_position: 1.881e-2,
        paper_velocity: 3.529e-9,
    },
    Case {
        number: 4,
        integrator: Integrator::DormandPrince,
        span: YEAR,
        paper_position: 1.044e-2,
        paper_velocity: 1.758e-9,
    },
    Case {
        number: 5,
        integrator: Integrator::DormandPrince,
        span: DAY,
        paper_position: 6.258e-5,
        paper_velocity: 2.1377e-11,
    },
];

/// `Params::taiji()` with every coupling matrix of eq. 21 and the flexure
/// set to zero: free-floating and slow enough for 10000 s RK4 steps.
pub fn params() -> Params {
    let mut p = Params::taiji();
    for a in &mut p.assemblies {
        for m in [
            &mut a.s_tt,
            &mut a.s_rt,
            &mut a.s_tr,
            &mut a.s_rr,
            &mut a.d_tt,
            &mut a.d_rr,
        ] {
            *m = Matrix3::zeros();
        }
        a.k_p = 0.0;
        a.c_p = 0.0;
    }
    p
}

fn turned(
    q: &nalgebra::Quaternion<f64>,
    axis: Vector3<f64>,
    angle: f64,
) -> nalgebra::Quaternion<f64> {
    q * UnitQuaternion::from_scaled_axis(axis.normalize() * angle).into_inner()
}

/// The nominal operating point plus the paper scenario's offsets.
pub fn initial_state(p: &Params) -> [f64; NX] {
    let mut x = State::nominal(p);
    x.r_s += Vector3::new(1000.0, -2000.0, 500.0);
    x.v_s += Vector3::new(1e-3, -5e-4, 2e-4);
    x.q_s = turned(&x.q_s, Vector3::new(1.0, 1.0, 1.0), 1e-5);
    x.w_s = Vector3::new(1e-8, -2e-8, 5e-9);
    x.tm[0].r = Vector3::new(1e-6, -2e-6, 5e-7);
    x.tm[1].r = Vector3::new(-1e-6, 5e-7, 2e-6);
    for tm in &mut x.tm {
        tm.v = Vector3::new(1e-9, -1e-9, 5e-10);
        tm.w = Vector3::new(1e-8, 0.0, -1e-8);
    }
    x.tm[0].q = turned(&x.tm[0].q, Vector3::x(), 1e-5);
    x.tm[1].q = turned(&x.tm[1].q, Vector3::y(), 1e-5);
    x.oa[0].zeta = 1e-4;
    x.oa[1].zeta = -1e-4;
    x.oa[0].dzeta = 1e-9;
    x.oa[1].dzeta = -1e-9;
    x.to_array()
}

/// u = 0; constant disturbance forces on S and both TMs, no torques.
pub fn inputs() -> ConstantInputs {
    let mut w = [0.0; NW];
    w[0..3].copy_from_slice(&[5e-6, -3e-6, 2e-5]);
    w[6..9].copy_from_slice(&[1e-13, -2e-13, 5e-14]);
    w[12..15].copy_from_slice(&[-1e-13, 1e-13, 2e-13]);
    ConstantInputs { u: [0.0; NU], w }
}
