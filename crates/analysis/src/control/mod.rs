//! Closed-loop DFACS: what the controller measures ([`sensors`]), any
//! discrete controller as state-space matrices ([`state_space`]), the
//! sampled loop as a linear model with its delays ([`loop_model`]), the
//! LQG controller designed on it ([`design`](mod@design), with the
//! discrete Riccati solver [`riccati`]), its loop shapes ([`loop_shapes`])
//! and stability margins ([`margins`]) and the sampled control law that
//! flies a controller with its sensors on the nonlinear model
//! ([`flight`]).

pub mod design;
mod design_error;
mod eigen;
pub mod flight;
pub mod loop_model;
pub mod loop_shapes;
pub mod margins;
pub mod noise_budget;
pub mod riccati;
pub mod sensors;
pub mod state_space;
mod structure;

pub use design::{Design, DesignError, LqgSpec, design};
