//! The DFACS core: the model of docs/model.md as the generated code runs it,
//! with everything a program needs to evaluate, simulate and validate it,
//! and nothing it does not (no command line, no files, no plots, no
//! terminal; it never prints and never exits).
//!
//! - [`plant`]: the generated right-hand side as one ODE system;
//! - [`model`]: the generated model and the hand-written reference behind
//!   one interface, Jacobians included;
//! - [`simulate`]: the driver (sampled control, disturbances, noise, output
//!   times, faults, a stop flag and a progress callback);
//! - [`noise`], [`residual`]: seeded held noise and the test masses'
//!   residual accelerations at each control sample;
//! - [`shaped_noise`]: seeded coloured noise following an ASD table, by a
//!   recursive shaping filter;
//! - [`validation`]: the paper's two-path validation, as numbers;
//! - the physics, re-exported from `dfacs-physics`: [`params`], [`state`],
//!   [`blocks`], [`rotation`], [`frames`], [`gravity`], [`forces`],
//!   [`reference`](mod@reference), [`jacobian`], [`absolute`],
//!   [`double_double`], [`inputs`], [`integrate`], [`scalar`].

#![warn(missing_docs)]

pub mod model;
pub mod noise;
pub mod plant;
pub mod residual;
pub mod shaped_noise;
pub mod simulate;
pub mod validation;

pub use dfacs_physics::{
    Classified, Kind, Real, absolute, blocks, double_double, error, forces, frames, gravity,
    inputs, integrate, jacobian, layout, linalg, params, reference, rotation, scalar, state,
};
