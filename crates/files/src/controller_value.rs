//! What the readers of every controller file format share: the bound on
//! a file's size, a variable as read, and the refusal naming it.

use dfacs_scenario::FileError;
use nalgebra::DMatrix;

/// Largest controller file read.
pub const MAX_CONTROLLER_BYTES: u64 = 256 << 20;

pub(crate) fn err(variable: &str, message: impl Into<String>) -> FileError {
    FileError {
        variable: variable.to_owned(),
        message: message.into(),
    }
}

/// A variable of a file, as read.
pub(crate) enum Value {
    Numbers(DMatrix<f64>),
    Texts(Vec<String>),
    /// What it holds where the reader does not take that (`a struct
    /// (class 2)`): refused only if the controller needs it.
    Unread(String),
}
