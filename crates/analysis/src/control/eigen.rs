//! Eigenvalues of the sampled loops' matrices, balanced first: the design,
//! the loop model and the loop shapes read their poles through it.

use nalgebra::{Complex, DMatrix};

/// `D^-1 A D` with D diagonal powers of two that bring each row's and
/// column's off-diagonal 1-norms together (Parlett and Reinsch 1969, as
/// LAPACK's `dgebal` scales): exact, eigenvalues unchanged, and the
/// eigenvalue iteration's backward error ~eps |A| no longer swamps the
/// small entries of a badly scaled matrix (metres and radians beside
/// newtons per metre).
fn balanced(a: &DMatrix<f64>) -> DMatrix<f64> {
    let mut a = a.clone();
    let n = a.nrows();
    for _ in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let c: f64 = (0..n).filter(|&j| j != i).map(|j| a[(j, i)].abs()).sum();
            let r: f64 = (0..n).filter(|&j| j != i).map(|j| a[(i, j)].abs()).sum();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let (mut c_scaled, mut f, s) = (c, 1.0f64, c + r);
            while c_scaled < r / 2.0 {
                f *= 2.0;
                c_scaled *= 4.0;
            }
            while c_scaled >= r * 2.0 {
                f /= 2.0;
                c_scaled /= 4.0;
            }
            if (c_scaled + r) / f < 0.95 * s {
                converged = false;
                a.column_mut(i).scale_mut(f);
                a.row_mut(i).unscale_mut(f);
            }
        }
        if converged {
            break;
        }
    }
    a
}

/// Eigenvalues of a square matrix, by modulus; `None` if the iteration
/// fails or the matrix is not finite.
pub(crate) fn eigenvalues(a: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    if !a.is_square() || a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let a = balanced(a);
    let mut values: Vec<Complex<f64>> = faer::Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
        .eigenvalues()
        .ok()?
        .into_iter()
        .map(|l| Complex::new(l.re, l.im))
        .collect();
    values.sort_by(|x, y| x.norm().total_cmp(&y.norm()).then(x.im.total_cmp(&y.im)));
    Some(values)
}
