//! `dfacs linearize`: arguments, the parameter file, the run and its report.

use core::fmt;
use std::path::{Path, PathBuf};

use dfacs_analysis::linear::discrete::Discrete;
use dfacs_analysis::linear::modes::{Behaviour, Mode};
use dfacs_analysis::linear::{Linearization, Signal};
use dfacs_core::params::Params;
use dfacs_io::linear as export;
use dfacs_io::output;
use dfacs_run::{LinearModel, Source};

use crate::failure::Failure;

/// Arguments of `dfacs linearize`.
#[derive(Clone, Debug, PartialEq, clap::Args)]
pub struct LinearizeArgs {
    /// Scenario file (as for `dfacs simulate`) whose `[params]` override the
    /// Taiji default; only its parameters are used: the operating point is
    /// always the nominal one with zero inputs. The embedded default without it.
    pub scenario: Option<PathBuf>,
    /// Time of the operating point [s]: the formation frame's phase.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub t0: f64,
    /// Sample time of the discrete (zero-order-hold) form [s]; the default
    /// is LISA Pathfinder's 10 Hz control rate.
    #[arg(long, default_value_t = 0.1)]
    pub ts: f64,
    /// Folder for linear.json, linear.npz and linear.mat (created if missing).
    #[arg(long, short, default_value = ".")]
    pub output: PathBuf,
    /// No report on stdout (the files are written as usual).
    #[arg(long, short)]
    pub quiet: bool,
    /// Linearise the scenario's design model (`[design.params]` over its
    /// `[params]`) rather than its truth.
    #[arg(long)]
    pub design: bool,
}

/// Writes one file of the output folder.
type WriteFile<'a> = &'a dyn Fn(&Path) -> std::io::Result<()>;

/// What `dfacs linearize` computed and wrote.
struct Report {
    /// Where the parameters came from (`None`: the Taiji default).
    scenario: Option<PathBuf>,
    linearization: Linearization,
    discrete: Discrete,
    modes: Vec<Mode>,
    /// The files written, in order.
    files: Vec<PathBuf>,
}

/// Linearises at the nominal operating point, writes the three files and
/// prints the report.
pub fn run(args: &LinearizeArgs) -> Result<(), Failure> {
    let report = compute(args)?;
    if args.quiet {
        return Ok(());
    }
    crate::stdout::print(&report.to_string())
}

fn compute(args: &LinearizeArgs) -> Result<Report, Failure> {
    // The folder is made and checked before the work.
    std::fs::create_dir_all(&args.output)
        .and_then(|()| output::check_writable(&args.output.join("linear.json")))
        .map_err(|e| Failure::input(format!("cannot write {}: {e}", args.output.display())))?;
    let model = match &args.scenario {
        Some(path) => LinearModel::of_scenario(&Source::File(path), args.design, args.t0, args.ts),
        None if args.design => {
            return Err(Failure::input(
                "--design needs a scenario with a [controller]",
            ));
        }
        None => LinearModel::of_params(&Params::taiji(), args.t0, args.ts),
    }
    .map_err(|e| Failure::of(&e))?;
    let LinearModel {
        linearization: lin,
        discrete,
        modes,
        sensing,
        ..
    } = model;
    let writers: [(&str, WriteFile<'_>); 4] = [
        ("linear.json", &|p| {
            export::write_json(p, &lin, &discrete, &modes, &sensing)
        }),
        ("linear.npz", &|p| {
            export::write_npz(p, &lin, &discrete, &sensing)
        }),
        ("linear.mat", &|p| {
            export::write_mat(p, &lin, &discrete, &sensing)
        }),
        ("dfacs_ss.m", &export::write_dfacs_ss),
    ];
    let mut files = Vec::new();
    for (name, write) in writers {
        let path = args.output.join(name);
        write(&path).map_err(|e| Failure::failed(format!("cannot write {e}")))?;
        files.push(path);
    }
    Ok(Report {
        scenario: args.scenario.clone(),
        linearization: lin,
        discrete,
        modes,
        files,
    })
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let lin = &self.linearization;
        let r = &lin.reduced;
        writeln!(
            f,
            "Linear model at the operating point of docs/model.md section 8, t0 = {} s: \
             {} states (attitudes as small-angle errors), {} inputs, {} disturbances.",
            lin.point.t,
            r.a.nrows(),
            r.b.ncols(),
            r.e.ncols()
        )?;
        match &self.scenario {
            Some(path) => writeln!(
                f,
                "Parameters: the Taiji default with the [params] of {} (its initial state, \
                 control and disturbances do not enter).",
                path.display()
            )?,
            None => writeln!(f, "Parameters: the Taiji default.")?,
        }
        writeln!(
            f,
            "\nAffine term c = f(x0, u0, w0) (not zero: the CW-designed formation is not a \
             two-body solution); entries not listed are zero:"
        )?;
        for (Signal { name, unit }, value) in r.states.iter().zip(r.c.iter()) {
            if *value != 0.0 {
                writeln!(f, "  d({name})/dt = {value:+.6e} {}", rate_unit(unit))?;
            }
        }
        writeln!(
            f,
            "\nEigenvalues of A ({} of them; conjugate pairs on one row), n = {:.6e} rad/s:",
            self.modes.len(),
            dfacs_core::frames::mean_motion::<f64>(&lin.params)
        )?;
        write!(
            f,
            "{}",
            Table {
                modes: &self.modes,
                n: dfacs_core::frames::mean_motion::<f64>(&lin.params)
            }
        )?;
        writeln!(
            f,
            "\nDiscrete form: zero-order hold at Ts = {} s.",
            self.discrete.ts
        )?;
        writeln!(f, "Files written:")?;
        for path in &self.files {
            writeln!(f, "  {}", path.display())?;
        }
        Ok(())
    }
}

/// The unit of a time derivative.
fn rate_unit(unit: &str) -> String {
    if unit.ends_with("/s") {
        format!("{unit}^2")
    } else {
        format!("{unit}/s")
    }
}

/// The modes as a table, conjugate pairs on one row; `n` [rad/s] is the
/// reference rate of the `|lambda|/n` column (the orbit rate).
pub struct Table<'a> {
    pub modes: &'a [Mode],
    pub n: f64,
}

impl fmt::Display for Table<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:>3}  {:>13} {:>14}  {:>12}  {:<34}  dominant (energy share >= 5%)",
            "#", "Re [rad/s]", "Im [rad/s]", "|lambda|/n", "behaviour"
        )?;
        let mut row = 0;
        for mode in self.modes.iter().filter(|m| m.eigenvalue.im >= 0.0) {
            row += 1;
            let l = mode.eigenvalue;
            let im = if l.im > 0.0 {
                format!("+-{:.6e}", l.im)
            } else {
                "0".to_owned()
            };
            let behaviour = match mode.behaviour() {
                Behaviour::Oscillation { frequency, damping } => {
                    format!("period {:.6e} s, damping {damping:+.1e}", 1.0 / frequency)
                }
                Behaviour::Exponential { e_folding, growing } => format!(
                    "{} e-folding {e_folding:.6e} s",
                    if growing { "grows," } else { "decays," }
                ),
                Behaviour::Neutral => "neutral".to_owned(),
            };
            writeln!(
                f,
                "{row:>3}  {:>+13.6e} {im:>14}  {:>12.6}  {behaviour:<34}  {} ({})",
                l.re,
                l.norm() / self.n,
                mode.label(0.05),
                mode.dominant
            )?;
        }
        Ok(())
    }
}
