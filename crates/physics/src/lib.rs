//! The hand-written physics of the DFACS model (docs/model.md): what checks
//! the generated model and what drives it, written once over one scalar
//! trait.
//!
//! - [`scalar`]: the scalar trait [`Real`] of f64, dual numbers and
//!   [`double_double`];
//! - [`rotation`], [`frames`], [`gravity`], [`linalg`]: the math, one module
//!   per piece;
//! - [`params`], [`state`]: the generated layout's typed views with the
//!   rules, helpers and the nominal state of docs/model.md sections 4 and 8;
//! - [`forces`], [`reference`](mod@reference), [`jacobian`]: the force
//!   model of section 5 and the independent reference of section 6 with
//!   exact Jacobians;
//! - [`absolute`]: the inertial arbiter of section 7;
//! - [`coverage`]: which layout blocks the reference and the arbiter
//!   implement, so that a term added in derive/ alone is refused by name;
//! - [`inputs`]: control laws, disturbance models, solar radiation pressure;
//! - [`integrate`]: RK4, Dormand-Prince 5(4) and DOP853 over any scalar.
//!
//! This crate depends on the generated layout (`dfacs-layout`) and never on
//! the generated model functions: Cargo keeps the reference and the arbiter
//! independent of what they check. It never prints and never exits.

#![warn(missing_docs)]

pub mod absolute;
pub mod blocks;
pub mod coverage;
pub mod double_double;
pub mod error;
pub mod forces;
pub mod frames;
pub mod gravity;
pub mod inputs;
pub mod integrate;
pub mod jacobian;
pub mod linalg;
pub mod params;
pub mod reference;
pub mod rotation;
pub mod scalar;
pub mod state;

pub use dfacs_layout as layout;
pub use error::{Classified, Kind};
pub use scalar::Real;
