//! The files of the DFACS tools: what they read (scenario TOML, the `dfacs
//! rhs` JSON request, parameter overrides) and what they write (run
//! folders with CSV, `.npz` and `run.json`, linear models as JSON, `.npz`
//! and `.mat`, the closed-loop and validation records, PNG and SVG
//! figures). It computes nothing itself: the numbers come from
//! `dfacs-core` and `dfacs-analysis`.

pub mod closed_loop;
pub mod controller_file;
pub mod frequency_domain;
pub mod input;
pub mod linear;
pub mod loop_spec;
pub mod named;
pub mod output;
pub mod params;
pub mod plots;
pub mod rhs_json;
pub mod scenario;
pub mod validation;

/// The names of a frame's three axes, by index.
pub const AXES: [&str; 3] = ["x", "y", "z"];
