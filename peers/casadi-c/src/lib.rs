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
mod pattern;

pub use ffi::CasadiC;
pub use pattern::{LayoutMismatch, Pattern};

/// The C compiler's version line (its path when it has none).
pub const C_COMPILER: &str = env!("DFACS_CASADI_C_COMPILER");
/// Every argument the C was compiled with, as cc passed them.
pub const C_FLAGS: &str = env!("DFACS_CASADI_C_FLAGS");
/// The rustflags of the build (cargo's, space-separated), which chose the
/// C's `-march`.
pub const RUSTFLAGS: &str = env!("DFACS_RUSTFLAGS");
