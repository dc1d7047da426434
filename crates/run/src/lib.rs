//! One DFACS run, every door's: the whole path from a scenario to a judged
//! run folder, so that the command line, the Python package, the campaign
//! and the tests only wire it and cannot disagree.
//!
//! - [`Source`] -> [`Resolution`]: a scenario read within its bound,
//!   parsed and resolved (checked against the physics);
//! - [`Prepared`]: its control law built (an LQG designed: the scenario
//!   only describes it), its size known before any work;
//! - [`Flown`]: flown with a progress callback and a stop flag;
//! - [`Verdict`]: judged (loop stability and margins on the truth model,
//!   excursions, compliance with the requirement, the noise budget,
//!   saturation, effort);
//! - [`Flown::write`]: the run folder; [`Flown::summary`]: its summary;
//! - [`LinearModel`]: a scenario's linear model with its sensors and
//!   delays (`dfacs linearize SCENARIO`).
//!
//! Every step fails with one [`Error`], whose kind (input, failure,
//! interrupted) each door maps to its exit status or exception.
//!
//! It wires the other crates and holds no format of its own: the scenario
//! is `dfacs-scenario`'s, the files `dfacs-files`' (a controller file
//! among them, read while the scenario resolves), the figures
//! `dfacs-plots`', the numbers `dfacs-core`'s and `dfacs-analysis`'.

#![warn(missing_docs)]

mod control;
mod error;
mod folder;
mod linear;
mod prepare;
mod source;
mod summary;
mod verdict;

pub use control::{ControlError, FlownLoop};
pub use error::Error;
pub use folder::RunRecord;
pub use linear::LinearModel;
pub use prepare::{Flown, FlyOptions, Prepared};
pub use source::{Format, Resolution, Source};
pub use verdict::{Scope, Stability, Verdict};
