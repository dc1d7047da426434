//! The frames of docs/model.md section 2: LVLH about the virtual centre on
//! its circular orbit, and the formation frame FRF, tilted 60 deg and turning
//! at the orbit rate; their rates (eqs. 3-4) and, for the absolute path,
//! their attitudes and the centre's motion in the inertial frame IRF.

use nalgebra::{Matrix3, Vector3, Vector4};

use crate::params::Params;
use crate::rotation::{mul, q3, r3};
use crate::scalar::Real;

/// `P = [e_a e_b e_a x e_b]`: FRF axes at `psi = 0` in LVLH components,
/// `e_a = (1/2, 0, sqrt(3)/2)`, `e_b = (0, -1, 0)`, so the plane is tilted
/// 60 deg and `e_a x e_b = (sqrt(3)/2, 0, -1/2)`.
pub fn plane<T: Real>() -> Matrix3<T> {
    let half = T::ratio(1, 2);
    let h3 = T::from_f64(3.0).sqrt() * half;
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(half, o, h3, o, -l, o, h3, o, -half)
}

/// `q_P = (0, sqrt(3)/2, 0, 1/2)`, the quaternion of [`plane`].
pub fn plane_quaternion<T: Real>() -> Vector4<T> {
    let half = T::ratio(1, 2);
    Vector4::new(T::zero(), T::from_f64(3.0).sqrt() * half, T::zero(), half)
}

/// The mean motion of the virtual centre, `n = sqrt(mu/a^3)` [rad/s].
pub fn mean_motion<T: Real>(p: &Params<f64>) -> T {
    let (mu, a) = (T::from_f64(p.mu), T::from_f64(p.a));
    (mu / (a * a * a)).sqrt()
}

/// FRF at time t, in FRF components.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Formation<T: Real> {
    /// The mean motion `n` [rad/s].
    pub n: T,
    /// `T_C^L = P R3(psi_0 + n t)`.
    pub t_cl: Matrix3<T>,
    /// `w_C = w_CL + T_L^C w_LI`, the rate of FRF relative to IRF (eq. 3).
    pub w_c: Vector3<T>,
    /// `dw_C = -w_CL x (T_L^C w_LI)` (eq. 4).
    pub dw_c: Vector3<T>,
    /// The virtual centre from the Sun, `T_L^C (a, 0, 0)`.
    pub r_o: Vector3<T>,
}

impl<T: Real> Formation<T> {
    /// FRF at time `t` since the epoch \[s\], for the parameters `p`.
    pub fn at(t: T, p: &Params<f64>) -> Self {
        let n = mean_motion::<T>(p);
        let t_cl = plane::<T>() * r3(T::from_f64(p.psi_0) + n * t);
        let t_lc = t_cl.transpose();
        let w_cl = Vector3::new(T::zero(), T::zero(), n);
        let w_li = t_lc * w_cl;
        Self {
            n,
            t_cl,
            w_c: w_cl + w_li,
            dw_c: -w_cl.cross(&w_li),
            r_o: t_lc * Vector3::new(T::from_f64(p.a), T::zero(), T::zero()),
        }
    }
}

/// The formation at time t seen from IRF (the absolute path, section 7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial<T: Real> {
    /// FRF at the same time, in FRF components.
    pub formation: Formation<T>,
    /// `T_L^I = R3(theta_L0 + n t)`.
    pub t_li: Matrix3<T>,
    /// `T_C^I = T_L^I T_C^L`.
    pub t_ci: Matrix3<T>,
    /// `q_CI = q3(theta_L0 + n t) (x) q_P (x) q3(psi_0 + n t)`.
    pub q_ci: Vector4<T>,
    /// The virtual centre's position `T_L^I (a, 0, 0)` in IRF \[m\].
    pub r_o: Vector3<T>,
    /// The virtual centre's velocity `T_L^I (0, n a, 0)` in IRF [m/s].
    pub v_o: Vector3<T>,
}

impl<T: Real> Inertial<T> {
    /// The formation seen from IRF at time `t` since the epoch \[s\].
    pub fn at(t: T, p: &Params<f64>) -> Self {
        let formation = Formation::at(t, p);
        let n = formation.n;
        let theta = T::from_f64(p.theta_l0) + n * t;
        let psi = T::from_f64(p.psi_0) + n * t;
        let t_li = r3(theta);
        let a = T::from_f64(p.a);
        let zero = T::zero();
        Self {
            t_li,
            t_ci: t_li * formation.t_cl,
            q_ci: mul(&mul(&q3(theta), &plane_quaternion()), &q3(psi)),
            r_o: t_li * Vector3::new(a, zero, zero),
            v_o: t_li * Vector3::new(zero, n * a, zero),
            formation,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation::matrix;

    #[test]
    fn the_plane_is_its_quaternion_and_a_rotation() {
        let (p, q) = (plane::<f64>(), matrix(&plane_quaternion::<f64>()));
        assert!((p - q).amax() < 1e-15);
        assert!((p * p.transpose() - Matrix3::identity()).amax() < 1e-15);
        assert!((p.determinant() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn inertial_attitude_is_its_quaternion_and_the_centre_circles() {
        let p = Params::taiji();
        let f = Inertial::<f64>::at(1.0e6, &p);
        assert!((matrix(&f.q_ci) - f.t_ci).amax() < 1e-15);
        assert!((f.r_o.norm() / p.a - 1.0).abs() < 1e-15);
        // v_O = w_LI x r_O, |v_O| = n a.
        let n = f.formation.n;
        let w_li = Vector3::new(0.0, 0.0, n);
        assert!((w_li.cross(&f.r_o) - f.v_o).amax() <= 1e-12 * f.v_o.norm());
    }
}
