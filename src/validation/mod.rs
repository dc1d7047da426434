//! The paper's two-path validation (its section 4.2; docs/model.md sections 7
//! and 9): the relative model propagated in f64 (path 1) against the
//! inertial Newton-Euler equations propagated in double-double and
//! transformed to relative states (path 2).

mod command;
pub mod convergence;
mod plots;
mod report;
mod run;
pub mod scenario;

pub use command::{ValidateArgs, ValidateError, run};
pub use report::table as report_table;
pub use run::{ARBITER_RTOL, CaseResult, PathCost, RTOL, arbiter_state, relative_atol, run_case};
