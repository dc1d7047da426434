//! CasADi's own C code for the five model functions (`c/model.c`, written by
//! `derive/generate.py` from the same CasADi Functions as `dfacs-generated`
//! and compiled by `build.rs` at gcc -O3 for the Rust build's CPU:
//! `-march=native` under `-C target-cpu=native`, else the x86-64 baseline;
//! [`C_FLAGS`]), behind a safe interface of fixed-size arrays. For the
//! side-by-side benchmarks and the agreement test only; the product is
//! `dfacs-generated`.
//!
//! [`CasadiC::new`] checks once that every function has the inputs, outputs,
//! compressed-column layouts and work sizes the fixed-size buffers assume;
//! the evaluation methods rely on that check. All `unsafe` is in [`ffi`].

mod ffi;

use std::fmt;

use dfacs_generated::{self as generated, NP, NU, NW, NX};

use ffi::CFunction;
pub use ffi::CasadiC;

/// The C compiler's version line (its path when it has none).
pub const C_COMPILER: &str = env!("DFACS_CASADI_C_COMPILER");
/// Every argument the C was compiled with, as cc passed them.
pub const C_FLAGS: &str = env!("DFACS_CASADI_C_FLAGS");
/// The rustflags of the build (cargo's, space-separated), which chose the
/// C's `-march`.
pub const RUSTFLAGS: &str = env!("DFACS_RUSTFLAGS");

/// A compressed-column pattern: rows, columns, column pointers, row indices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pattern {
    pub nrow: usize,
    pub ncol: usize,
    pub colind: Vec<usize>,
    pub row: Vec<usize>,
}

impl Pattern {
    fn dense_column(nrow: usize) -> Self {
        Pattern {
            nrow,
            ncol: 1,
            colind: vec![0, nrow],
            row: (0..nrow).collect(),
        }
    }

    fn of(nrow: usize, ncol: usize, colind: &[usize], row: &[usize]) -> Self {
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
pub struct LayoutMismatch(String);

impl fmt::Display for LayoutMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "CasADi C layout mismatch: {}", self.0)
    }
}

impl std::error::Error for LayoutMismatch {}

/// The inputs (t, x, u, w, p) every function takes.
fn input_patterns() -> [Pattern; 5] {
    [1, NX, NU, NW, NP].map(Pattern::dense_column)
}

fn check(f: &CFunction, outputs: &[Pattern]) -> Result<(), LayoutMismatch> {
    let fail = |what: String| Err(LayoutMismatch(format!("{}: {what}", f.name)));
    let inputs = input_patterns();
    let (n_in, n_out) = (f.n_in(), f.n_out());
    if n_in != inputs.len() || n_out != outputs.len() {
        return fail(format!("{n_in} inputs and {n_out} outputs"));
    }
    for (i, want) in inputs.iter().enumerate() {
        if f.sparsity_in(i).as_ref() != Some(want) {
            return fail(format!("input {i} is not a dense column of {}", want.nrow));
        }
    }
    for (i, want) in outputs.iter().enumerate() {
        if f.sparsity_out(i).as_ref() != Some(want) {
            return fail(format!("output {i} differs from dfacs-generated's layout"));
        }
    }
    let work = f.work();
    if work != (n_in, n_out, 0, 0) {
        return fail(format!("work sizes (arg, res, iw, w) = {work:?}"));
    }
    Ok(())
}

/// Every function's layout against `dfacs-generated`'s, in the order of
/// [`ffi::FUNCTIONS`].
fn check_all() -> Result<(), LayoutMismatch> {
    use generated::{jac_u, jac_w, jac_x};
    let xdot = Pattern::dense_column(NX);
    let jx = Pattern::of(NX, NX, &jac_x::JAC_X_COLIND, &jac_x::JAC_X_ROW);
    let ju = Pattern::of(NX, NU, &jac_u::JAC_U_COLIND, &jac_u::JAC_U_ROW);
    let jw = Pattern::of(NX, NW, &jac_w::JAC_W_COLIND, &jac_w::JAC_W_ROW);
    let outputs = [
        vec![xdot.clone()],
        vec![jx.clone()],
        vec![ju.clone()],
        vec![jw.clone()],
        vec![xdot, jx, ju, jw],
    ];
    for (f, outputs) in ffi::FUNCTIONS.iter().zip(&outputs) {
        check(f, outputs)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_compiled_c_has_the_generated_layouts() {
        assert_eq!(CasadiC::new().err(), None);
    }

    #[test]
    fn another_layout_is_refused() {
        let rhs = &ffi::FUNCTIONS[0];
        let short = check(rhs, &[Pattern::dense_column(NX - 1)]).unwrap_err();
        assert!(short.to_string().contains("rhs: output 0"), "{short}");
        let count = check(rhs, &[]).unwrap_err();
        assert!(
            count.to_string().contains("5 inputs and 1 outputs"),
            "{count}"
        );
    }
}
