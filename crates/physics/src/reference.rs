//! The hand-written reference model: the relative right-hand side
//! `dx/dt = f(t, x, u, w, p)` of docs/model.md sections 5-6, generic over
//! the scalar so that it runs on f64 and on dual numbers (see
//! [`jacobian`](crate::jacobian)).
//!
//! Readability comes first; this is the yardstick the generated model is
//! tested against. Notation follows docs/model.md: `t_ab` is `T_A^B`, frames
//! I (inertial), L (LVLH), C (FRF), S (SRF), O (ORF_i), M (MRF_i); `w_xi` is
//! the rate of X relative to I in X components.

use nalgebra::{Matrix3, Vector3};

use crate::forces::{AssemblyLoads, Loads, loads};
use crate::frames::Formation;
use crate::gravity::gravity_difference;
use crate::linalg::{inverse, lift_matrix};
use crate::params::Params;
use crate::rotation::{matrix, rate};
use crate::scalar::Real;
use crate::state::{Control, Disturbance, Joint, NU, NW, NX, State, TestMass, quaternion, vector};

/// `f(t, x, u, w, p)` on flat vectors.
pub fn rhs<T: Real>(t: T, x: &[T; NX], u: &[T; NU], w: &[T; NW], p: &Params<f64>) -> [T; NX] {
    let (x, u, w) = (
        State::from_flat(x),
        Control::from_flat(u),
        Disturbance::from_flat(w),
    );
    derivative(t, &x, &u, &w, p).to_flat()
}

/// Spacecraft motion that the assemblies follow.
struct Carrier<T: Real> {
    /// `T_C^S`.
    t_cs: Matrix3<T>,
    /// `w_SI` and `dw_SI` (SRF).
    w_si: Vector3<T>,
    dw_si: Vector3<T>,
    /// Non-gravitational acceleration `F_S/m_S` (SRF).
    a_s: Vector3<T>,
    /// Spacecraft CoM from the Sun, `r_O + r_s` (FRF).
    r_s: Vector3<T>,
}

/// Rates of TM_i and OA_i (section 6, items 2, 5, 6, 7).
fn assembly_rates<T: Real>(
    tm: &TestMass<T>,
    oa: &Joint<T>,
    l: &AssemblyLoads<T>,
    j_oa: &[[f64; 3]; 3],
    s: &Carrier<T>,
    p: &Params<f64>,
) -> (TestMass<T>, Joint<T>) {
    let e3 = Vector3::<T>::z();
    let two = T::from_f64(2.0);
    let (v_m, q_m, w_m) = (vector(tm.v_m), quaternion(tm.q_m), vector(tm.w_m));
    let t_so = l.t_os.transpose();
    let t_om = matrix(&q_m).transpose();
    let j_oa = lift_matrix::<T>(j_oa);
    let j_m = lift_matrix::<T>(&p.j_m);

    // Kinematics (eqs. 13, 14, 17).
    let w_g = e3 * oa.dzeta;
    let w_si = t_so * s.w_si;
    let w_oi = w_g + w_si;
    let w_mi = w_m + t_om * w_oi;

    // 2. OA about its axis (eqs. 18-20); the across-axis torque is the
    // pivot's constraint.
    let c = t_so * s.dw_si - w_g.cross(&w_si);
    let ddzeta = (l.tau_oa - e3.dot(&w_oi.cross(&(j_oa * w_oi))) - e3.dot(&(j_oa * c)))
        / e3.dot(&(j_oa * e3));
    let dw_oi = e3 * ddzeta + c;

    // 5. TM orbit (eq. 12). The gravity difference is taken in O: reference
    // r_S^I, offset T_S^O b_S + rho from S's CoM to the TM.
    let r_s = t_so * (s.t_cs * s.r_s);
    let d = t_so * l.b_s + l.rho;
    let housing = s.dw_si.cross(&l.b_s) + s.w_si.cross(&s.w_si.cross(&l.b_s));
    let dv_m = gravity_difference(T::from_f64(p.mu), &r_s, &d) + l.f_m / T::from_f64(p.m_m)
        - t_so * s.a_s
        - t_so * housing
        - w_oi.cross(&v_m) * two
        - dw_oi.cross(&l.rho)
        - w_oi.cross(&w_oi.cross(&l.rho));

    // 6. TM attitude (eqs. 15-16), with the w_g term (in dw_OI) that the
    // paper drops.
    let dw_m = inverse(&j_m) * (t_om * l.m_m - w_mi.cross(&(j_m * w_mi)))
        + w_m.cross(&(t_om * w_oi))
        - t_om * dw_oi;

    let tm_rate = TestMass {
        r_m: tm.v_m,
        v_m: dv_m.into(),
        q_m: rate(&q_m, &w_m).into(),
        w_m: dw_m.into(),
    };
    // 7. d zeta = dzeta.
    let oa_rate = Joint {
        zeta: oa.dzeta,
        dzeta: ddzeta,
    };
    (tm_rate, oa_rate)
}

/// dx/dt as a [`State`] (quaternion slots hold quaternion rates).
pub fn derivative<T: Real>(
    t: T,
    x: &State<T>,
    u: &Control<T>,
    w: &Disturbance<T>,
    p: &Params<f64>,
) -> State<T> {
    let two = T::from_f64(2.0);
    let m_s = T::from_f64(p.m_s);
    let j_s = lift_matrix::<T>(&p.j_s);
    let frf = Formation::at(t, p);
    let (w_c, dw_c) = (frf.w_c, frf.dw_c);
    let (r_s, v_s, q_s, w_s) = (
        vector(x.r_s),
        vector(x.v_s),
        quaternion(x.q_s),
        vector(x.w_s),
    );

    // Spacecraft attitude: T_S^C from q_s, w_SI = w_s + T_C^S w_C (eq. 6).
    let t_sc = matrix(&q_s);
    let t_cs = t_sc.transpose();
    let w_si = w_s + t_cs * w_c;

    // Section 5: each assembly's loads, then what the pivots pass to S.
    let Loads {
        f_s,
        m_s: m_s_total,
        assemblies,
    } = loads(x, u, w, p);

    // 1. Spacecraft angular acceleration.
    let dw_si = inverse(&j_s) * (m_s_total - w_si.cross(&(j_s * w_si)));

    // 3. Spacecraft orbit (eq. 5). The gravity difference is taken in C,
    // where the offset is r_s itself; theta_L0 drops out of the relative
    // model.
    let dv_s = gravity_difference(T::from_f64(p.mu), &frf.r_o, &r_s) + t_sc * (f_s / m_s)
        - w_c.cross(&w_c.cross(&r_s))
        - dw_c.cross(&r_s)
        - w_c.cross(&v_s) * two;

    // 4. Spacecraft attitude (eqs. 7-9).
    let dw_s = dw_si + w_s.cross(&(t_cs * w_c)) - t_cs * dw_c;

    let carrier = Carrier {
        t_cs,
        w_si,
        dw_si,
        a_s: f_s / m_s,
        r_s: frf.r_o + r_s,
    };
    // NaN where nothing below writes: a state block this reference does not
    // know shows as NaN, never as a silently wrong rate.
    let mut dx = State::from_flat(&[T::from_f64(f64::NAN); NX]);
    dx.r_s = x.v_s;
    dx.v_s = dv_s.into();
    dx.q_s = rate(&q_s, &w_s).into();
    dx.w_s = dw_s.into();
    for (i, l) in assemblies.iter().enumerate() {
        let j_oa = &p.assemblies[i].j_oa;
        (dx.tm[i], dx.oa[i]) = assembly_rates(&x.tm[i], &x.oa[i], l, j_oa, &carrier, p);
    }
    dx
}
