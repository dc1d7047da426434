//! `dfacs validate`: runs the cases, prints the table, writes JSON and plots.

use std::path::PathBuf;

use dfacs_core::double_double::DoubleDouble;
use dfacs_core::validation::convergence::sweep;
use dfacs_core::validation::scenario::CASES;
use dfacs_core::validation::{CaseResult, run_case};
use dfacs_io::output::check_writable;
use dfacs_io::plots::validation as plots;
use dfacs_io::validation::{convergence_table, table, write_json};

use crate::failure::Failure;
use crate::progress::Progress;

/// Arguments of `dfacs validate`.
#[derive(clap::Args, Debug, Clone)]
pub struct ValidateArgs {
    /// Run only this case (1-5); all cases otherwise.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=5))]
    pub case: Option<u8>,
    /// Write all figures as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Folder for the error-versus-time plots (PNG and SVG).
    #[arg(long, short, default_value = "validation")]
    pub output: PathBuf,
    /// Sweep the RK4 step and fit the order of the path difference instead.
    #[arg(long)]
    pub convergence: bool,
    /// No progress bar; the report, the command's result, is still printed
    /// (as `simulate --quiet` still writes its run folder).
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs what `args` asks for and prints the report.
pub fn run(args: &ValidateArgs) -> Result<(), Failure> {
    // Every output is made and checked before the minutes of work.
    std::fs::create_dir_all(&args.output)
        .map_err(|e| Failure::input(format!("cannot create {}: {e}", args.output.display())))?;
    if let Some(path) = &args.json {
        check_writable(path).map_err(|e| Failure::input(format!("cannot write {e}")))?;
    }
    let mut report = String::new();
    let mut results: Vec<CaseResult> = Vec::new();
    let mut convergence = None;
    if args.convergence {
        let mut bar: Option<(String, Progress)> = None;
        let c = sweep(|label, path, fraction| {
            if bar.as_ref().is_none_or(|(l, _)| l != label) {
                if let Some((_, old)) = bar.take() {
                    old.finish();
                }
                bar = Some((label.to_owned(), Progress::new(label, args.quiet)));
            }
            if let Some((_, b)) = &bar {
                b.set(path, fraction);
            }
        })
        .map_err(|(case, error)| Failure::of(&error).prefixed(&format!("case {case}")))?;
        if let Some((_, b)) = bar {
            b.finish();
        }
        report.push_str(&convergence_table(&c));
        convergence = Some(c);
    } else {
        for case in CASES
            .iter()
            .filter(|c| args.case.is_none_or(|n| n == c.number))
        {
            let progress = Progress::new(&format!("case {}", case.number), args.quiet);
            let result =
                run_case::<DoubleDouble>(case, |path, fraction| progress.set(path, fraction))
                    .map_err(|error| {
                        Failure::of(&error).prefixed(&format!("case {}", case.number))
                    })?;
            progress.finish();
            let [png, svg] =
                plots::write(&result, &args.output).map_err(|e| Failure::failed(e.to_string()))?;
            report.push_str(&format!("plots: {} and {}\n", png.display(), svg.display()));
            results.push(result);
        }
        report.insert_str(0, &table(&results));
    }
    if let Some(path) = &args.json {
        write_json(
            path,
            env!("CARGO_PKG_VERSION"),
            &results,
            convergence.as_ref(),
        )
        .map_err(|e| Failure::failed(format!("cannot write {e}")))?;
        report.push_str(&format!("figures written to {}\n", path.display()));
    }
    crate::stdout::print(&report)
}
