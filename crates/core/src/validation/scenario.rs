//! The paper's validation scenario (its section 4.2, tables 1-2; docs/model.md
//! section 9): Taiji parameters free-floating and uncontrolled, a perturbed
//! nominal state, constant disturbances.

use dfacs_physics::inputs::ConstantInputs;
use dfacs_physics::params::Params;
use dfacs_physics::rotation::{from_rotation_vector, mul};
use dfacs_physics::state::{Disturbance, NU, NW, NX, nominal, quaternion};
use nalgebra::Vector3;

/// How a case integrates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CaseMethod {
    /// Classic RK4 with this step \[s\], on both paths.
    Rk4 {
        /// The step \[s\].
        step: f64,
    },
    /// Dormand-Prince 5(4) on the relative path, with output every
    /// `OUTPUT_INTERVAL`; the absolute path is the DOP853 arbiter.
    DormandPrince,
}

/// One row of the paper's table 1 with its table-2 figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Case {
    /// The case's number in the paper's table 1, from 1.
    pub number: u8,
    /// How both paths integrate it.
    pub integrator: CaseMethod,
    /// Span \[s\].
    pub span: f64,
    /// The paper's largest TM position difference (table 2) \[m\].
    pub paper_position: f64,
    /// The paper's largest TM velocity difference (table 2) [m/s].
    pub paper_velocity: f64,
}

/// One day \[s\].
pub const DAY: f64 = 86_400.0;
/// 365.25 days.
pub const YEAR: f64 = 31_557_600.0;
/// Grid on which adaptive runs are compared \[s\].
pub const OUTPUT_INTERVAL: f64 = 1000.0;

/// docs/model.md section 9.
pub const CASES: [Case; 5] = [
    Case {
        number: 1,
        integrator: CaseMethod::Rk4 { step: 1000.0 },
        span: YEAR,
        paper_position: 8.477e-3,
        paper_velocity: 1.670e-9,
    },
    Case {
        number: 2,
        integrator: CaseMethod::Rk4 { step: 5000.0 },
        span: YEAR,
        paper_position: 5.089e-3,
        paper_velocity: 1.000e-9,
    },
    Case {
        number: 3,
        integrator: CaseMethod::Rk4 { step: 10000.0 },
        span: YEAR,
        paper_position: 1.881e-2,
        paper_velocity: 3.529e-9,
    },
    Case {
        number: 4,
        integrator: CaseMethod::DormandPrince,
        span: YEAR,
        paper_position: 1.044e-2,
        paper_velocity: 1.758e-9,
    },
    Case {
        number: 5,
        integrator: CaseMethod::DormandPrince,
        span: DAY,
        paper_position: 6.258e-5,
        paper_velocity: 2.1377e-11,
    },
];

/// `Params::taiji()` with every coupling matrix of eq. 21 and the flexure
/// set to zero: free-floating and slow enough for 10000 s RK4 steps.
pub fn params() -> Params<f64> {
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
            *m = [[0.0; 3]; 3];
        }
        a.k_p = 0.0;
        a.c_p = 0.0;
    }
    p
}

/// `q` turned by `angle` about the body axis along `axis`.
fn turned(q: [f64; 4], axis: [f64; 3], angle: f64) -> [f64; 4] {
    let axis = Vector3::from(axis);
    mul(
        &quaternion(q),
        &from_rotation_vector(&(axis / axis.norm() * angle)),
    )
    .into()
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    core::array::from_fn(|i| a[i] + b[i])
}

/// The nominal operating point plus the paper scenario's offsets.
pub fn initial_state(p: &Params<f64>) -> [f64; NX] {
    let mut x = nominal(p);
    x.r_s = add(x.r_s, [1000.0, -2000.0, 500.0]);
    x.v_s = add(x.v_s, [1e-3, -5e-4, 2e-4]);
    x.q_s = turned(x.q_s, [1.0, 1.0, 1.0], 1e-5);
    x.w_s = [1e-8, -2e-8, 5e-9];
    let [tm1, tm2] = &mut x.tm;
    tm1.r_m = [1e-6, -2e-6, 5e-7];
    tm2.r_m = [-1e-6, 5e-7, 2e-6];
    for tm in &mut x.tm {
        tm.v_m = [1e-9, -1e-9, 5e-10];
        tm.w_m = [1e-8, 0.0, -1e-8];
    }
    let [tm1, tm2] = &mut x.tm;
    tm1.q_m = turned(tm1.q_m, [1.0, 0.0, 0.0], 1e-5);
    tm2.q_m = turned(tm2.q_m, [0.0, 1.0, 0.0], 1e-5);
    let [oa1, oa2] = &mut x.oa;
    (oa1.zeta, oa2.zeta) = (1e-4, -1e-4);
    (oa1.dzeta, oa2.dzeta) = (1e-9, -1e-9);
    x.to_flat()
}

/// u = 0; constant disturbance forces on S and both TMs, no torques.
pub fn inputs() -> ConstantInputs {
    let mut w = Disturbance::from_flat(&[0.0; NW]);
    w.f_ds = [5e-6, -3e-6, 2e-5];
    let [tm1, tm2] = &mut w.tm;
    tm1.f_dm = [1e-13, -2e-13, 5e-14];
    tm2.f_dm = [-1e-13, 1e-13, 2e-13];
    ConstantInputs {
        u: [0.0; NU],
        w: w.to_flat(),
    }
}
