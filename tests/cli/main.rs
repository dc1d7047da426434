//! The `dfacs` program end to end, in one test binary (one link step):
//! each module is one command's or one concern's tests.

#[path = "../common/mod.rs"]
mod common;

mod bounded_runs;
mod campaign;
mod campaign_file;
mod campaign_folder;
mod cli_linearize;
mod cli_rhs;
mod controller_file;
mod controller_refusals;
mod controller_round_trip;
mod faults;
mod hostile;
mod loop_tables;
mod one_run;
mod scenario;
mod signal_names;
mod simulate;
