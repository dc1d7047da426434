//! `dfacs simulate` and `dfacs scenario`: the run library's path from
//! scenario to run folder, wired to the progress bar, the interrupt
//! handler and the summary.

use std::path::{Path, PathBuf};
use std::time::Instant;

use dfacs_files::RunFolder;
use dfacs_run::{FlyOptions, Prepared, Scope, Source};
use dfacs_scenario::TAIJI_DEFAULT_TOML;

use crate::failure::Failure;
use crate::progress::Progress;

/// The door `run.json` records.
const DOOR: &str = "dfacs simulate";

/// `dfacs simulate`.
#[derive(clap::Args, Debug, Clone)]
pub struct SimulateArgs {
    /// The scenario (TOML). Without one, the embedded Taiji default, which
    /// `dfacs scenario --print-default` writes out as a start.
    pub scenario: Option<PathBuf>,
    /// The run folder [default: runs/NAME, NAME from the scenario].
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// No progress bar and no summary (warnings and errors still go to stderr).
    #[arg(long, short)]
    pub quiet: bool,
    /// Also write `samples.npz`: t, x, u, w and the controller's telemetry
    /// at every control sample (checked before the run against
    /// `[limits] per_sample_bytes`).
    #[arg(long)]
    pub per_sample: bool,
    /// Exit with status 3 when a complete closed-loop run breaks its
    /// requirement (compliance.json's `pass` is false), or cannot judge it
    /// (its band holds no frequency the run resolves); the folder is
    /// written in full either way.
    #[arg(long)]
    pub fail_on_violation: bool,
}

/// `dfacs scenario`.
#[derive(clap::Args, Debug, Clone)]
#[group(required = true, multiple = false)]
pub struct ScenarioArgs {
    /// Write the embedded default scenario, commented, to stdout.
    #[arg(long)]
    pub print_default: bool,
    /// Check a scenario as `simulate` would, without running it: exit 0
    /// and its size (output rows, control samples) or exit 2 and the field.
    #[arg(long, value_name = "SCENARIO")]
    pub check: Option<PathBuf>,
}

/// `dfacs scenario --print-default | --check SCENARIO`.
pub fn scenario(args: &ScenarioArgs) -> Result<(), Failure> {
    let Some(path) = &args.check else {
        return crate::stdout::print(TAIJI_DEFAULT_TOML);
    };
    let ready = Prepared::new(&Source::File(path)).map_err(|e| Failure::of(&e))?;
    let resolved = ready.resolved();
    let rows = dfacs_core::simulate::output_times(resolved.span, resolved.output_interval).len();
    let samples = ready
        .period()
        .map_or(0.0, |p| (resolved.span / p).floor() + 1.0);
    crate::stdout::print(&format!(
        "{}: valid; {rows} output rows, {samples} control samples\n",
        ready.origin()
    ))
}

/// `dfacs simulate`: runs the scenario and writes its run folder, then
/// reports: a closed stdout or stderr loses no file.
pub fn run(args: &SimulateArgs) -> Result<(), Failure> {
    // Before the folder is touched, so that a signal finds the run ready.
    let stop = crate::signals::install()?;
    let source = Source::file_or_default(args.scenario.as_deref());
    let ready = Prepared::new(&source).map_err(|e| Failure::of(&e))?;
    // Checked before the folder is touched.
    if args.per_sample {
        ready.check_per_sample().map_err(|e| Failure::of(&e))?;
    }
    let name = ready.resolved().name.clone();
    let dir = args
        .output
        .clone()
        .unwrap_or_else(|| Path::new("runs").join(folder_name(&name)));
    let folder = RunFolder::create(&dir).map_err(|e| Failure::of(&e))?;

    let started = Instant::now();
    let bar = Progress::new(&name, args.quiet);
    let span = ready.resolved().span;
    let progress = &mut |t: f64| {
        let rate = t / started.elapsed().as_secs_f64().max(1e-9);
        bar.set(
            &format!("t {t:.0} / {span:.0} s, {rate:.0}x real time,"),
            t / span,
        );
    };
    let flown = ready.fly(FlyOptions {
        progress,
        stop,
        per_sample: args.per_sample,
    });
    bar.finish();
    // The stop flag reaches the analysis: a signal during it ends it.
    let verdict = flown.judge_until(Scope::Full, stop);
    let written = flown.write(&verdict, folder, DOOR, true);
    for w in &verdict.warnings {
        crate::failure::report("warning", w);
    }
    written.map_err(|e| Failure::of(&e))?;
    if !args.quiet {
        crate::stdout::print(&flown.summary(&verdict, Some(&dir)))?;
    }
    if args.fail_on_violation && verdict.violated() {
        let (why, file) = if verdict.stability.is_unstable() {
            ("the flown loop is unstable", "controller.json")
        } else {
            ("the run breaks its requirement", "compliance.json")
        };
        return Err(Failure::violation(format!(
            "{why}: see {}",
            dir.join(file).display()
        )));
    }
    // An unstable loop or a broken requirement is said first.
    if let Some(why) = verdict.unjudged().filter(|_| args.fail_on_violation) {
        return Err(Failure::violation(format!(
            "--fail-on-violation: the run's requirement is not judged ({why}): see {}",
            dir.join("run.json").display()
        )));
    }
    Ok(())
}

/// A folder name from a scenario name: letters, digits, `-`, `_`, `.`.
pub(crate) fn folder_name(name: &str) -> String {
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if clean.trim_matches('.').is_empty() {
        "run".to_owned()
    } else {
        clean
    }
}
