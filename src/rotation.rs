//! Rotations and quaternion kinematics (docs/model.md section 2), generic over
//! the scalar. `T_B^A` maps B components to A components.

use nalgebra::{Matrix3, Quaternion, RealField, Vector3};

/// `R3(g)`, rotation about the third axis: `T_B^A` of a frame B turned by
/// `g` about A3.
pub fn r3<T: RealField + Copy>(g: T) -> Matrix3<T> {
    let (s, c) = g.sin_cos();
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(c, -s, o, s, c, o, o, o, l)
}

/// `P = [e_a e_b e_a x e_b]`: FRF axes at `psi = 0` in LVLH components,
/// `e_a = (1/2, 0, sqrt(3)/2)`, `e_b = (0, -1, 0)`, so the plane is tilted
/// 60 deg and `e_a x e_b = (sqrt(3)/2, 0, -1/2)`.
pub fn formation_plane<T: RealField + Copy>() -> Matrix3<T> {
    let half = nalgebra::convert::<f64, T>(0.5);
    let h3 = nalgebra::convert::<f64, T>(3.0).sqrt() * half;
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(half, o, h3, o, -l, o, h3, o, -half)
}

/// `T_B^A` of the Hamilton quaternion `q = (q0, q1, q2, q3)` of B relative
/// to A, built from `q/|q|` so it is a rotation off the unit sphere too.
pub fn rotation_matrix<T: RealField + Copy>(q: &Quaternion<T>) -> Matrix3<T> {
    let s = T::one() / q.norm();
    let (q0, q1, q2, q3) = (q.w * s, q.i * s, q.j * s, q.k * s);
    let (l, two) = (T::one(), T::one() + T::one());
    Matrix3::new(
        l - two * (q2 * q2 + q3 * q3),
        two * (q1 * q2 - q0 * q3),
        two * (q1 * q3 + q0 * q2),
        two * (q1 * q2 + q0 * q3),
        l - two * (q1 * q1 + q3 * q3),
        two * (q2 * q3 - q0 * q1),
        two * (q1 * q3 - q0 * q2),
        two * (q2 * q3 + q0 * q1),
        l - two * (q1 * q1 + q2 * q2),
    )
}

/// Quaternion kinematics `dq = 1/2 q (x) (0, w)` with the unnormalised `q`
/// and `w` the body rate in body components (eq. 9).
pub fn quaternion_rate<T: RealField + Copy>(q: &Quaternion<T>, w: &Vector3<T>) -> Quaternion<T> {
    let half = nalgebra::convert::<f64, T>(0.5);
    let (q0, q1, q2, q3) = (q.w, q.i, q.j, q.k);
    let (w1, w2, w3) = (w.x, w.y, w.z);
    Quaternion::new(
        -(q1 * w1 + q2 * w2 + q3 * w3) * half,
        (q0 * w1 + q2 * w3 - q3 * w2) * half,
        (q0 * w2 + q3 * w1 - q1 * w3) * half,
        (q0 * w3 + q1 * w2 - q2 * w1) * half,
    )
}

/// Small-angle attitude `theta = 2 (q1, q2, q3)` of `q/|q|` (section 5).
pub fn small_angles<T: RealField + Copy>(q: &Quaternion<T>) -> Vector3<T> {
    let s = (T::one() + T::one()) / q.norm();
    Vector3::new(q.i * s, q.j * s, q.k * s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn r3_is_the_matrix_of_q3() {
        let g: f64 = 0.7;
        let q = Quaternion::new((g / 2.0).cos(), 0.0, 0.0, (g / 2.0).sin());
        assert_relative_eq!(rotation_matrix(&q), r3(g), epsilon = 1e-15);
    }

    #[test]
    fn rotation_matrix_agrees_with_nalgebra_off_the_unit_sphere() {
        let q = Quaternion::new(0.3, -1.2, 0.5, 2.0);
        let unit = nalgebra::UnitQuaternion::from_quaternion(q);
        assert_relative_eq!(
            rotation_matrix(&q),
            unit.to_rotation_matrix().into_inner(),
            epsilon = 1e-15
        );
    }

    #[test]
    fn quaternion_rate_is_half_q_times_w() {
        let q = Quaternion::new(0.3, -1.2, 0.5, 2.0);
        let w = Vector3::new(0.1, -0.4, 0.9);
        let expected = q * Quaternion::from_imag(w) * 0.5;
        assert_relative_eq!(quaternion_rate(&q, &w), expected, epsilon = 1e-15);
    }

    #[test]
    fn formation_plane_is_the_quaternion_q_p() {
        let h3 = 3f64.sqrt() / 2.0;
        let q_p = Quaternion::new(0.0, h3, 0.0, 0.5);
        assert_relative_eq!(rotation_matrix(&q_p), formation_plane(), epsilon = 1e-15);
    }
}
