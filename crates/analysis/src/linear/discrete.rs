//! The discrete form: zero-order hold of the inputs over a sample time.
//!
//! With u, w and the affine term held over `[k Ts, (k+1) Ts)`,
//! `dx[k+1] = Ad dx[k] + Bd du[k] + Ed dw[k] + cd`, where
//! `Ad = e^(A Ts)` and `[Bd Ed cd] = int_0^Ts e^(A s) ds [B E c]`, read off
//! the exponential of the augmented matrix
//! `Ts [[A, B, E, c], [0, 0, 0, 0]]` (Van Loan 1978).

use core::fmt;

use dfacs_core::error::Num;
use nalgebra::{DMatrix, DVector};

use super::Affine;
use super::expm::{self, ExpmError, NORM_BOUND};

/// The discrete form at sample time `ts`.
#[derive(Clone, Debug, PartialEq)]
pub struct Discrete {
    /// Sample time \[s\].
    pub ts: f64,
    /// `Ad = e^(A Ts)`.
    pub a: DMatrix<f64>,
    /// `Bd`, the held control input's map.
    pub b: DMatrix<f64>,
    /// `Ed`, the held disturbance input's map.
    pub e: DMatrix<f64>,
    /// `cd`, the held affine term's step.
    pub c: DVector<f64>,
}

/// Why a model cannot be discretised.
#[derive(Clone, Debug, PartialEq)]
pub enum DiscreteError {
    /// The sample time is not a positive finite number.
    SampleTime(f64),
    /// The model or its exponential has a NaN or infinity.
    NonFinite,
    /// `|A Ts|` is over [`NORM_BOUND`], refused before any work: the
    /// exponential would have no reliable digit.
    TooFast {
        /// The sample time \[s\].
        ts: f64,
        /// `|A Ts|`, the 1-norm of the matrix exponentiated.
        norm: f64,
        /// `|A|`, the model's fastest rate \[1/s\].
        rate: f64,
        /// The state whose column of A is largest.
        state: String,
    },
}

impl fmt::Display for DiscreteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DiscreteError::SampleTime(ts) => {
                write!(
                    f,
                    "sample time must be positive and finite, got {} s",
                    Num(*ts)
                )
            }
            DiscreteError::TooFast {
                ts,
                norm,
                rate,
                state,
            } => write!(
                f,
                "the sample time {} s times the model's fastest rate |A| = {rate:.3e} 1/s (its \
                 largest column: state `{state}`) puts the zero-order hold's exponential at a \
                 1-norm of {norm:.3e} (A and its inputs, times Ts), over the bound {NORM_BOUND:e} \
                 within which it is computed (its relative error is about that norm times \
                 2^-53); shorten the sample time or correct the parameters",
                Num(*ts),
            ),
            DiscreteError::NonFinite => {
                write!(
                    f,
                    "the discrete form is not finite (the model has a NaN or infinity, or grows too fast for this sample time)"
                )
            }
        }
    }
}

impl std::error::Error for DiscreteError {}

/// The refusal of `model` at `ts`, whose exponentiated matrix has the
/// 1-norm `norm`.
fn too_fast(model: &Affine, ts: f64, norm: f64) -> DiscreteError {
    let norm_of = |j: usize| model.a.column(j).abs().sum();
    let fastest = (0..model.a.ncols()).max_by(|&i, &j| norm_of(i).total_cmp(&norm_of(j)));
    DiscreteError::TooFast {
        ts,
        norm,
        rate: fastest.map_or(0.0, norm_of),
        state: fastest
            .and_then(|j| model.states.get(j))
            .map_or_else(String::new, |s| s.name.clone()),
    }
}

/// The zero-order-hold discretisation of `model` at sample time `ts`.
pub fn zoh(model: &Affine, ts: f64) -> Result<Discrete, DiscreteError> {
    if !(ts > 0.0 && ts.is_finite()) {
        return Err(DiscreteError::SampleTime(ts));
    }
    let (n, m, p) = (model.a.nrows(), model.b.ncols(), model.e.ncols());
    let size = n + m + p + 1;
    let mut aug = DMatrix::zeros(size, size);
    aug.view_mut((0, 0), (n, n)).copy_from(&model.a);
    aug.view_mut((0, n), (n, m)).copy_from(&model.b);
    aug.view_mut((0, n + m), (n, p)).copy_from(&model.e);
    aug.view_mut((0, n + m + p), (n, 1)).copy_from(&model.c);
    aug *= ts;
    // Each input column scaled by a power of two to about the norm of
    // `A Ts` (and back after, exactly): the exponential's error is relative
    // to the augmented matrix's norm, which large input columns (1/inertia
    // of a test mass, 1e3) would otherwise make, swamping A's small entries
    // (stiffness, 1e-6) and the slow poles they set.
    let a_norm = aug.view((0, 0), (n, n)).norm().max(f64::MIN_POSITIVE);
    let scales: Vec<f64> = (n..size)
        .map(|j| {
            let column = aug.column(j).norm();
            if column > 0.0 && column.is_finite() {
                (a_norm / column).log2().round().exp2()
            } else {
                1.0
            }
        })
        .collect();
    for (j, s) in (n..size).zip(&scales) {
        aug.column_mut(j).scale_mut(*s);
    }
    let mut phi = expm::expm(&aug).map_err(|e| match e {
        ExpmError::Norm(norm) if norm.is_finite() => too_fast(model, ts, norm),
        _ => DiscreteError::NonFinite,
    })?;
    for (j, s) in (n..size).zip(&scales) {
        phi.column_mut(j).unscale_mut(*s);
    }
    if phi.iter().any(|v| !v.is_finite()) {
        return Err(DiscreteError::NonFinite);
    }
    Ok(Discrete {
        ts,
        a: phi.view((0, 0), (n, n)).into_owned(),
        b: phi.view((0, n), (n, m)).into_owned(),
        e: phi.view((0, n + m), (n, p)).into_owned(),
        c: phi.view((0, n + m + p), (n, 1)).column(0).into_owned(),
    })
}
