//! Central-difference Jacobians and their comparison with exact ones, with
//! the rounding floor that finite differences cannot get below.

use dfacs_core::blocks;
use dfacs_core::state::NX;
use nalgebra::{SMatrix, SVector};

/// Central differences `(f(v + h e_j) - f(v - h e_j)) / (2h)` of `f` in each
/// entry of `v`. The step is `h_j = 1e-6 max(|v_j|, 1)`: relative for the
/// large entries (r_s ~ 1e9 m), absolute 1e-6 otherwise; f is at most
/// quadratic in rates and loads and smooth in angles, so the truncation
/// error is O(h^2) ~ 1e-12 relative. The step is rounded to what v + h
/// represents.
pub fn central_differences<const N: usize>(
    v: &SVector<f64, N>,
    f: impl Fn(&SVector<f64, N>) -> SVector<f64, NX>,
) -> (SMatrix<f64, NX, N>, [f64; N]) {
    let mut jac = SMatrix::<f64, NX, N>::zeros();
    let mut steps = [0.0; N];
    for j in 0..N {
        let h = 1e-6 * v[j].abs().max(1.0);
        let (mut plus, mut minus) = (*v, *v);
        plus[j] += h;
        minus[j] -= h;
        let width = plus[j] - minus[j];
        jac.set_column(j, &((f(&plus) - f(&minus)) / width));
        steps[j] = width / 2.0;
    }
    (jac, steps)
}

/// Rounding floor of a central difference, relative to `|f_block| / h`:
/// f is rounded to ~1e-16 of its largest intermediate terms, which exceed
/// the result by up to ~1e3 where terms cancel (dv_s), and the difference
/// quotient divides that by h.
pub const ROUNDING: f64 = 1e4 * f64::EPSILON;

/// Compares two Jacobians column by column, each row block scaled by the
/// largest |exact| entry of that block in that column (1e-6 relative), with
/// the absolute floor `ROUNDING |f_block| / h` for the rounding of the
/// differences. Returns the worst ratio error / allowed (<= 1 passes).
pub fn compare<const N: usize>(
    exact: &SMatrix<f64, NX, N>,
    fd: &SMatrix<f64, NX, N>,
    f: &SVector<f64, NX>,
    steps: &[f64; N],
    what: &str,
) -> f64 {
    let mut worst = (0.0, String::new());
    for j in 0..N {
        for b in &blocks::X {
            let rows = blocks::range(b);
            let scale = rows
                .clone()
                .map(|i| exact[(i, j)].abs())
                .fold(0.0, f64::max);
            let f_scale = rows.clone().map(|i| f[i].abs()).fold(0.0, f64::max);
            let allowed = 1e-6 * scale + ROUNDING * f_scale / steps[j] + 1e-300;
            for i in rows {
                let ratio = (exact[(i, j)] - fd[(i, j)]).abs() / allowed;
                if ratio > worst.0 || ratio.is_nan() {
                    worst = (
                        if ratio.is_nan() { f64::INFINITY } else { ratio },
                        format!(
                            "{what}[{i}, {j}] ({}): exact {:e}, differences {:e}",
                            b.name,
                            exact[(i, j)],
                            fd[(i, j)]
                        ),
                    );
                }
            }
        }
    }
    println!("{what}: worst error/allowed {:.3e} at {}", worst.0, worst.1);
    worst.0
}
