//! The loop shapes of a sampled loop at the plant input, on the unit
//! circle `z = e^(i w Ts)` up to the Nyquist frequency, for any
//! [`StateSpace`] controller on a [`SampledPlant`] with its delays. With
//! `G(z) = K(z) P(z)` (the plant input fed back to itself, `u = G u`):
//!
//! - the return ratio of loop j, broken at input j with the others closed,
//!   `L_j = -(G_jj + G_jr (I - G_rr)^-1 G_rj)`;
//! - the input sensitivity `S = (I - G)^-1`, of a disturbance added at the
//!   plant input to the input, and the complementary sensitivity
//!   `T = -G (I - G)^-1`, of it to the controller's command; their
//!   diagonals per loop.
//!
//! The three are computed each its own way, so `S_j + T_j = 1` and
//! `S_j = 1 / (1 + L_j)` (the Schur complement) check the arithmetic.

use nalgebra::{Complex, DMatrix};

use super::loop_model::{LoopError, SampledPlant, read_by};
use super::state_space::StateSpace;

/// Frequencies per decade of the loop shapes and the margins read off them.
const PER_DECADE: usize = 400;
/// Lowest frequency [rad/s]: below the slowest loop dynamics (the
/// test-mass stiffness at 1.4e-3 rad/s) by two decades.
const LOWEST: f64 = 1e-5;

pub(crate) type CMatrix = DMatrix<Complex<f64>>;

pub(crate) fn complex(m: &DMatrix<f64>) -> CMatrix {
    m.map(|v| Complex::new(v, 0.0))
}

/// `C (z I - A)^-1 B + D` at `z`; `None` if z is a pole.
pub(crate) fn response(
    a: &CMatrix,
    b: &CMatrix,
    c: &CMatrix,
    d: &CMatrix,
    z: Complex<f64>,
) -> Option<CMatrix> {
    let n = a.nrows();
    let shifted = CMatrix::identity(n, n) * z - a;
    Some(c * shifted.lu().solve(b)? + d)
}

/// `PER_DECADE` log-spaced frequencies from `LOWEST` to below the Nyquist
/// frequency of period `ts` [rad/s].
pub fn frequencies(ts: f64) -> Vec<f64> {
    let nyquist = std::f64::consts::PI / ts;
    let decades = (nyquist / LOWEST).log10();
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = (decades * PER_DECADE as f64).ceil() as usize;
    #[allow(clippy::cast_precision_loss)]
    (0..n)
        .map(|k| LOWEST * 10f64.powf(decades * k as f64 / n as f64))
        .collect()
}

/// Return ratio of loop j with the others closed, from `G`.
fn return_ratio(g: &CMatrix, j: usize) -> Option<Complex<f64>> {
    let n = g.nrows();
    let rest: Vec<usize> = (0..n).filter(|&i| i != j).collect();
    let g_rr = g.select_rows(&rest).select_columns(&rest);
    let g_rj = g.select_rows(&rest).column(j).into_owned();
    let g_jr = g.row(j).select_columns(&rest);
    let closed = (CMatrix::identity(n - 1, n - 1) - g_rr).lu().solve(&g_rj)?;
    Some(-(g[(j, j)] + (g_jr * closed)[(0, 0)]))
}

/// Each loop's `L`, `S` and `T` at each frequency; NaN where the frequency
/// is a pole of the plant, the controller or the closed loop.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopShapes {
    /// Sample period [s].
    pub ts: f64,
    /// [rad/s]
    pub omega: Vec<f64>,
    /// The loops, by the plant input they break at (`F_T_1`, ...).
    pub inputs: Vec<String>,
    /// `[loop][frequency]`.
    pub l: Vec<Vec<Complex<f64>>>,
    pub s: Vec<Vec<Complex<f64>>>,
    pub t: Vec<Vec<Complex<f64>>>,
}

/// The loop shapes of `controller` closing the loop on `plant` (whose
/// inputs are its outputs) at `omega` [rad/s].
pub fn loop_shapes(
    plant: &SampledPlant,
    controller: &StateSpace,
    omega: &[f64],
) -> Result<LoopShapes, LoopError> {
    let ts = plant.ts;
    let cy = read_by(plant, controller)?;
    let (a, b, c) = (complex(&plant.a), complex(&plant.b), complex(&cy));
    let loops = controller.outputs.len();
    let zero = CMatrix::zeros(cy.nrows(), loops);
    let [ac, bc, cc, dc] =
        [&controller.a, &controller.b, &controller.c, &controller.d].map(complex);
    let nan = Complex::new(f64::NAN, f64::NAN);
    let mut shapes = LoopShapes {
        ts,
        omega: omega.to_vec(),
        inputs: controller.outputs.clone(),
        l: (0..loops)
            .map(|_| Vec::with_capacity(omega.len()))
            .collect(),
        s: (0..loops)
            .map(|_| Vec::with_capacity(omega.len()))
            .collect(),
        t: (0..loops)
            .map(|_| Vec::with_capacity(omega.len()))
            .collect(),
    };
    let identity = CMatrix::identity(loops, loops);
    for w in omega {
        let z = Complex::from_polar(1.0, w * ts);
        let g = response(&ac, &bc, &cc, &dc, z)
            .zip(response(&a, &b, &c, &zero, z))
            .map(|(k, p)| k * p);
        let sensitivity = g.as_ref().and_then(|g| (&identity - g).lu().try_inverse());
        for j in 0..loops {
            let l = g.as_ref().and_then(|g| return_ratio(g, j));
            shapes.l[j].push(l.unwrap_or(nan));
            let (s, t) = match (&g, &sensitivity) {
                (Some(g), Some(s)) => (s[(j, j)], -(g.row(j) * s.column(j))[(0, 0)]),
                _ => (nan, nan),
            };
            shapes.s[j].push(s);
            shapes.t[j].push(t);
        }
    }
    Ok(shapes)
}
