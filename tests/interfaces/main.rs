//! The program through its other doors and tools, in one test binary:
//! GNU Octave, python-control, Slurm, and every code block of the
//! documentation.

#[path = "../common/mod.rs"]
mod common;

mod documentation;
mod octave;
mod python_control;
mod slurm;
