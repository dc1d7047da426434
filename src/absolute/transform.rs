//! The non-differential transforms of docs/model.md section 7 between the
//! relative state (the model's) and the absolute state (the arbiter's), in
//! any precision.
//!
//! The absolute state uses the relative state's 43 slots: spacecraft
//! `r_S^I, v_S^I` (IRF), `q_SI`, `w_SI` (SRF); per test mass `r_M^I, v_M^I`
//! (IRF), `q_MI`, `w_MI` (MRF); per OA `zeta, dzeta`.

use nalgebra::{Matrix3, Vector3, Vector4};

use super::algebra::{lift, quat_conj, quat_mul, quat_normalize, quat_to_matrix, r3};
use super::frames::Formation;
use crate::params::Params;
use crate::real::Real;
use crate::state::NX;

/// Where each block sits in a 43-entry state (docs/model.md section 4).
pub(super) mod slot {
    pub const R_S: usize = 0;
    pub const V_S: usize = 3;
    pub const Q_S: usize = 6;
    pub const W_S: usize = 10;
    /// Test mass i's blocks start at `TM[i]`: r +0, v +3, q +6, w +10.
    pub const TM: [usize; 2] = [13, 26];
    /// OA i's zeta at `OA[i]`, dzeta at `OA[i] + 1`.
    pub const OA: [usize; 2] = [39, 41];
}

pub(super) fn vec3<T: Real>(x: &[T; NX], at: usize) -> Vector3<T> {
    Vector3::new(x[at], x[at + 1], x[at + 2])
}

pub(super) fn vec4<T: Real>(x: &[T; NX], at: usize) -> Vector4<T> {
    Vector4::new(x[at], x[at + 1], x[at + 2], x[at + 3])
}

pub(super) fn put<T: Real>(x: &mut [T; NX], at: usize, v: &[T]) {
    x[at..at + v.len()].copy_from_slice(v);
}

/// The rotation `q3(g) = (cos g/2, 0, 0, sin g/2)`.
fn q3<T: Real>(g: T) -> Vector4<T> {
    let half = g * T::ratio(1, 2);
    Vector4::new(half.cos(), T::zero(), T::zero(), half.sin())
}

/// Assembly i's joint: `T_O^S`, its quaternion, and the rate dzeta.
pub(super) struct Joint<T: Real> {
    pub t_os: Matrix3<T>,
    pub q_os: Vector4<T>,
    pub dzeta: T,
}

impl<T: Real> Joint<T> {
    pub fn of(x: &[T; NX], i: usize, p: &Params) -> Self {
        let (zeta, dzeta) = (x[slot::OA[i]], x[slot::OA[i] + 1]);
        let gamma = T::from_f64(p.assemblies[i].gamma0) + zeta;
        Joint {
            t_os: r3(gamma),
            q_os: q3(gamma),
            dzeta,
        }
    }

    /// `w_OI = w_g + T_S^O w_SI`.
    pub fn w_oi(&self, w_si: &Vector3<T>) -> Vector3<T> {
        Vector3::new(T::zero(), T::zero(), self.dzeta) + self.t_os.transpose() * w_si
    }
}

/// Absolute state from the relative state at time t.
pub fn to_absolute<T: Real>(t: T, x: &[T; NX], p: &Params) -> [T; NX] {
    let frf = Formation::at(t, p);
    let r_s = vec3(x, slot::R_S);
    let v_s = vec3(x, slot::V_S);
    let q_s = vec4(x, slot::Q_S);
    let w_s = vec3(x, slot::W_S);
    let t_sc = quat_to_matrix(&q_s);
    let r_si = frf.r_o + frf.t_ci * r_s;
    let v_si = frf.v_o + frf.t_ci * (v_s + frf.w_c.cross(&r_s));
    let q_si = quat_mul(&frf.q_ci, &q_s);
    let w_si = w_s + t_sc.transpose() * frf.w_c;
    let t_si = frf.t_ci * t_sc;

    let mut abs = *x;
    put(&mut abs, slot::R_S, r_si.as_slice());
    put(&mut abs, slot::V_S, v_si.as_slice());
    put(&mut abs, slot::Q_S, q_si.as_slice());
    put(&mut abs, slot::W_S, w_si.as_slice());
    for i in 0..2 {
        let at = slot::TM[i];
        let a = &p.assemblies[i];
        let joint = Joint::of(x, i, p);
        let (r_m, v_m, q_m, w_m) = (
            vec3(x, at),
            vec3(x, at + 3),
            vec4(x, at + 6),
            vec3(x, at + 10),
        );
        let rho = lift::<T>(&a.b_m) + r_m;
        let b_s = lift::<T>(&a.b_s);
        let w_oi = joint.w_oi(&w_si);
        let t_oi = t_si * joint.t_os;
        let r_mi = r_si + t_si * (b_s + joint.t_os * rho);
        let v_mi = v_si + t_si * w_si.cross(&b_s) + t_oi * (v_m + w_oi.cross(&rho));
        let q_oi = quat_mul(&quat_normalize(&q_si), &joint.q_os);
        let q_mi = quat_mul(&q_oi, &q_m);
        let w_mi = w_m + quat_to_matrix(&q_m).transpose() * w_oi;
        put(&mut abs, at, r_mi.as_slice());
        put(&mut abs, at + 3, v_mi.as_slice());
        put(&mut abs, at + 6, q_mi.as_slice());
        put(&mut abs, at + 10, w_mi.as_slice());
    }
    abs
}

/// Relative state from the absolute state at time t.
pub fn to_relative<T: Real>(t: T, abs: &[T; NX], p: &Params) -> [T; NX] {
    let frf = Formation::at(t, p);
    let r_si = vec3(abs, slot::R_S);
    let v_si = vec3(abs, slot::V_S);
    let q_si = vec4(abs, slot::Q_S);
    let w_si = vec3(abs, slot::W_S);
    let t_ic = frf.t_ci.transpose();
    let r_s = t_ic * (r_si - frf.r_o);
    let v_s = t_ic * (v_si - frf.v_o) - frf.w_c.cross(&r_s);
    let q_s = quat_mul(&quat_conj(&frf.q_ci), &q_si);
    let w_s = w_si - quat_to_matrix(&q_s).transpose() * frf.w_c;
    let t_is = quat_to_matrix(&q_si).transpose();

    let mut x = *abs;
    put(&mut x, slot::R_S, r_s.as_slice());
    put(&mut x, slot::V_S, v_s.as_slice());
    put(&mut x, slot::Q_S, q_s.as_slice());
    put(&mut x, slot::W_S, w_s.as_slice());
    for i in 0..2 {
        let at = slot::TM[i];
        let a = &p.assemblies[i];
        let joint = Joint::of(abs, i, p);
        let (r_mi, v_mi, q_mi, w_mi) = (
            vec3(abs, at),
            vec3(abs, at + 3),
            vec4(abs, at + 6),
            vec3(abs, at + 10),
        );
        let t_so = joint.t_os.transpose();
        let t_io = t_so * t_is;
        let b_s = lift::<T>(&a.b_s);
        let b_m = lift::<T>(&a.b_m);
        let r_m = t_io * (r_mi - r_si) - t_so * b_s - b_m;
        let rho = b_m + r_m;
        let w_oi = joint.w_oi(&w_si);
        let v_m = t_io * (v_mi - v_si) - t_so * w_si.cross(&b_s) - w_oi.cross(&rho);
        let q_oi = quat_mul(&quat_normalize(&q_si), &joint.q_os);
        let q_m = quat_mul(&quat_conj(&q_oi), &q_mi);
        let w_m = w_mi - quat_to_matrix(&q_m).transpose() * w_oi;
        put(&mut x, at, r_m.as_slice());
        put(&mut x, at + 3, v_m.as_slice());
        put(&mut x, at + 6, q_m.as_slice());
        put(&mut x, at + 10, w_m.as_slice());
    }
    x
}
