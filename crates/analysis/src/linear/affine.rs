//! The linear model's types, which the linearisation and the reduction
//! share: a named signal with its unit, and the affine system
//! `d(dx)/dt = A dx + B du + E dw + c`.

use nalgebra::{DMatrix, DVector};

/// A named signal (state, input or output entry) with its SI unit.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Signal {
    /// The signal name (`F_T_1`, `r_M1_3`).
    pub name: String,
    /// Its SI unit (`N`, `rad/s`; `1` where dimensionless).
    pub unit: String,
}

impl Signal {
    /// The signal `name` in `unit`.
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
        }
    }
}

/// A continuous-time affine model `d(dx)/dt = A dx + B du + E dw + c`.
#[derive(Clone, Debug, PartialEq)]
pub struct Affine {
    /// `A = df/dx`.
    pub a: DMatrix<f64>,
    /// `B = df/du`.
    pub b: DMatrix<f64>,
    /// `E = df/dw`.
    pub e: DMatrix<f64>,
    /// `c = f(t0, x0, u0, w0)`, the derivative at the operating point.
    pub c: DVector<f64>,
    /// Names and units of the state entries (rows of A, B, E, c).
    pub states: Vec<Signal>,
}
