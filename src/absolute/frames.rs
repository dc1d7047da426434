//! The frames of docs/model.md section 2 as seen from the inertial frame, in any
//! precision: LVLH and FRF attitudes and rates, the virtual centre's motion.

use nalgebra::{Matrix3, Vector3, Vector4};

use super::algebra::{quat_mul, r3};
use crate::params::Params;
use crate::real::Real;

/// The formation at one time t, everything in the working precision.
pub struct Formation<T: Real> {
    /// `T_C^I = T_L^I T_C^L`.
    pub t_ci: Matrix3<T>,
    /// `q_CI = q3(theta_L0 + n t) (x) q_P (x) q3(psi_0 + n t)`.
    pub q_ci: Vector4<T>,
    /// `w_C`: rate of FRF relative to IRF, FRF components.
    pub w_c: Vector3<T>,
    /// Virtual centre position and velocity (IRF).
    pub r_o: Vector3<T>,
    pub v_o: Vector3<T>,
}

impl<T: Real> Formation<T> {
    pub fn at(t: T, p: &Params) -> Self {
        let (mu, a) = (T::from_f64(p.mu), T::from_f64(p.a));
        let n = (mu / (a * a * a)).sqrt();
        let theta = T::from_f64(p.theta_l0) + n * t;
        let psi = T::from_f64(p.psi_0) + n * t;
        let (zero, half) = (T::zero(), T::ratio(1, 2));
        let sqrt3_2 = T::from_f64(3.0).sqrt() * half;
        // P = [e_a e_b e_a x e_b], e_a = (1/2, 0, sqrt3/2), e_b = (0, -1, 0).
        let p_matrix = Matrix3::new(
            half,
            zero,
            sqrt3_2, //
            zero,
            -T::one(),
            zero, //
            sqrt3_2,
            zero,
            -half,
        );
        let t_li = r3(theta);
        let t_cl = p_matrix * r3(psi);
        let t_ci = t_li * t_cl;
        let q3 = |g: T| Vector4::new((g * half).cos(), zero, zero, (g * half).sin());
        let q_p = Vector4::new(zero, sqrt3_2, zero, half);
        let q_ci = quat_mul(&quat_mul(&q3(theta), &q_p), &q3(psi));
        let n_axis = Vector3::new(zero, zero, n);
        let w_c = n_axis + t_cl.transpose() * n_axis;
        Formation {
            t_ci,
            q_ci,
            w_c,
            r_o: t_li * Vector3::new(a, zero, zero),
            v_o: t_li * Vector3::new(zero, n * a, zero),
        }
    }
}
