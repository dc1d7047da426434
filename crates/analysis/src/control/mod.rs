//! Closed-loop DFACS: the controller designed on the linear model
//! ([`design`]), the discrete Riccati solver it uses ([`riccati`]), its
//! stability margins ([`margins`]) and the sampled control law that flies
//! it on the nonlinear model ([`lqg`]).

pub mod design;
pub mod lqg;
pub mod margins;
pub mod riccati;

use nalgebra::{Complex, DMatrix};

pub use design::{Design, DesignError, LqgSpec, design};

/// Eigenvalues of a square matrix, by modulus; `None` if the iteration
/// fails or the matrix is not finite.
pub(crate) fn eigenvalues(a: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    if !a.is_square() || a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut values: Vec<Complex<f64>> = faer::Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
        .eigenvalues()
        .ok()?
        .into_iter()
        .map(|l| Complex::new(l.re, l.im))
        .collect();
    values.sort_by(|x, y| x.norm().total_cmp(&y.norm()).then(x.im.total_cmp(&y.im)));
    Some(values)
}
