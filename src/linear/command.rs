//! `dfacs linearize`: arguments, the parameter file, the run and its report.

use core::fmt;
use std::path::{Path, PathBuf};

use super::discrete::{self, Discrete};
use super::export;
use super::modes::{self, Mode, Table};
use super::{Linearization, OperatingPoint, Signal, linearize};
use crate::params::Params;
use crate::scenario::Scenario;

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
    #[arg(long, default_value = ".")]
    pub output: PathBuf,
}

/// Why `dfacs linearize` stopped; `Display` is the one-line message.
#[derive(Debug)]
pub enum CommandError {
    /// The scenario file cannot be read or is not valid.
    Scenario(String),
    /// An argument out of range.
    Argument { name: &'static str, message: String },
    /// The linearisation, discretisation or modal analysis failed.
    Analysis(String),
    /// A file cannot be written.
    Write {
        path: PathBuf,
        error: std::io::Error,
    },
}

impl CommandError {
    /// The process exit status: 2 for refused input, 1 for a failed run.
    pub fn exit_code(&self) -> u8 {
        match self {
            CommandError::Scenario(_) | CommandError::Argument { .. } => 2,
            CommandError::Analysis(_) | CommandError::Write { .. } => 1,
        }
    }
}

impl fmt::Display for CommandError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CommandError::Scenario(message) | CommandError::Analysis(message) => {
                write!(f, "{message}")
            }
            CommandError::Argument { name, message } => write!(f, "--{name}: {message}"),
            CommandError::Write { path, error } => {
                write!(f, "cannot write {}: {error}", path.display())
            }
        }
    }
}

impl std::error::Error for CommandError {}

/// The parameters of the scenario at `path`, applied to the Taiji default
/// and validated.
fn load_params(path: &Path) -> Result<Params, CommandError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CommandError::Scenario(format!("cannot read {origin}: {e}")))?;
    let scenario =
        Scenario::parse(&text, &origin).map_err(|e| CommandError::Scenario(e.to_string()))?;
    scenario
        .params
        .apply(Params::taiji())
        .map_err(|e| CommandError::Scenario(format!("{origin}: params: {e}")))
}

/// Writes one file of the output folder.
type WriteFile<'a> = &'a dyn Fn(&Path) -> std::io::Result<()>;

/// What `dfacs linearize` computed and wrote.
pub struct Report {
    /// Where the parameters came from (`None`: the Taiji default).
    pub scenario: Option<PathBuf>,
    pub linearization: Linearization,
    pub discrete: Discrete,
    pub modes: Vec<Mode>,
    /// The files written, in order.
    pub files: Vec<PathBuf>,
}

/// Linearises at the nominal operating point, writes the three files.
pub fn run(args: &LinearizeArgs) -> Result<Report, CommandError> {
    let params = match &args.scenario {
        Some(path) => load_params(path)?,
        None => Params::taiji(),
    };
    if !args.t0.is_finite() {
        return Err(CommandError::Argument {
            name: "t0",
            message: format!("must be finite, got {}", args.t0),
        });
    }
    let point = OperatingPoint::nominal(&params, args.t0);
    let lin = linearize(&params, &point).map_err(|e| CommandError::Analysis(e.to_string()))?;
    let discrete = discrete::zoh(&lin.reduced, args.ts).map_err(|e| match e {
        discrete::DiscreteError::SampleTime(_) => CommandError::Argument {
            name: "ts",
            message: e.to_string(),
        },
        discrete::DiscreteError::NonFinite => CommandError::Analysis(e.to_string()),
    })?;
    let modes = modes::analyse(&lin.reduced, &modes::dofs(&params))
        .map_err(|e| CommandError::Analysis(format!("modal analysis: {e}")))?;
    std::fs::create_dir_all(&args.output).map_err(|error| CommandError::Write {
        path: args.output.clone(),
        error,
    })?;
    let writers: [(&str, WriteFile<'_>); 3] = [
        ("linear.json", &|p| {
            export::write_json(p, &lin, &discrete, &modes)
        }),
        ("linear.npz", &|p| export::write_npz(p, &lin, &discrete)),
        ("linear.mat", &|p| export::write_mat(p, &lin, &discrete)),
    ];
    let mut files = Vec::new();
    for (name, write) in writers {
        let path = args.output.join(name);
        write(&path).map_err(|error| CommandError::Write {
            path: path.clone(),
            error,
        })?;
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
            lin.params.n()
        )?;
        write!(
            f,
            "{}",
            Table {
                modes: &self.modes,
                n: lin.params.n()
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
