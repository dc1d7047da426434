//! `dfacs simulate` and `dfacs scenario`: from scenario to run folder, with
//! the progress bar, the interrupt handler and the summary.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use dfacs_analysis::closed_loop::{ControllerRecord, analyse, excursions};
use dfacs_analysis::control::design::Design;
use dfacs_core::Kind;
use dfacs_core::residual::ResidualLog;
use dfacs_core::simulate::{
    ControlInput, Outcome, Sample, SampledNoise, Simulation, simulate_until,
};
use dfacs_core::state::State;
use dfacs_io::AXES;
use dfacs_io::closed_loop::{write_controller, write_log, write_spectra};
use dfacs_io::input;
use dfacs_io::output::{self, FileNote, RunFolder, RunRecord, Status, Work, run_warnings};
use dfacs_io::plots;
use dfacs_io::scenario::{
    DisturbanceSpec, Law, MAX_SCENARIO_BYTES, Resolved, Scenario, TAIJI_DEFAULT_TOML,
};

use crate::failure::Failure;
use crate::progress::Progress;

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
        return crate::print(TAIJI_DEFAULT_TOML);
    };
    let (origin, scenario) = read(Some(path))?;
    let (resolved, inputs) = scenario
        .resolve(&origin)
        .map_err(|e| Failure::input(e.to_string()))?;
    let period = inputs.law.period();
    control_input(inputs.law, &resolved, &origin)?;
    let rows = dfacs_core::simulate::output_times(resolved.span, resolved.output_interval).len();
    let samples = period.map_or(0.0, |p| (resolved.span / p).floor() + 1.0);
    crate::print(&format!(
        "{origin}: valid; {rows} output rows, {samples} control samples\n"
    ))
}

/// The scenario at `path` (read within [`MAX_SCENARIO_BYTES`]), or the
/// embedded default; with its origin for messages.
pub(crate) fn read(path: Option<&Path>) -> Result<(String, Scenario), Failure> {
    let Some(path) = path else {
        let default = Scenario::taiji_default().map_err(|e| Failure::input(e.to_string()))?;
        return Ok(("embedded default".to_owned(), default));
    };
    let origin = path.display().to_string();
    let file = std::fs::File::open(path)
        .map_err(|e| Failure::input(format!("cannot read {origin}: {e}")))?;
    let text = input::read_text(file, MAX_SCENARIO_BYTES, &origin).map_err(|e| Failure::of(&e))?;
    let scenario = Scenario::parse(&text, &origin).map_err(|e| Failure::input(e.to_string()))?;
    Ok((origin, scenario))
}

/// The control input the driver flies, and the design behind an LQG law;
/// a design that fails is a scenario the linear model refuses.
fn control_input(
    law: Law,
    resolved: &Resolved,
    origin: &str,
) -> Result<(ControlInput, Option<Design>), Failure> {
    law.into_control(&resolved.params)
        .map_err(|e| Failure::input(format!("{origin}: controller: {e}")))
}

/// `dfacs simulate`: runs the scenario and writes its run folder, then
/// reports: a closed stdout or stderr loses no file.
pub fn run(args: &SimulateArgs) -> Result<(), Failure> {
    // Before the folder is touched, so that a signal finds the run ready.
    let stop = crate::signals::install()?;
    let (origin, scenario) = read(args.scenario.as_deref())?;
    let (resolved, inputs) = scenario
        .resolve(&origin)
        .map_err(|e| Failure::input(e.to_string()))?;
    let (control, design) = control_input(inputs.law, &resolved, &origin)?;
    let dir = args
        .output
        .clone()
        .unwrap_or_else(|| Path::new("runs").join(folder_name(&resolved.name)));
    let folder = RunFolder::create(&dir).map_err(|e| Failure::of(&e))?;

    let mut noise = inputs.noise;
    // One entry per control sample, bounded by the scenario's limits.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let samples = design
        .as_ref()
        .map_or(0, |d| (resolved.span / d.spec.sample_period) as usize + 2);
    let mut residual = ResidualLog::with_capacity(samples);
    let params = &resolved.params;
    let mut log_sample = |s: &Sample<'_>| residual.record(s, params);
    let sim = Simulation {
        params: &resolved.params,
        x0: inputs.x0,
        span: resolved.span,
        output_interval: resolved.output_interval,
        integrator: inputs.integrator,
        control,
        disturbances: &inputs.disturbances,
        noise: noise.as_mut().map(|n| n as &mut dyn SampledNoise),
        on_sample: design
            .is_some()
            .then_some(&mut log_sample as &mut dyn FnMut(&Sample<'_>)),
        record_inputs: false,
    };
    let started = Instant::now();
    let bar = Progress::new(&resolved.name, args.quiet);
    let span = resolved.span;
    let progress = &mut |t: f64| {
        let rate = t / started.elapsed().as_secs_f64().max(1e-9);
        bar.set(
            &format!("t {t:.0} / {span:.0} s, {rate:.0}x real time,"),
            t / span,
        );
    };
    let outcome = simulate_until(sim, progress, stop);
    bar.finish();
    let wall = started.elapsed();

    let warnings = run_warnings(&resolved, &outcome.history);
    let status = Status::of(outcome.error.as_ref());
    let files = Files {
        folder: &folder,
        origin: &origin,
        resolved: &resolved,
        outcome: &outcome,
        warnings: &warnings,
        wall,
    };
    let written = files.write(&status, design.as_ref(), &residual);
    for w in &warnings {
        crate::failure::report("warning", w);
    }
    let closed_loop = match written {
        Ok(summary) => summary,
        Err(e) => {
            let why = format!("cannot write {e}");
            let _ = folder.mark_incomplete(&format!("{why}\n"));
            return Err(Failure::failed(format!(
                "{why}; {} is marked INCOMPLETE",
                dir.display()
            )));
        }
    };
    match status {
        Status::Complete => {}
        Status::Failed(why) => {
            let _ = folder.mark_incomplete(&format!("the run failed: {why}\n"));
            return Err(Failure::failed(format!(
                "the run failed: {why}; the history up to there is in {}",
                dir.display()
            )));
        }
        Status::Interrupted(why) => {
            let _ = folder.mark_incomplete(&format!("the run was {why}\n"));
            return Err(Failure::new(
                Kind::Interrupted,
                format!(
                    "the run was {why}; the history up to there is in {}",
                    dir.display()
                ),
            ));
        }
    }
    folder
        .complete()
        .map_err(|e| Failure::failed(format!("cannot finish {}: {e}", dir.display())))?;
    if !args.quiet {
        crate::print(&format!(
            "{}{closed_loop}",
            summary(&origin, &resolved, &outcome, &warnings, wall, &dir)
        ))?;
    }
    Ok(())
}

/// Writes the closed-loop files into `dir` (the spectra only when the run
/// is long enough for one); returns the summary lines.
fn write_closed_loop(
    dir: &Path,
    design: &Design,
    log: &ResidualLog,
    gap: &[f64; 3],
) -> Result<String, Box<dyn std::error::Error>> {
    use std::fmt::Write as _;
    let record = ControllerRecord::new(design);
    write_controller(&dir.join("controller.json"), &record)?;
    write_log(&dir.join("residual.npz"), log)?;
    let mut summary = String::new();
    let largest = design.closed_loop.last().map_or(0.0, |z| z.norm());
    writeln!(
        summary,
        "  LQG: {} closed-loop poles, largest modulus {largest:.6}",
        design.closed_loop.len()
    )?;
    if let Some(((pm, pm_loop), (gm, gm_loop))) = record.worst_margins() {
        writeln!(
            summary,
            "  smallest margins: phase {pm:.1} deg ({pm_loop}), gain {gm:.1} dB ({gm_loop})"
        )?;
    }
    for (tm, e) in excursions(log, gap).iter().enumerate() {
        writeln!(
            summary,
            "  TM{} largest excursion: ({:.3e}, {:.3e}, {:.3e}) m; {:.2e} of the gap along {}",
            tm + 1,
            e.offset[0],
            e.offset[1],
            e.offset[2],
            e.share_of_gap,
            AXES[e.axis]
        )?;
    }
    let rate = 1.0 / design.spec.sample_period;
    match analyse(log, rate) {
        Ok(report) => {
            write_spectra(&dir.join("asd.csv"), &report)?;
            plots::asd::write_plot(dir, &report)?;
            let line = |name: &str, b: &dfacs_analysis::closed_loop::BandFigures| {
                format!(
                    "  TM1 {name} ASD over 0.1-30 mHz: median {:.2}x, largest {:.2}x the requirement (at {:.2e} Hz)\n",
                    b.median_ratio, b.max_ratio, b.at_hz
                )
            };
            summary += &line("residual", &report.total_band);
            summary += &line("coupling", &report.coupling_band);
        }
        Err(e) => writeln!(summary, "  no spectrum: {e}")?,
    }
    Ok(summary)
}

/// A folder name from a scenario name: letters, digits, `-`, `_`, `.`.
fn folder_name(name: &str) -> String {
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

/// What a run folder is written from.
struct Files<'a> {
    folder: &'a RunFolder,
    origin: &'a str,
    resolved: &'a Resolved,
    outcome: &'a Outcome,
    warnings: &'a [String],
    wall: Duration,
}

impl Files<'_> {
    /// Writes the history, `run.json` and the figures, and a complete
    /// closed-loop run's files; returns the closed-loop summary lines. An
    /// error names the file.
    fn write(
        &self,
        status: &Status,
        design: Option<&Design>,
        residual: &ResidualLog,
    ) -> Result<String, Box<dyn std::error::Error>> {
        self.write_run(status.clone())?;
        // Only a complete run's log makes spectra that can be read as whole.
        match (status, design) {
            (Status::Complete, Some(design)) => write_closed_loop(
                self.folder.dir(),
                design,
                residual,
                &self.resolved.housing.gap,
            ),
            _ => Ok(String::new()),
        }
    }

    fn write_run(&self, status: Status) -> Result<(), Box<dyn std::error::Error>> {
        let (folder, outcome, resolved) = (self.folder, self.outcome, self.resolved);
        let history = &outcome.history;
        // The history of a run that stopped early is named so, lest a copy
        // of it pass for a whole run.
        let stem = match status {
            Status::Complete => "history",
            Status::Failed(_) | Status::Interrupted(_) => "history.incomplete",
        };
        let (csv, npz) = (format!("{stem}.csv"), format!("{stem}.npz"));
        output::write_csv(&folder.path(&csv), history)?;
        output::write_npz(&folder.path(&npz), history)?;
        let note = |file: &str, holds: &str| FileNote {
            file: file.to_owned(),
            holds: holds.to_owned(),
        };
        let nx = dfacs_core::state::NX;
        let record = RunRecord {
            program: env!("CARGO_PKG_NAME"),
            version: env!("CARGO_PKG_VERSION"),
            model: output::model_hash(),
            origin: self.origin,
            status,
            scenario: resolved,
            work: Work::of(outcome, self.wall),
            warnings: self.warnings,
            files: vec![
                note(
                    &csv,
                    &format!("t and the {nx} states per output row; header `name [unit]`"),
                ),
                note(
                    &npz,
                    &format!("`t` (N,) [s] and `x` (N, {nx}), columns as in `columns`"),
                ),
                note("*.png, *.svg", &plots::figure_stems().join(", ")),
            ],
            columns: output::columns(),
        };
        record.write(&folder.path("run.json"))?;
        plots::render(folder.dir(), history, &resolved.params)?;
        Ok(())
    }
}

fn summary(
    origin: &str,
    r: &Resolved,
    outcome: &Outcome,
    warnings: &[String],
    wall: Duration,
    dir: &Path,
) -> String {
    let method = match (&r.integrator.step, &r.integrator.rtol) {
        (Some(h), _) => format!("rk4, steps of at most {h} s"),
        (None, Some(rtol)) => {
            format!("{:?} with rtol {rtol:e}", r.integrator.method).to_lowercase()
        }
        (None, None) => format!("{:?}", r.integrator.method).to_lowercase(),
    };
    let control = match (&r.control, &r.controller) {
        (_, Some(c)) => format!("LQG controller sampled every {} s", c.sample_period),
        (None, None) => "no control".to_owned(),
        (Some(c), None) => match c.sample_period {
            Some(t) => format!("control sampled every {t} s"),
            None => "continuous control".to_owned(),
        },
    };
    let disturbances = if r.disturbances.is_empty() {
        "no disturbances".to_owned()
    } else {
        let kinds: Vec<&str> = r
            .disturbances
            .iter()
            .map(|d| match d {
                DisturbanceSpec::Constant { .. } => "constant",
                DisturbanceSpec::Srp { .. } => "solar radiation pressure",
            })
            .collect();
        format!("disturbances: {}", kinds.join(", "))
    };
    let s = &outcome.stats;
    let secs = wall.as_secs_f64();
    let mut out = format!(
        "dfacs simulate: {} ({origin})\n  span {} s, {} rows every {} s; {method}; {control}; {disturbances}\n",
        r.name,
        r.span,
        outcome.history.t.len(),
        r.output_interval,
    );
    out += &format!(
        "  {} steps ({} rejected), {} evaluations of f, {} control samples; {secs:.2} s wall, {:.0}x real time\n",
        s.accepted,
        s.rejected,
        s.rhs_evaluations,
        outcome.samples,
        r.span / secs.max(1e-9),
    );
    if let Some(x) = outcome.history.x.last() {
        for (i, tm) in State::from_flat(x).tm.iter().enumerate() {
            out += &format!(
                "  TM{} at the end: r_M = ({:.3e}, {:.3e}, {:.3e}) m\n",
                i + 1,
                tm.r_m[0],
                tm.r_m[1],
                tm.r_m[2]
            );
        }
    }
    out += &match warnings.len() {
        0 => "  no warnings\n".to_owned(),
        n => format!("  {n} warning(s), on stderr and in run.json\n"),
    };
    out += &format!(
        "  wrote {}: history.csv, history.npz, run.json, {} (.png, .svg)\n",
        dir.display(),
        plots::figure_stems().join(", ")
    );
    out
}
