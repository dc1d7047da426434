//! DFACS dynamics of a heliocentric gravitational-wave detector spacecraft
//! with two test masses (docs/model.md).

pub mod absolute;
pub mod closed_loop;
pub mod commands;
pub mod control;
pub mod double_double;
pub mod forces;
pub mod gravity;
pub mod inputs;
pub mod integrate;
pub mod jacobian;
pub mod linear;
pub mod model;
pub mod noise;
pub mod operating_point;
pub mod output;
pub mod params;
pub mod plots;
pub mod progress;
pub mod real;
pub mod reference;
pub mod relative;
pub mod residual;
pub mod rhs_json;
pub mod rotation;
pub mod scenario;
pub mod simulate;
pub mod spectrum;
pub mod state;
pub mod validation;
