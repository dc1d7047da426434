//! The `dfacs` command line: parses arguments, calls the libraries
//! (`dfacs-core`, `dfacs-analysis`, `dfacs-io`), reports; every exit status
//! comes from [`failure::Failure`].
#![forbid(unsafe_code)]

mod campaign;
mod failure;
mod linearize;
mod nominal;
mod progress;
mod rhs;
mod signals;
mod simulate;
mod stdout;
mod stop_flags;
mod validate;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    version,
    about = "DFACS dynamics of a heliocentric gravitational-wave detector spacecraft"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate f(t, x, u, w, p), and optionally its Jacobians, for one JSON request on stdin.
    ///
    /// Input: {"t": s, "x": [...], "u": [...], "w": [...], "params": {...},
    /// "jacobians": false, "model": "generated" | "reference"}; "u" and "w" may
    /// also name blocks, {"F_DM1": [...]}, the others zero.
    /// Output: {"xdot": [...]} plus "jac_x", "jac_u", "jac_w" (rows) with jacobians.
    Rhs,
    /// Print the state and f at the nominal operating point of the Taiji default.
    Nominal,
    /// Simulate a scenario (the embedded Taiji default without a file) into a run
    /// folder: time history as CSV and .npz, run.json, plots (PNG, SVG).
    Simulate(simulate::SimulateArgs),
    /// Work with scenario files.
    Scenario(simulate::ScenarioArgs),
    /// Linearise at the nominal operating point: continuous, reduced and
    /// zero-order-hold forms, modal analysis; writes linear.json, linear.npz
    /// and linear.mat.
    Linearize(linearize::LinearizeArgs),
    /// The paper's two-path validation: the relative model (f64) against the
    /// inertial equations in double-double, cases 1-5, with the paper's table 2.
    Validate(validate::ValidateArgs),
    /// Monte Carlo campaigns: dispersed closed-loop runs of a scenario,
    /// reproducible from (seed, index), summarised against the requirement.
    #[command(subcommand)]
    Campaign(campaign::CampaignCommand),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Rhs => rhs::run(),
        Command::Nominal => stdout::print(&nominal::table(&dfacs_core::params::Params::taiji())),
        Command::Simulate(args) => simulate::run(&args),
        Command::Scenario(args) => simulate::scenario(&args),
        Command::Validate(args) => validate::run(&args),
        Command::Linearize(args) => linearize::run(&args),
        Command::Campaign(command) => campaign::run(&command),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            failure::report("error", &e.message);
            ExitCode::from(e.exit_code())
        }
    }
}
