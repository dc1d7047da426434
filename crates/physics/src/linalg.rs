//! The small linear algebra the model needs over any [`Real`].

use nalgebra::{Matrix3, Vector3};

use crate::scalar::Real;

/// The inverse of a 3x3 matrix by its adjugate; a singular matrix (which
/// the parameter rules refuse) gives infinities or NaN rather than a panic.
pub fn inverse<T: Real>(m: &Matrix3<T>) -> Matrix3<T> {
    let c = |r1: usize, r2: usize, c1: usize, c2: usize| {
        m[(r1, c1)] * m[(r2, c2)] - m[(r1, c2)] * m[(r2, c1)]
    };
    let adjugate = Matrix3::new(
        c(1, 2, 1, 2),
        -c(0, 2, 1, 2),
        c(0, 1, 1, 2),
        -c(1, 2, 0, 2),
        c(0, 2, 0, 2),
        -c(0, 1, 0, 2),
        c(1, 2, 0, 1),
        -c(0, 2, 0, 1),
        c(0, 1, 0, 1),
    );
    let det =
        m[(0, 0)] * adjugate[(0, 0)] + m[(0, 1)] * adjugate[(1, 0)] + m[(0, 2)] * adjugate[(2, 0)];
    adjugate / det
}

/// A vector of f64 in the working precision (exact).
pub fn lift<T: Real>(v: &[f64; 3]) -> Vector3<T> {
    Vector3::new(T::from_f64(v[0]), T::from_f64(v[1]), T::from_f64(v[2]))
}

/// A row-major 3x3 matrix of f64 in the working precision (exact).
pub fn lift_matrix<T: Real>(rows: &[[f64; 3]; 3]) -> Matrix3<T> {
    Matrix3::from_fn(|r, c| T::from_f64(rows[r][c]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_of_a_full_matrix() {
        let m = Matrix3::new(370.3, -40.1, 3.2, -40.1, 210.0, 12.0, 3.2, 12.0, 191.7);
        assert!((inverse(&m) * m - Matrix3::identity()).amax() < 1e-15);
    }
}
