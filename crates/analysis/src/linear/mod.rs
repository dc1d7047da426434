//! Linear models for controller synthesis (`dfacs linearize`): the model
//! linearised at an operating point from the generated exact Jacobians,
//! its reduced 40-state form, the zero-order-hold discrete form, modal
//! analysis, and the files that carry them to Python and MATLAB.
//!
//! About the operating point `(t0, x0, u0, w0)` the model is the affine
//! system `d(dx)/dt = A dx + B du + E dw + c` with `dx = x - x0`,
//! `du = u - u0`, `dw = w - w0`, `A = df/dx`, `B = df/du`, `E = df/dw` and
//! `c = f(t0, x0, u0, w0)`. `c` is not zero at the nominal operating point
//! (docs/model.md section 8): the CW-designed formation is not a solution of the
//! two-body problem, and a spacecraft fixed in the rotating formation frame
//! needs a torque. The frozen-time model ignores the explicit dependence of
//! f on t (the formation frame turns at the orbit rate n relative to LVLH),
//! which is slow compared with everything except the orbital motion.

mod affine;
pub mod discrete;
pub mod expm;
pub mod modes;
pub mod reduction;

use core::fmt;

use dfacs_core::blocks;
use dfacs_core::layout::names;
use dfacs_core::model::Model;
use dfacs_core::params::{Params, validate};
use dfacs_core::state::{NU, NW, NX, nominal};
use dfacs_core::{Classified, Kind};
use nalgebra::DMatrix;

pub use affine::{Affine, Signal};
pub use reduction::{NR, Reduction, ReductionError};

/// Signal names and units of the entries of a flat layout from its
/// blocks: the names every file and binding shows (`F_T_1`).
fn signals(names: &[&str], layout: &'static [blocks::Block]) -> Vec<Signal> {
    blocks::signal_names(names)
        .into_iter()
        .enumerate()
        .map(|(i, name)| {
            let unit = blocks::containing(layout, i).map_or("", |b| b.unit);
            Signal::new(name, unit)
        })
        .collect()
}

/// The control inputs u, named and with units.
pub fn inputs() -> Vec<Signal> {
    signals(&names::U, &blocks::U)
}

/// The disturbance inputs w, named and with units.
pub fn disturbances() -> Vec<Signal> {
    signals(&names::W, &blocks::W)
}

/// The full state x, named and with units.
pub fn full_states() -> Vec<Signal> {
    signals(&names::X, &blocks::X)
}

/// Where the model is linearised.
#[derive(Clone, Debug, PartialEq)]
pub struct OperatingPoint {
    /// Time \[s\]: the formation frame's orientation relative to LVLH.
    pub t: f64,
    /// State (docs/model.md section 4 layout); quaternions of unit length.
    pub x: [f64; NX],
    /// Control input.
    pub u: [f64; NU],
    /// Disturbance input.
    pub w: [f64; NW],
}

impl OperatingPoint {
    /// The nominal operating point of docs/model.md section 8 at time `t0`:
    /// nominal state, zero inputs.
    pub fn nominal(params: &Params<f64>, t0: f64) -> Self {
        Self {
            t: t0,
            x: nominal(params).to_flat(),
            u: [0.0; NU],
            w: [0.0; NW],
        }
    }
}

/// The model linearised at one operating point, in both forms.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// Where it was linearised.
    pub point: OperatingPoint,
    /// The parameters it was linearised with.
    pub params: Params<f64>,
    /// 43 states, quaternions as they are in x.
    pub full: Affine,
    /// The maps between the forms.
    pub reduction: Reduction,
    /// 40 states, attitudes as small-angle errors.
    pub reduced: Affine,
}

/// Why a model cannot be linearised.
#[derive(Clone, Debug, PartialEq)]
pub enum LinearizeError {
    /// The parameters are not physical.
    Params(String),
    /// A NaN or infinity in the operating point.
    NonFinite {
        /// The entry, `x[12]` or `t[0]`.
        field: String,
    },
    /// The reduction's maps cannot be built.
    Reduction(ReductionError),
    /// The model returned a NaN or infinity.
    NonFiniteResult {
        /// Which: `A`, `B`, `E` or `c`.
        output: &'static str,
    },
}

impl fmt::Display for LinearizeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LinearizeError::Params(m) => write!(f, "params: {m}"),
            LinearizeError::NonFinite { field } => {
                write!(f, "operating point: {field} is not a finite number")
            }
            LinearizeError::Reduction(e) => write!(f, "{e}"),
            LinearizeError::NonFiniteResult { output } => {
                write!(f, "the model returned a non-finite value in {output}")
            }
        }
    }
}

impl std::error::Error for LinearizeError {}

impl Classified for LinearizeError {
    fn kind(&self) -> Kind {
        match self {
            LinearizeError::Params(_) | LinearizeError::NonFinite { .. } => Kind::Input,
            LinearizeError::Reduction(_) | LinearizeError::NonFiniteResult { .. } => Kind::Failure,
        }
    }
}

fn check_finite(field: &str, values: &[f64]) -> Result<(), LinearizeError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(LinearizeError::NonFinite {
            field: format!("{field}[{k}]"),
        }),
        None => Ok(()),
    }
}

fn dense(
    output: &'static str,
    rows: usize,
    cols: usize,
    values: &[f64],
) -> Result<DMatrix<f64>, LinearizeError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(DMatrix::from_column_slice(rows, cols, values))
    } else {
        Err(LinearizeError::NonFiniteResult { output })
    }
}

/// Linearises the generated model at `point`: A, B, E from its exact
/// Jacobians, c from f itself, then the reduced form.
pub fn linearize(
    params: &Params<f64>,
    point: &OperatingPoint,
) -> Result<Linearization, LinearizeError> {
    validate(params).map_err(|e| LinearizeError::Params(e.to_string()))?;
    check_finite("t", &[point.t])?;
    check_finite("x", &point.x)?;
    check_finite("u", &point.u)?;
    check_finite("w", &point.w)?;
    let reduction = Reduction::at(&point.x).map_err(LinearizeError::Reduction)?;
    let model = Model::Generated;
    let xdot = model.rhs(point.t, &point.x, &point.u, &point.w, params);
    let jac = model.jacobians(point.t, &point.x, &point.u, &point.w, params);
    let full = Affine {
        a: dense("A", NX, NX, jac.x.as_slice())?,
        b: dense("B", NX, NU, jac.u.as_slice())?,
        e: dense("E", NX, NW, jac.w.as_slice())?,
        c: dense("c", NX, 1, &xdot)?.column(0).into_owned(),
        states: full_states(),
    };
    let reduced = reduction.reduce(&full);
    Ok(Linearization {
        point: point.clone(),
        params: *params,
        full,
        reduction,
        reduced,
    })
}
