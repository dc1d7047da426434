//! The non-differential transforms of docs/model.md section 7 between the
//! relative state (the model's) and the absolute state (the arbiter's), in
//! any precision.

use nalgebra::{Matrix3, Vector3, Vector4};

use crate::frames::Inertial;
use crate::linalg::lift;
use crate::params::{Assembly, Params};
use crate::rotation::{conjugate, matrix, mul, normalize, q3, r3};
use crate::scalar::Real;
use crate::state::{ASSEMBLIES, Joint, NX, State, quaternion, vector};

/// Assembly i's joint: `T_O^S`, its quaternion, and the rate dzeta.
pub(super) struct JointFrame<T: Real> {
    pub t_os: Matrix3<T>,
    pub q_os: Vector4<T>,
    pub dzeta: T,
}

impl<T: Real> JointFrame<T> {
    pub fn of(joint: &Joint<T>, a: &Assembly<f64>) -> Self {
        let gamma = T::from_f64(a.gamma0) + joint.zeta;
        JointFrame {
            t_os: r3(gamma),
            q_os: q3(gamma),
            dzeta: joint.dzeta,
        }
    }

    /// `w_OI = w_g + T_S^O w_SI`.
    pub fn w_oi(&self, w_si: &Vector3<T>) -> Vector3<T> {
        Vector3::new(T::zero(), T::zero(), self.dzeta) + self.t_os.transpose() * w_si
    }

    /// `T_S^O dw_SI - w_g x T_S^O w_SI`: the OA's angular acceleration
    /// (ORF) apart from `ddzeta e3`, carried by the spacecraft.
    pub fn carried_acceleration(&self, w_si: &Vector3<T>, dw_si: &Vector3<T>) -> Vector3<T> {
        let t_so = self.t_os.transpose();
        let w_g = Vector3::new(T::zero(), T::zero(), self.dzeta);
        t_so * dw_si - w_g.cross(&(t_so * w_si))
    }
}

/// Absolute state from the relative state at time t.
pub fn to_absolute<T: Real>(t: T, x: &[T; NX], p: &Params<f64>) -> [T; NX] {
    let frf = Inertial::at(t, p);
    let w_c = frf.formation.w_c;
    let rel = State::from_flat(x);
    let (r_s, v_s, q_s, w_s) = (
        vector(rel.r_s),
        vector(rel.v_s),
        quaternion(rel.q_s),
        vector(rel.w_s),
    );
    let t_sc = matrix(&q_s);
    let r_si = frf.r_o + frf.t_ci * r_s;
    let v_si = frf.v_o + frf.t_ci * (v_s + w_c.cross(&r_s));
    let q_si = mul(&frf.q_ci, &q_s);
    let w_si = w_s + t_sc.transpose() * w_c;
    let t_si = frf.t_ci * t_sc;

    let mut abs = rel;
    abs.r_s = r_si.into();
    abs.v_s = v_si.into();
    abs.q_s = q_si.into();
    abs.w_s = w_si.into();
    for i in 0..ASSEMBLIES {
        let a = &p.assemblies[i];
        let tm = &rel.tm[i];
        let joint = JointFrame::of(&rel.oa[i], a);
        let (r_m, v_m, q_m, w_m) = (
            vector(tm.r_m),
            vector(tm.v_m),
            quaternion(tm.q_m),
            vector(tm.w_m),
        );
        let rho = lift::<T>(&a.b_m) + r_m;
        let b_s = lift::<T>(&a.b_s);
        let w_oi = joint.w_oi(&w_si);
        let t_oi = t_si * joint.t_os;
        let r_mi = r_si + t_si * (b_s + joint.t_os * rho);
        let v_mi = v_si + t_si * w_si.cross(&b_s) + t_oi * (v_m + w_oi.cross(&rho));
        let q_oi = mul(&normalize(&q_si), &joint.q_os);
        let q_mi = mul(&q_oi, &q_m);
        let w_mi = w_m + matrix(&q_m).transpose() * w_oi;
        let out = &mut abs.tm[i];
        out.r_m = r_mi.into();
        out.v_m = v_mi.into();
        out.q_m = q_mi.into();
        out.w_m = w_mi.into();
    }
    abs.to_flat()
}

/// Relative state from the absolute state at time t.
pub fn to_relative<T: Real>(t: T, abs: &[T; NX], p: &Params<f64>) -> [T; NX] {
    let frf = Inertial::at(t, p);
    let w_c = frf.formation.w_c;
    let a_state = State::from_flat(abs);
    let (r_si, v_si, q_si, w_si) = (
        vector(a_state.r_s),
        vector(a_state.v_s),
        quaternion(a_state.q_s),
        vector(a_state.w_s),
    );
    let t_ic = frf.t_ci.transpose();
    let r_s = t_ic * (r_si - frf.r_o);
    let v_s = t_ic * (v_si - frf.v_o) - w_c.cross(&r_s);
    let q_s = mul(&conjugate(&frf.q_ci), &q_si);
    let w_s = w_si - matrix(&q_s).transpose() * w_c;
    let t_is = matrix(&q_si).transpose();

    let mut rel = a_state;
    rel.r_s = r_s.into();
    rel.v_s = v_s.into();
    rel.q_s = q_s.into();
    rel.w_s = w_s.into();
    for i in 0..ASSEMBLIES {
        let a = &p.assemblies[i];
        let tm = &a_state.tm[i];
        let joint = JointFrame::of(&a_state.oa[i], a);
        let (r_mi, v_mi, q_mi, w_mi) = (
            vector(tm.r_m),
            vector(tm.v_m),
            quaternion(tm.q_m),
            vector(tm.w_m),
        );
        let t_so = joint.t_os.transpose();
        let t_io = t_so * t_is;
        let b_s = lift::<T>(&a.b_s);
        let b_m = lift::<T>(&a.b_m);
        let r_m = t_io * (r_mi - r_si) - t_so * b_s - b_m;
        let rho = b_m + r_m;
        let w_oi = joint.w_oi(&w_si);
        let v_m = t_io * (v_mi - v_si) - t_so * w_si.cross(&b_s) - w_oi.cross(&rho);
        let q_oi = mul(&normalize(&q_si), &joint.q_os);
        let q_m = mul(&conjugate(&q_oi), &q_mi);
        let w_m = w_mi - matrix(&q_m).transpose() * w_oi;
        let out = &mut rel.tm[i];
        out.r_m = r_m.into();
        out.v_m = v_m.into();
        out.q_m = q_m.into();
        out.w_m = w_m.into();
    }
    rel.to_flat()
}
