//! `dfacs simulate` and `dfacs scenario`: from scenario to run folder, with
//! the progress bar, the interrupt handler and the summary.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use dfacs_analysis::closed_loop::{analyse, budget_report, excursions};
use dfacs_analysis::control::noise_budget::{NoiseLoop, residual_row};
use dfacs_core::Kind;
use dfacs_core::residual::ResidualLog;
use dfacs_core::simulate::{History, Outcome, Sample};
use dfacs_core::state::{NU, NW, State};
use dfacs_io::AXES;
use dfacs_io::closed_loop::{
    LoopRecord, write_compliance, write_controller, write_log, write_spectra,
};
use dfacs_io::controller_file;
use dfacs_io::frequency_domain::{write_budget_json, write_budget_npz, write_loops};
use dfacs_io::input;
use dfacs_io::loop_spec::{Judged, RequirementSpec};
use dfacs_io::output::{self, FileNote, RunFolder, RunRecord, Status, Table, Work, run_warnings};
use dfacs_io::plots;
use dfacs_io::scenario::{
    DisturbanceSpec, FlownLoop, MAX_SCENARIO_BYTES, NoiseSpec, Resolved, Scenario,
    TAIJI_DEFAULT_TOML,
};
use dfacs_io::scenario_run::{FlownRun, ScenarioRun};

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
    /// Also write `samples.npz`: t, x, u, w and the controller's telemetry
    /// at every control sample (checked before the run against
    /// `[limits] per_sample_bytes`).
    #[arg(long)]
    pub per_sample: bool,
    /// Exit with status 3 when a complete closed-loop run breaks its
    /// requirement (compliance.json's `pass` is false); the folder is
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
        return crate::print(TAIJI_DEFAULT_TOML);
    };
    let (origin, scenario) = read(Some(path))?;
    let (resolved, inputs) = scenario
        .resolve(&origin, folder_of(Some(path)))
        .map_err(|e| Failure::input(e.to_string()))?;
    let period = inputs.law.period();
    ScenarioRun::new(&resolved, inputs, &origin).map_err(Failure::input)?;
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

/// The folder a scenario's files are found from: its own, or the current
/// one for the embedded default.
pub(crate) fn folder_of(path: Option<&Path>) -> &Path {
    path.and_then(Path::parent).unwrap_or(Path::new(""))
}

/// `dfacs simulate`: runs the scenario and writes its run folder, then
/// reports: a closed stdout or stderr loses no file.
pub fn run(args: &SimulateArgs) -> Result<(), Failure> {
    // Before the folder is touched, so that a signal finds the run ready.
    let stop = crate::signals::install()?;
    let (origin, scenario) = read(args.scenario.as_deref())?;
    let (resolved, inputs) = scenario
        .resolve(&origin, folder_of(args.scenario.as_deref()))
        .map_err(|e| Failure::input(e.to_string()))?;
    let ready = ScenarioRun::new(&resolved, inputs, &origin).map_err(Failure::input)?;
    let samples = ready.samples();
    let width = ready.flown.as_ref().map_or(0, |f| f.telemetry.width());
    // Checked before the folder is touched.
    let mut per_sample = if args.per_sample {
        Some(sample_log(&resolved, ready.flown.as_ref(), samples, width)?)
    } else {
        None
    };
    let dir = args
        .output
        .clone()
        .unwrap_or_else(|| Path::new("runs").join(folder_name(&resolved.name)));
    let folder = RunFolder::create(&dir).map_err(|e| Failure::of(&e))?;

    let mut log_sample = |s: &Sample<'_>| {
        if let Some(log) = per_sample.as_mut() {
            log.t.push(s.t);
            log.x.push(*s.x);
            log.u.push(*s.u);
            log.w.push(*s.w);
            log.telemetry.extend_from_slice(s.telemetry);
        }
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
    let run = ready.fly(progress, stop, Some(&mut log_sample));
    bar.finish();
    let wall = started.elapsed();

    let outcome = &run.outcome;
    let warnings = run_warnings(&resolved, &outcome.history);
    let status = Status::of(outcome.error.as_ref());
    let files = Files {
        folder: &folder,
        origin: &origin,
        resolved: &resolved,
        run: &run,
        warnings: &warnings,
        wall,
    };
    let mut written = files.write(&status);
    if let (Some(log), Ok(_)) = (&per_sample, &written) {
        let table = Table::new(log, run.flown.as_ref().map(|f| &f.telemetry));
        if let Err(e) = table.write_npz(&folder.path("samples.npz")) {
            written = Err(e.into());
        }
    }
    for w in &warnings {
        crate::failure::report("warning", w);
    }
    let (closed_loop, pass) = match written {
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
            summary(&origin, &resolved, outcome, &warnings, wall, &dir)
        ))?;
    }
    if args.fail_on_violation && pass == Some(false) {
        return Err(Failure::violation(format!(
            "the run breaks its requirement: see {}",
            dir.join("compliance.json").display()
        )));
    }
    Ok(())
}

/// Writes the closed-loop files into `dir` (the spectra only when the run
/// is long enough for one); returns the summary lines.
fn write_closed_loop(
    dir: &Path,
    flown: &FlownLoop,
    (log, saturated): (&ResidualLog, &[f64]),
    resolved: &Resolved,
    requirement: (&RequirementSpec, &Judged),
) -> Result<(String, Option<bool>), Box<dyn std::error::Error>> {
    use std::fmt::Write as _;
    let record = LoopRecord::new(flown)?;
    write_controller(&dir.join("controller.json"), &record)?;
    if let Some(figures) = &record.flown {
        write_loops(&dir.join("loops.npz"), &figures.shapes)?;
        if plots::wanted(&resolved.plots, "loops") {
            plots::loops::write_plot(dir, &figures.shapes, &figures.margins, &resolved.plots)?;
        }
    }
    controller_file::write_npz(
        &dir.join("controller.npz"),
        &flown.controller,
        &flown.limits,
        flown.spec.computation_delay,
        &record.provenance(),
    )?;
    write_log(&dir.join("residual.npz"), log)?;
    let mut summary = String::new();
    let figures = [
        (
            "design model",
            record.design.as_ref().map(|d| &d.on_design_model),
        ),
        ("truth model", record.flown.as_ref()),
    ];
    for (model, figures) in figures {
        let Some(figures) = figures else { continue };
        writeln!(
            summary,
            "  loop on the {model}: {} closed-loop poles, largest modulus {:.6}",
            figures.closed_loop_poles.len(),
            figures.largest_modulus
        )?;
        if let Some(((pm, pm_loop), (gm, gm_loop))) = figures.worst_margins() {
            writeln!(
                summary,
                "    smallest margins: phase {pm:.1} deg ({pm_loop}), gain {gm:.1} dB ({gm_loop})"
            )?;
        }
    }
    for (tm, e) in excursions(log, &resolved.housing.gap).iter().enumerate() {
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
    let rate = 1.0 / flown.controller.ts;
    let (spec, judged) = requirement;
    let pass = match analyse(log, rate, &judged.requirement, &judged.axes, judged.alpha) {
        Ok(report) => {
            write_compliance(&dir.join("compliance.json"), &report, spec, rate)?;
            write_spectra(&dir.join("asd.csv"), &report, &judged.requirement)?;
            if plots::wanted(&resolved.plots, "asd") {
                plots::asd::write_plot(dir, &report, &judged.requirement, &resolved.plots)?;
            }
            for a in &report.axes {
                let v = &a.verdict;
                writeln!(
                    summary,
                    "  TM{} {} residual acceleration: {}, worst {:.2}x the requirement at {:.2e} Hz",
                    a.test_mass,
                    AXES[a.axis],
                    if v.pass { "pass" } else { "FAIL" },
                    v.worst_ratio,
                    v.worst_at_hz
                )?;
            }
            writeln!(
                summary,
                "  requirement {} (pass probability of a run like this one {:.3})",
                if report.pass() { "met" } else { "NOT met" },
                report.pass_probability()
            )?;
            Some(report.pass())
        }
        Err(e) => {
            writeln!(summary, "  no spectrum: {e}")?;
            None
        }
    };
    summary.push_str(&write_budget(
        dir,
        flown,
        (log, saturated),
        resolved,
        judged,
    )?);
    Ok((summary, pass))
}

/// Writes the noise budget and the run against it (where the loop is
/// time-invariant and the run long enough for a spectrum); returns the
/// summary lines.
fn write_budget(
    dir: &Path,
    flown: &FlownLoop,
    (log, saturated): (&ResidualLog, &[f64]),
    resolved: &Resolved,
    judged: &Judged,
) -> Result<String, Box<dyn std::error::Error>> {
    let (asd_u, asd_w) = resolved
        .noise
        .as_ref()
        .map_or(([0.0; NU], [0.0; NW]), NoiseSpec::asd);
    let noise_loop = match NoiseLoop::new(
        &flown.plant,
        &flown.controller,
        &flown.spec.sensors,
        &asd_u,
        &asd_w,
        &resolved.params,
    ) {
        Ok(l) => l,
        Err(e) => return Ok(format!("  no noise budget: {e}\n")),
    };
    let rate = 1.0 / flown.controller.ts;
    let commands = (flown.controller.outputs.as_slice(), saturated);
    let report = match budget_report(&noise_loop, log, rate, judged.requirement.band, commands) {
        Ok(r) => r,
        Err(e) => return Ok(format!("  no noise budget: {e}\n")),
    };
    write_budget_npz(&dir.join("budget.npz"), &report)?;
    write_budget_json(&dir.join("budget.json"), &report)?;
    let judged_rows: Vec<usize> = judged
        .axes
        .iter()
        .map(|&(test_mass, axis)| residual_row(test_mass, axis))
        .collect();
    if plots::wanted(&resolved.plots, "budget") {
        plots::budget::write_plot(
            dir,
            &report,
            &judged.requirement,
            &judged_rows,
            &resolved.plots,
        )?;
    }
    let agreeing = report.agreement.iter().filter(|a| a.agrees).count();
    let mut lines = format!(
        "  noise budget against the run: {agreeing} of {} residuals agree (budget.json)\n",
        report.agreement.len()
    );
    for (a, saturated) in report.agreement.iter().zip(&report.saturated) {
        let why = saturated
            .iter()
            .map(|(command, samples)| {
                let plural = if *samples == 1.0 { "" } else { "s" };
                format!("; {command} saturated in {samples} sample{plural}")
            })
            .collect::<String>();
        lines.push_str(&format!(
            "    {}: {} of {} bins inside{why}\n",
            a.output,
            a.inside,
            a.bins.len(),
        ));
    }
    Ok(lines)
}

/// The per-sample log's room: `samples` rows of t, x, u, w and `width`
/// telemetry values, refused before the run beyond the scenario's bound.
fn sample_log(
    resolved: &Resolved,
    flown: Option<&FlownLoop>,
    samples: usize,
    width: usize,
) -> Result<History, Failure> {
    use dfacs_core::state::{NU, NW, NX};
    if flown.is_none() {
        return Err(Failure::input(
            "--per-sample: the run has no [controller] whose samples to log",
        ));
    }
    #[allow(clippy::cast_precision_loss)]
    let bytes = (samples * 8 * (1 + NX + NU + NW + width)) as f64;
    let limit = resolved.limits.per_sample_bytes;
    if bytes > limit {
        return Err(Failure::input(format!(
            "--per-sample: about {samples} samples of {} values need {:.2e} bytes, more than \
             limits.per_sample_bytes = {limit:e}; raise it in [limits] or shorten the span",
            1 + NX + NU + NW + width,
            bytes
        )));
    }
    Ok(History {
        t: Vec::with_capacity(samples),
        x: Vec::with_capacity(samples),
        u: Vec::with_capacity(samples),
        w: Vec::with_capacity(samples),
        telemetry: Vec::with_capacity(samples * width),
        telemetry_width: width,
    })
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

/// What a run folder is written from.
struct Files<'a> {
    folder: &'a RunFolder,
    origin: &'a str,
    resolved: &'a Resolved,
    run: &'a FlownRun,
    warnings: &'a [String],
    wall: Duration,
}

impl Files<'_> {
    /// Writes the history, `run.json` and the figures, and a complete
    /// closed-loop run's files; returns the closed-loop summary lines. An
    /// error names the file.
    fn write(&self, status: &Status) -> Result<(String, Option<bool>), Box<dyn std::error::Error>> {
        let run = self.run;
        self.write_run(status.clone(), run.flown.as_ref())?;
        // Only a complete run's log makes spectra that can be read as whole.
        match (status, &run.flown, &self.resolved.requirement, &run.judged) {
            (Status::Complete, Some(flown), Some(spec), Some(judged)) => write_closed_loop(
                self.folder.dir(),
                flown,
                (&run.residual, run.saturated()),
                self.resolved,
                (spec, judged),
            ),
            _ => Ok((String::new(), None)),
        }
    }

    fn write_run(
        &self,
        status: Status,
        flown: Option<&FlownLoop>,
    ) -> Result<(), Box<dyn std::error::Error>> {
        let (folder, outcome, resolved) = (self.folder, &self.run.outcome, self.resolved);
        let history = &outcome.history;
        // The history of a run that stopped early is named so, lest a copy
        // of it pass for a whole run.
        let stem = match status {
            Status::Complete => "history",
            Status::Failed(_) | Status::Interrupted(_) => "history.incomplete",
        };
        let (csv, npz) = (format!("{stem}.csv"), format!("{stem}.npz"));
        let table = Table::new(history, flown.map(|f| &f.telemetry));
        table.write_csv(&folder.path(&csv))?;
        table.write_npz(&folder.path(&npz))?;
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
                    &format!(
                        "t, the {nx} states, u as applied and w per output row, and a flown \
                         controller's y, u_command, xc and saturated samples per interval; \
                         header `name [unit]`"
                    ),
                ),
                note(
                    &npz,
                    &format!(
                        "`t` (N,) [s], `x` (N, {nx}), `u`, `w` and the controller's `y`, \
                         `u_command`, `xc`, `saturated`, each with `NAME_names` and `NAME_units`"
                    ),
                ),
                note(
                    "*.png, *.svg",
                    &plots::figure_stems(&resolved.plots, flown.is_some()).join(", "),
                ),
            ],
            columns: table.columns(),
        };
        record.write(&folder.path("run.json"))?;
        plots::render(
            folder.dir(),
            history,
            &resolved.params,
            flown.map(|f| &f.telemetry),
            &resolved.plots,
        )?;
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
        (_, Some(c)) => match (&c.file, c.sample_period) {
            (Some(file), _) => format!("state-space controller from {file}"),
            (None, Some(t)) => format!("LQG controller sampled every {t} s"),
            (None, None) => "LQG controller".to_owned(),
        },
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
        plots::figure_stems(&r.plots, r.controller.is_some()).join(", ")
    );
    out
}
