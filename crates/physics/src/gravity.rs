//! Point-mass gravity and its differences without cancellation
//! (docs/model.md section 6, Battin's f(q) form of Encke's method).

use nalgebra::Vector3;

use crate::scalar::Real;

/// `g(r) = -mu r / |r|^3`.
pub fn gravity<T: Real>(mu: T, r: &Vector3<T>) -> Vector3<T> {
    let r2 = r.dot(r);
    r * (-mu / (r2 * r2.sqrt()))
}

/// Battin's `f(q) = (1+q)^(3/2) - 1 = q (3 + 3q + q^2) / (1 + (1+q)^(3/2))`,
/// free of cancellation for small `q`.
pub fn battin_f<T: Real>(q: T) -> T {
    let three = T::from_f64(3.0);
    let s = T::one() + q;
    q * (three + three * q + q * q) / (T::one() + s * s.sqrt())
}

/// `g(r + d) - g(r)` from the small offset `d`:
/// `-mu / (|r|^3 (1+q)^(3/2)) (d - f(q) r)`, `q = d.(d + 2r) / |r|^2`.
/// Its relative error is that of the inputs, however small `d` is.
pub fn gravity_difference<T: Real>(mu: T, r: &Vector3<T>, d: &Vector3<T>) -> Vector3<T> {
    let r2 = r.dot(r);
    let rn = r2.sqrt();
    let q = d.dot(&(d + r * T::from_f64(2.0))) / r2;
    let s = T::one() + q;
    (d - r * battin_f(q)) * (-mu / (rn * r2 * s * s.sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn difference_matches_direct_form_where_that_is_accurate() {
        let mu = 1.3e20;
        let r = Vector3::new(1.2e11, -0.8e11, 0.3e11);
        let d = Vector3::new(3e10, 1e10, -2e10);
        let direct = gravity(mu, &(r + d)) - gravity(mu, &r);
        let diff = gravity_difference(mu, &r, &d);
        assert!((diff - direct).amax() <= 1e-13 * direct.amax());
    }

    #[test]
    fn small_offset_gives_the_tidal_term() {
        // For |d| << |r|: g(r+d) - g(r) = -mu/|r|^3 (d - 3 (d.r) r/|r|^2).
        let mu = 1.3e20;
        let r = Vector3::new(1.5e11, 0.0, 0.0);
        let d = Vector3::new(0.1, 0.2, -0.3);
        let k = mu / 1.5e11f64.powi(3);
        let tidal = Vector3::new(2.0 * k * 0.1, -k * 0.2, k * 0.3);
        let diff = gravity_difference(mu, &r, &d);
        assert!((diff - tidal).amax() <= 1e-11 * tidal.amax());
    }
}
