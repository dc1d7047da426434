//! The hand-written reference model: the relative right-hand side
//! `dx/dt = f(t, x, u, w, p)` of docs/model.md sections 5-6, generic over the
//! scalar so that it runs on `f64` and on dual numbers (see `jacobian`).
//!
//! Readability comes first; this is the yardstick the generated model is
//! tested against. Notation follows docs/model.md: `t_ab` is `T_A^B`, frames
//! I (inertial), L (LVLH), C (FRF), S (SRF), O (ORF_i), M (MRF_i); `w_xi`
//! is the rate of X relative to I in X components.

use nalgebra::{Matrix3, RealField, SVector, Vector3};

use crate::forces::{AssemblyLoads, Loads, loads, real, real_mat};
use crate::gravity::gravity_difference;
use crate::params::Params;
use crate::rotation::{formation_plane, quaternion_rate, r3, rotation_matrix};
use crate::state::{Control, Disturbance, Joint, NU, NW, NX, State, TestMass};

/// `f(t, x, u, w, p)` on flat vectors (docs/model.md section 4 layout).
pub fn rhs<T: RealField + Copy>(
    t: T,
    x: &SVector<T, NX>,
    u: &SVector<T, NU>,
    w: &SVector<T, NW>,
    p: &Params,
) -> SVector<T, NX> {
    let x = State::from_vector(x);
    let u = Control::from_vector(u);
    let w = Disturbance::from_vector(w);
    derivative(t, &x, &u, &w, p).to_vector()
}

/// `f64` convenience over flat arrays.
pub fn rhs_f64(t: f64, x: &[f64; NX], u: &[f64; NU], w: &[f64; NW], p: &Params) -> [f64; NX] {
    let (x, u, w) = (SVector::from(*x), SVector::from(*u), SVector::from(*w));
    rhs(t, &x, &u, &w, p).into()
}

/// `J^-1` in f64; a singular `J` (rejected by `Params::validate`) gives NaN
/// rather than a panic.
fn inverse<T: RealField + Copy>(j: &Matrix3<f64>) -> Matrix3<T> {
    real_mat(&j.try_inverse().unwrap_or(Matrix3::from_element(f64::NAN)))
}

/// The formation frame C at time t (section 2, eqs. 3-4), in C components.
struct Formation<T: RealField> {
    /// `w_C = w_CL + T_L^C w_LI`, rate of C relative to I.
    w_c: Vector3<T>,
    /// `dw_C = -w_CL x (T_L^C w_LI)`.
    dw_c: Vector3<T>,
    /// Virtual centre from the Sun, `T_L^C (a, 0, 0)`.
    r_o: Vector3<T>,
}

impl<T: RealField + Copy> Formation<T> {
    fn at(t: T, p: &Params) -> Self {
        let n = real::<T>(p.n());
        // T_C^L = P R3(psi_0 + n t).
        let t_cl = formation_plane::<T>() * r3(real::<T>(p.psi_0) + n * t);
        let t_lc = t_cl.transpose();
        let w_cl = Vector3::z() * n;
        let w_li = t_lc * (Vector3::z() * n);
        Self {
            w_c: w_cl + w_li,
            dw_c: -w_cl.cross(&w_li),
            r_o: t_lc * Vector3::new(real::<T>(p.a), T::zero(), T::zero()),
        }
    }
}

/// Spacecraft motion that the assemblies follow.
struct Carrier<T: RealField> {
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
fn assembly_rates<T: RealField + Copy>(
    l: &AssemblyLoads<'_, T>,
    s: &Carrier<T>,
    p: &Params,
) -> (TestMass<T>, Joint<T>) {
    let (tm, oa) = (l.port.tm, l.port.oa);
    let e3 = Vector3::<T>::z();
    let two = T::one() + T::one();
    let t_so = l.t_os.transpose();
    let t_om = rotation_matrix(&tm.q).transpose();
    let j_oa = real_mat::<T>(&l.port.a.j_oa);
    let j_m = real_mat::<T>(&p.j_m);

    // Kinematics (eqs. 13, 14, 17).
    let w_g = e3 * oa.dzeta;
    let w_si = t_so * s.w_si;
    let w_oi = w_g + w_si;
    let w_mi = tm.w + t_om * w_oi;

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
    let dv_m = gravity_difference(real(p.mu), &r_s, &d) + l.f_m / real::<T>(p.m_m)
        - t_so * s.a_s
        - t_so * housing
        - w_oi.cross(&tm.v) * two
        - dw_oi.cross(&l.rho)
        - w_oi.cross(&w_oi.cross(&l.rho));

    // 6. TM attitude (eqs. 15-16), with the w_g term (in dw_OI) that the
    // paper drops.
    let dw_m = inverse::<T>(&p.j_m) * (t_om * l.m_m - w_mi.cross(&(j_m * w_mi)))
        + tm.w.cross(&(t_om * w_oi))
        - t_om * dw_oi;

    let tm_rate = TestMass {
        r: tm.v,
        v: dv_m,
        q: quaternion_rate(&tm.q, &tm.w),
        w: dw_m,
    };
    // 7. d zeta = dzeta.
    let oa_rate = Joint {
        zeta: oa.dzeta,
        dzeta: ddzeta,
    };
    (tm_rate, oa_rate)
}

/// dx/dt as a [`State`] (quaternion slots hold quaternion rates).
pub fn derivative<T: RealField + Copy>(
    t: T,
    x: &State<T>,
    u: &Control<T>,
    w: &Disturbance<T>,
    p: &Params,
) -> State<T> {
    let two = T::one() + T::one();
    let m_s = real::<T>(p.m_s);
    let j_s = real_mat::<T>(&p.j_s);
    let frf = Formation::at(t, p);
    let (w_c, dw_c) = (frf.w_c, frf.dw_c);

    // Spacecraft attitude: T_S^C from q_s, w_SI = w_s + T_C^S w_C (eq. 6).
    let t_sc = rotation_matrix(&x.q_s);
    let t_cs = t_sc.transpose();
    let w_si = x.w_s + t_cs * w_c;

    // Section 5: each assembly's loads, then what the pivots pass to S.
    let Loads {
        f_s,
        m_s: m_s_total,
        assemblies,
    } = loads(x, u, w, p);

    // 1. Spacecraft angular acceleration.
    let dw_si = inverse::<T>(&p.j_s) * (m_s_total - w_si.cross(&(j_s * w_si)));

    // 3. Spacecraft orbit (eq. 5). The gravity difference is taken in C,
    // where the offset is r_s itself; theta_L0 drops out of the relative
    // model.
    let dv_s = gravity_difference(real(p.mu), &frf.r_o, &x.r_s) + t_sc * (f_s / m_s)
        - w_c.cross(&w_c.cross(&x.r_s))
        - dw_c.cross(&x.r_s)
        - w_c.cross(&x.v_s) * two;

    // 4. Spacecraft attitude (eqs. 7-9).
    let dw_s = dw_si + x.w_s.cross(&(t_cs * w_c)) - t_cs * dw_c;

    let carrier = Carrier {
        t_cs,
        w_si,
        dw_si,
        a_s: f_s / m_s,
        r_s: frf.r_o + x.r_s,
    };
    let [(tm1, oa1), (tm2, oa2)] = assemblies.map(|l| assembly_rates(&l, &carrier, p));

    State {
        r_s: x.v_s,
        v_s: dv_s,
        q_s: quaternion_rate(&x.q_s, &x.w_s),
        w_s: dw_s,
        tm: [tm1, tm2],
        oa: [oa1, oa2],
    }
}
