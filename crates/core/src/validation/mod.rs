//! The paper's two-path validation (its section 4.2, tables 1-2;
//! docs/model.md sections 7 and 9), as numbers: the relative model
//! propagated in f64 (path 1, the generated plant) against the inertial
//! Newton-Euler equations propagated in double-double and transformed to
//! relative states (path 2, the arbiter of `dfacs-physics`, which Cargo
//! keeps from the generated model).

pub mod convergence;
mod run;
pub mod scenario;

pub use run::{
    ARBITER_RTOL, CaseError, CaseResult, NB, PathCost, RTOL, arbiter_state, relative_atol, run_case,
};
