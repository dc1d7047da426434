//! The compressed-column patterns the C functions are checked against, and
//! the error of a C whose layout is not dfacs-generated's.

use std::fmt;

/// A compressed-column pattern: rows, columns, column pointers, row indices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pattern {
    pub nrow: usize,
    pub ncol: usize,
    pub colind: Vec<usize>,
    pub row: Vec<usize>,
}

impl Pattern {
    pub(crate) fn dense_column(nrow: usize) -> Self {
        Pattern {
            nrow,
            ncol: 1,
            colind: vec![0, nrow],
            row: (0..nrow).collect(),
        }
    }

    pub(crate) fn of(nrow: usize, ncol: usize, colind: &[usize], row: &[usize]) -> Self {
        Pattern {
            nrow,
            ncol,
            colind: colind.to_vec(),
            row: row.to_vec(),
        }
    }
}

/// The compiled C does not have the layout the wrapper was written for
/// (the C and `dfacs-generated` were not regenerated together).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LayoutMismatch(pub(crate) String);

impl fmt::Display for LayoutMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "CasADi C layout mismatch: {}", self.0)
    }
}

impl std::error::Error for LayoutMismatch {}
