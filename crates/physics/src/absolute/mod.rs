//! The absolute (inertial) path of docs/model.md section 7, the arbiter of
//! the relative model: Newton-Euler equations in the inertial frame and the
//! transforms between relative and absolute states, generic over the scalar
//! so that it runs in double-double arithmetic.
//!
//! The absolute state uses the relative state's layout and typed view
//! ([`State`](crate::state::State)), each block holding its inertial
//! counterpart: spacecraft `r_S^I, v_S^I` (IRF), `q_SI`, `w_SI` (SRF); per
//! test mass `r_M^I, v_M^I` (IRF), `q_MI`, `w_MI` (MRF); per OA `zeta,
//! dzeta` (a joint coordinate in both paths).

mod dynamics;
mod transform;

pub use dynamics::{AbsolutePath, Momenta, derivative, momenta, neglected_oa_torque};
pub use transform::{to_absolute, to_relative};
