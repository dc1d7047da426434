//! Rotations and quaternion kinematics (docs/model.md section 2), over any
//! [`Real`]. `T_B^A` maps B components to A components. Quaternions are
//! Hamilton, scalar first, held as `Vector4` `(q0, q1, q2, q3)` like the flat
//! layout; `q` of body B relative to frame A gives `T_B^A`.

use nalgebra::{Matrix3, Vector3, Vector4};

use crate::scalar::Real;

/// `R3(g)`, rotation about the third axis: `T_B^A` of a frame B turned by
/// `g` about A3.
pub fn r3<T: Real>(g: T) -> Matrix3<T> {
    let (s, c) = g.sin_cos();
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(c, -s, o, s, c, o, o, o, l)
}

/// `q3(g) = (cos g/2, 0, 0, sin g/2)`, the quaternion of [`r3`].
pub fn q3<T: Real>(g: T) -> Vector4<T> {
    let (s, c) = (g * T::ratio(1, 2)).sin_cos();
    Vector4::new(c, T::zero(), T::zero(), s)
}

/// `a (x) b`.
pub fn mul<T: Real>(a: &Vector4<T>, b: &Vector4<T>) -> Vector4<T> {
    Vector4::new(
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    )
}

/// `q*`.
pub fn conjugate<T: Real>(q: &Vector4<T>) -> Vector4<T> {
    Vector4::new(q[0], -q[1], -q[2], -q[3])
}

/// `q / |q|`.
pub fn normalize<T: Real>(q: &Vector4<T>) -> Vector4<T> {
    q / q.dot(q).sqrt()
}

/// `T_B^A` of the quaternion `q` of B relative to A, built from `q/|q|`
/// (one division by `|q|^2`), so that it is a rotation off the unit sphere
/// too.
pub fn matrix<T: Real>(q: &Vector4<T>) -> Matrix3<T> {
    let s = T::from_f64(2.0) / q.dot(q);
    let (q0, q1, q2, q3) = (q[0], q[1], q[2], q[3]);
    let one = T::one();
    Matrix3::new(
        one - s * (q2 * q2 + q3 * q3),
        s * (q1 * q2 - q0 * q3),
        s * (q1 * q3 + q0 * q2),
        s * (q1 * q2 + q0 * q3),
        one - s * (q1 * q1 + q3 * q3),
        s * (q2 * q3 - q0 * q1),
        s * (q1 * q3 - q0 * q2),
        s * (q2 * q3 + q0 * q1),
        one - s * (q1 * q1 + q2 * q2),
    )
}

/// Quaternion kinematics `dq = 1/2 q (x) (0, w)` (eq. 9) with the
/// unnormalised `q` and `w` the body rate in body components.
pub fn rate<T: Real>(q: &Vector4<T>, w: &Vector3<T>) -> Vector4<T> {
    mul(q, &Vector4::new(T::zero(), w[0], w[1], w[2])) * T::ratio(1, 2)
}

/// The small-angle attitude `theta = 2 (q1, q2, q3)` of `q/|q|` (section 5).
pub fn small_angles<T: Real>(q: &Vector4<T>) -> Vector3<T> {
    let s = T::from_f64(2.0) / q.dot(q).sqrt();
    Vector3::new(q[1] * s, q[2] * s, q[3] * s)
}

/// The attitude error `2 vec(q_ref* (x) q/|q|)` of `q` from `q_ref` in the
/// body frame of `q_ref`, taken the short way round (`q` and `-q` are one
/// attitude) \[rad\].
pub fn attitude_error<T: Real>(q_ref: &Vector4<T>, q: &Vector4<T>) -> Vector3<T> {
    let mut error = mul(&conjugate(q_ref), q);
    if error[0] < T::zero() {
        error = -error;
    }
    small_angles(&error)
}

/// The unit quaternion of the rotation vector `v` (axis times angle, rad).
pub fn from_rotation_vector<T: Real>(v: &Vector3<T>) -> Vector4<T> {
    let angle = v.dot(v).sqrt();
    if angle == T::zero() {
        return Vector4::new(T::one(), T::zero(), T::zero(), T::zero());
    }
    let (s, c) = (angle * T::ratio(1, 2)).sin_cos();
    let axis = v * (s / angle);
    Vector4::new(c, axis[0], axis[1], axis[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn r3_is_the_matrix_of_q3() {
        let g: f64 = 0.7;
        assert!(close(matrix(&q3(g)).as_slice(), r3(g).as_slice(), 1e-15));
    }

    #[test]
    fn matrix_agrees_with_nalgebra_off_the_unit_sphere() {
        let q = Vector4::new(0.3, -1.2, 0.5, 2.0);
        let unit = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            q[0], q[1], q[2], q[3],
        ));
        let expected = unit.to_rotation_matrix().into_inner();
        assert!(close(matrix(&q).as_slice(), expected.as_slice(), 1e-15));
    }

    #[test]
    fn rate_is_half_q_times_w() {
        let (q, w) = (
            Vector4::new(0.3, -1.2, 0.5, 2.0),
            Vector3::new(0.1, -0.4, 0.9),
        );
        let expected = nalgebra::Quaternion::new(q[0], q[1], q[2], q[3])
            * nalgebra::Quaternion::from_imag(w)
            * 0.5;
        let expected = [expected.w, expected.i, expected.j, expected.k];
        assert!(close(rate(&q, &w).as_slice(), &expected, 1e-15));
    }

    #[test]
    fn rotation_vector_and_attitude_error_invert_each_other() {
        let q_ref = normalize(&Vector4::new(0.3, -1.2, 0.5, 2.0));
        let v = Vector3::new(2e-4_f64, -1e-4, 5e-5);
        for sign in [1.0, -1.0] {
            let q = mul(&q_ref, &from_rotation_vector(&v)) * sign;
            let e = attitude_error(&q_ref, &q);
            let angle: f64 = v.norm();
            let expected = v * (2.0 * (angle / 2.0).sin() / angle);
            // The error's vector part is the difference of products of
            // order-one entries: a few ulps of one.
            assert!(close(e.as_slice(), expected.as_slice(), 1e-15), "{e:?}");
        }
        let unit = from_rotation_vector(&Vector3::new(0.3, 0.2, -0.1));
        assert!((unit.dot(&unit) - 1.0).abs() < 1e-15);
    }
}
