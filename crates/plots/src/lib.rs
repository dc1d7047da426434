//! DFACS figures as PNG and SVG, the only crate that draws: a run's state
//! curves over time ([`render`]), its residual acceleration's ASD against
//! the requirement ([`write_asd`]), its noise budget ([`write_budget`]) and
//! loop shapes ([`write_loops`]), a validation case's differences between
//! the two paths over time ([`write_case_errors`]), and a campaign's
//! metric CDFs and worst ASDs
//! ([`write_campaign`]). Every figure is drawn from plain data (a history,
//! a report of `dfacs-analysis`, series and labels); which figures a run
//! draws and how they are framed is the caller's to say ([`Framing`]). It
//! reads no scenario and judges nothing.
//!
//! Each figure has panels with their legends above the data; every axis
//! is labelled with its quantity and unit, scaled to an SI prefix that
//! makes its numbers readable (um, nrad, ...). The text is the shipped
//! font's (no system fonts), drawn with its glyph bearings in the PNG.

#![warn(missing_docs)]

mod asd;
mod budget;
mod campaign;
mod drawing;
mod glyphs;
mod history;
mod loops;
mod validation;

pub use asd::write_asd;
pub use budget::write_budget;
pub use campaign::{AxisRuns, CampaignFigures, MetricSeries, RunAsd, write_campaign};
pub use drawing::{Framing, PlotError};
pub use history::render;
pub use loops::write_loops;
pub use validation::write_case_errors;
