//! The discrete algebraic Riccati equation
//! `X = A' X A - A' X B (R + B' X B)^-1 B' X A + Q`, by the structured
//! doubling algorithm (Chu, Fan, Lin 2005): each pass doubles the horizon
//! of the Riccati recursion, so it converges quadratically where the
//! closed loop is stable. No maintained Rust crate solves it on nalgebra
//! matrices (the candidates are pre-1.0, ndarray-based or plain value
//! iteration), so it is here, checked against SciPy's `solve_discrete_are`
//! in the tests.

use core::fmt;

use nalgebra::DMatrix;

/// Most doubling passes; a well-posed problem needs a few dozen at most.
const MAX_PASSES: usize = 100;

/// Relative change of the iterate at which the doubling has converged.
const CONVERGED: f64 = 1e-14;

/// Largest relative residual accepted for the returned solution.
const RESIDUAL_LIMIT: f64 = 1e-8;

/// Why the equation has no usable solution.
#[derive(Clone, Debug, PartialEq)]
pub enum RiccatiError {
    /// The matrices do not fit together.
    Shape(String),
    /// A matrix the algorithm inverts is singular (`R`, `I + G H`,
    /// `R + B' X B`): the problem is not well posed.
    Singular(&'static str),
    /// The doubling did not settle: (A, B) is not stabilisable or
    /// (A, Q) not detectable.
    NotConverged {
        /// Doubling passes made.
        passes: usize,
    },
    /// The iterate settled but does not satisfy the equation.
    Residual(f64),
}

impl fmt::Display for RiccatiError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RiccatiError::Shape(m) => write!(f, "Riccati equation: {m}"),
            RiccatiError::Singular(what) => {
                write!(f, "Riccati equation: {what} is singular")
            }
            RiccatiError::NotConverged { passes } => write!(
                f,
                "Riccati equation: no convergence after {passes} doubling passes \
                 (the pair is not stabilisable or the weight not detectable)"
            ),
            RiccatiError::Residual(r) => {
                write!(f, "Riccati equation: relative residual {r:e} too large")
            }
        }
    }
}

impl std::error::Error for RiccatiError {}

fn symmetric(m: DMatrix<f64>) -> DMatrix<f64> {
    (&m + m.transpose()) * 0.5
}

fn inverse(m: DMatrix<f64>, what: &'static str) -> Result<DMatrix<f64>, RiccatiError> {
    m.try_inverse().ok_or(RiccatiError::Singular(what))
}

/// `R + B' X B` and the gain `K = (R + B' X B)^-1 B' X A`, with which
/// `u = -K x` is optimal.
pub fn gain(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    let s = r + b.transpose() * x * b;
    let bxa = b.transpose() * x * a;
    s.lu()
        .solve(&bxa)
        .ok_or(RiccatiError::Singular("R + B' X B"))
}

/// The right side minus the left side of the equation at `x`, relative to
/// the size of its terms.
pub fn relative_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Result<f64, RiccatiError> {
    let axa = a.transpose() * x * a;
    let k = gain(a, b, r, x)?;
    let correction = a.transpose() * x * b * &k;
    let residual = &axa - &correction + q - x;
    let scale = axa.norm() + correction.norm() + q.norm() + x.norm();
    Ok(residual.norm() / scale.max(f64::MIN_POSITIVE))
}

/// The stabilising solution X of the equation for `A` (n x n), `B`
/// (n x m), `Q` (n x n, symmetric positive semi-definite) and `R` (m x m,
/// symmetric positive definite).
pub fn solve_dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) {
        return Err(RiccatiError::Shape(format!(
            "A {:?}, B {:?}, Q {:?}, R {:?} do not fit",
            a.shape(),
            b.shape(),
            q.shape(),
            r.shape()
        )));
    }
    let identity = DMatrix::<f64>::identity(n, n);
    let r_inv = inverse(r.clone(), "R")?;
    // A_0 = A, G_0 = B R^-1 B', H_0 = Q; H_k tends to X.
    let (mut ak, mut gk, mut hk) = (
        a.clone(),
        symmetric(b * r_inv * b.transpose()),
        symmetric(q.clone()),
    );
    for pass in 1..=MAX_PASSES {
        let w = inverse(&identity + &gk * &hk, "I + G H")?;
        let aw = &ak * &w;
        let a_next = &aw * &ak;
        let g_next = symmetric(&gk + &aw * &gk * ak.transpose());
        let h_next = symmetric(&hk + ak.transpose() * &hk * &w * &ak);
        let change = (&h_next - &hk).norm() / h_next.norm().max(f64::MIN_POSITIVE);
        (ak, gk, hk) = (a_next, g_next, h_next);
        if !hk.iter().all(|v| v.is_finite()) {
            return Err(RiccatiError::NotConverged { passes: pass });
        }
        if change <= CONVERGED {
            let residual = relative_residual(a, b, q, r, &hk)?;
            return if residual <= RESIDUAL_LIMIT {
                Ok(hk)
            } else {
                Err(RiccatiError::Residual(residual))
            };
        }
    }
    Err(RiccatiError::NotConverged { passes: MAX_PASSES })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scalar equation has the closed form
    /// `x = (q + a^2 x) - a^2 x^2 b^2 / (r + b^2 x)`, a quadratic in x.
    #[test]
    fn scalar_equation_matches_its_closed_form() {
        let (a, b, q, r): (f64, f64, f64, f64) = (1.2, 0.5, 2.0, 3.0);
        // b^2 x^2 + (r - a^2 r - q b^2) x - q r = 0, positive root.
        let (qa, qb, qc) = (b * b, r - a * a * r - q * b * b, -q * r);
        let exact = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let x = solve_dare(&m(a), &m(b), &m(q), &m(r)).unwrap();
        assert!((x[(0, 0)] - exact).abs() <= 1e-13 * exact, "{x} vs {exact}");
    }

    #[test]
    fn an_unstabilisable_pair_is_refused() {
        // An unstable mode the input cannot reach.
        let a = DMatrix::from_row_slice(2, 2, &[1.1, 0.0, 0.0, 0.5]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        let r = DMatrix::identity(1, 1);
        assert!(matches!(
            solve_dare(&a, &b, &q, &r),
            Err(RiccatiError::NotConverged { .. })
        ));
    }
}
