//! Analysis on top of the DFACS core: linear models for controller
//! synthesis ([`linear`]: linearisation, the reduced and discrete forms,
//! modal analysis), the closed-loop controller designed on them
//! ([`control`]: LQG, discrete Riccati, margins, the sampled law), spectra
//! ([`spectrum`]: Welch), their compliance with a shaped requirement
//! allowing for the estimate's scatter ([`compliance`]) and the figures of
//! a closed-loop run ([`closed_loop`]). Numbers only: no files, no
//! printing.

#![warn(missing_docs)]

pub mod closed_loop;
pub mod compliance;
pub mod control;
pub mod linear;
pub mod spectrum;
