//! The absolute (inertial) path of docs/model.md section 7, the arbiter of the
//! relative model: Newton-Euler equations in the inertial frame and the
//! transforms between relative and absolute states, generic over the scalar
//! so that it runs in double-double arithmetic.

mod algebra;
mod dynamics;
mod frames;
mod transform;

pub use dynamics::{AbsolutePath, Momenta, derivative, momenta, neglected_oa_torque};
pub use transform::{to_absolute, to_relative};
