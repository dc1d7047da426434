//! A judged run written as its run folder: the history (CSV, `.npz`),
//! `run.json`, the figures, and a complete closed-loop run's files
//! (`controller.json`, `controller.npz`, `residual.npz`, `loops.npz`,
//! `compliance.json`, `asd.csv`, `budget.npz`, `budget.json` and their
//! figures). Every door writes it here, so a folder is the same file for
//! file whichever door flew it, but for `run.json`'s `door` and wall time.

use std::path::Path;

use dfacs_analysis::closed_loop::{BudgetReport, ComplianceReport};
use dfacs_analysis::control::noise_budget::residual_row;
use dfacs_core::Kind;
use dfacs_core::state::NX;
use dfacs_files::{
    FileNote, LoopRecord, ModelHash, RunFolder, Status, Table, Work, model_hash, write_budget_json,
    write_budget_npz, write_compliance, write_controller_json, write_controller_npz, write_json,
    write_loops, write_residual, write_spectra,
};
use dfacs_plots::{Framing, render, write_asd, write_budget, write_loops as plot_loops};
use dfacs_scenario::{Judged, PlotSpec, RequirementSpec, Resolved};
use serde::Serialize;

use crate::control::FlownLoop;
use crate::error::Error;
use crate::prepare::Flown;
use crate::verdict::{Stability, Verdict};

/// The program every door records: one program, whichever door.
const PROGRAM: &str = "dfacs";

type WriteError = Box<dyn std::error::Error>;

/// Everything `run.json` holds.
#[derive(Serialize)]
pub struct RunRecord<'a> {
    /// `dfacs`.
    pub program: &'static str,
    /// The program's version.
    pub version: &'static str,
    /// The door the run came through (`dfacs simulate`, the Python
    /// package's `dfacs.simulate`).
    pub door: &'a str,
    /// The generated model the run flew.
    pub model: ModelHash,
    /// The scenario file, or "embedded default".
    pub origin: &'a str,
    /// How the run ended.
    pub status: Status,
    /// The flown loop's stability on the truth model.
    #[serde(rename = "loop")]
    pub stability: &'a Stability,
    /// The scenario as resolved.
    pub scenario: &'a Resolved,
    /// The run's work: rows, steps, evaluations, wall time.
    pub work: Work,
    /// The verdict's warnings.
    pub warnings: &'a [String],
    /// Each file of the folder and what it holds (none for a run kept in
    /// memory).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub files: Vec<FileNote>,
    /// Names and units of the history's columns (CSV header; `t` and the
    /// columns of `x` in the `.npz`).
    pub columns: Vec<String>,
}

impl Flown {
    /// `run.json`'s record of this run, judged by `verdict`, without its
    /// file list.
    pub fn record<'a>(&'a self, verdict: &'a Verdict<'_>, door: &'a str) -> RunRecord<'a> {
        let telemetry = self.flown.as_ref().map(|f| &f.telemetry);
        RunRecord {
            program: PROGRAM,
            version: env!("CARGO_PKG_VERSION"),
            door,
            model: model_hash(),
            origin: &self.origin,
            status: verdict.status.clone(),
            stability: &verdict.stability,
            scenario: &self.resolved,
            work: Work::of(&self.outcome, self.wall),
            warnings: &verdict.warnings,
            files: Vec::new(),
            columns: Table::new(&self.outcome.history, telemetry).columns(),
        }
    }

    /// Writes the run folder (created by [`RunFolder::create`] before the
    /// run). A complete run's folder is completed; one that failed, was
    /// interrupted or whose analysis failed keeps the `INCOMPLETE` marker
    /// with the reason, beside its history and `run.json`. The error is a
    /// write that failed (naming the file), or, with `run_errors`, the
    /// run's own failure of its kind.
    pub fn write(
        &self,
        verdict: &Verdict<'_>,
        folder: RunFolder,
        door: &str,
        run_errors: bool,
    ) -> Result<(), Error> {
        let dir = folder.dir().to_path_buf();
        let incomplete = |why: String, error: Error| {
            let _ = folder.mark_incomplete(&format!("{why}\n"));
            Err(error)
        };
        if let Err(e) = self.write_files(verdict, &folder, door) {
            let why = format!("cannot write {e}");
            let message = format!("{why}; {} is marked INCOMPLETE", dir.display());
            return incomplete(why, Error::failed(message));
        }
        let kept = |why: &str| format!("{why}; the history up to there is in {}", dir.display());
        let (why, error) = match (&verdict.status, &verdict.failure) {
            (Status::Complete, _) if verdict.interrupted => {
                let why = "the run's analysis was interrupted: the history is whole, and each \
                           analysis file here is whole, those not reached are missing"
                    .to_owned();
                let message = format!("{why}; {} is marked INCOMPLETE", dir.display());
                (why, Error::new(Kind::Interrupted, message))
            }
            (Status::Complete, None) => {
                return folder
                    .complete()
                    .map_err(|e| Error::failed(format!("cannot finish {}: {e}", dir.display())));
            }
            (Status::Failed(why), _) => {
                let why = format!("the run failed: {why}");
                let error = Error::failed(kept(&why));
                (why, error)
            }
            (Status::Interrupted(why), _) => {
                let why = format!("the run was {why}");
                let error = Error::new(Kind::Interrupted, kept(&why));
                (why, error)
            }
            (Status::Complete, Some(why)) => {
                let message = format!("{why}; {} is marked INCOMPLETE", dir.display());
                (why.clone(), Error::failed(message))
            }
        };
        let _ = folder.mark_incomplete(&format!("{why}\n"));
        if run_errors { Err(error) } else { Ok(()) }
    }

    fn write_files(
        &self,
        verdict: &Verdict<'_>,
        folder: &RunFolder,
        door: &str,
    ) -> Result<(), WriteError> {
        self.write_history(verdict, folder, door)?;
        if let Some(log) = &self.per_sample {
            let telemetry = self.flown.as_ref().map(|f| &f.telemetry);
            let npz = format!("{}.npz", whole_or_not("samples", &verdict.status));
            Table::new(log, telemetry).write_npz(&folder.path(&npz))?;
        }
        // Only a complete run's log makes spectra that can be read as whole.
        if let (Status::Complete, Some(flown), Some(record), Some(judged)) =
            (&verdict.status, &self.flown, &verdict.loops, &self.judged)
        {
            self.write_closed_loop(folder.dir(), flown, record, verdict, judged)?;
        }
        Ok(())
    }

    /// The history, `run.json` and the time-series figures.
    fn write_history(
        &self,
        verdict: &Verdict<'_>,
        folder: &RunFolder,
        door: &str,
    ) -> Result<(), WriteError> {
        let history = &self.outcome.history;
        let telemetry = self.flown.as_ref().map(|f| &f.telemetry);
        let stem = whole_or_not("history", &verdict.status);
        let (csv, npz) = (format!("{stem}.csv"), format!("{stem}.npz"));
        let table = Table::new(history, telemetry);
        table.write_csv(&folder.path(&csv))?;
        table.write_npz(&folder.path(&npz))?;
        let note = |file: &str, holds: &str| FileNote {
            file: file.to_owned(),
            holds: holds.to_owned(),
        };
        let mut record = self.record(verdict, door);
        record.files = vec![
            note(
                &csv,
                &format!(
                    "t, the {NX} states, u as applied and w per output row, and a flown \
                     controller's y, u_command, xc and saturated samples per interval; header \
                     `name [unit]`"
                ),
            ),
            note(
                &npz,
                &format!(
                    "`t` (N,) [s], `x` (N, {NX}), `u`, `w` and the controller's `y`, \
                     `u_command`, `xc`, `saturated`, each with `NAME_names` and `NAME_units`"
                ),
            ),
            note(
                "*.png, *.svg",
                &self
                    .resolved
                    .plots
                    .figure_stems(self.flown.is_some())
                    .join(", "),
            ),
        ];
        write_json(&folder.path("run.json"), &record)?;
        let plots = &self.resolved.plots;
        render(
            folder.dir(),
            history,
            &self.resolved.params,
            telemetry,
            &plots.figure_stems(telemetry.is_some()),
            &framing(plots),
        )?;
        Ok(())
    }

    /// The closed-loop files of a complete run.
    fn write_closed_loop(
        &self,
        dir: &Path,
        flown: &FlownLoop,
        record: &LoopRecord<'_>,
        verdict: &Verdict<'_>,
        judged: &Judged,
    ) -> Result<(), WriteError> {
        let plot_spec = &self.resolved.plots;
        write_controller_json(&dir.join("controller.json"), record)?;
        if let Some(figures) = &record.flown {
            write_loops(&dir.join("loops.npz"), &figures.shapes)?;
            if plot_spec.wants("loops") {
                plot_loops(dir, &figures.shapes, &figures.margins, &framing(plot_spec))?;
            }
        }
        write_controller_npz(
            &dir.join("controller.npz"),
            &flown.controller,
            &flown.limits,
            flown.spec.computation_delay,
            &record.provenance(),
        )?;
        write_residual(&dir.join("residual.npz"), &self.residual)?;
        let rate = 1.0 / flown.controller.ts;
        if let (Some(Ok(report)), Some(spec)) = (&verdict.compliance, &self.resolved.requirement) {
            write_compliance_files(dir, report, spec, judged, rate, plot_spec)?;
        }
        if let Some(Ok(report)) = &verdict.budget {
            write_budget_files(dir, report, judged, plot_spec)?;
        }
        Ok(())
    }
}

fn write_compliance_files(
    dir: &Path,
    report: &ComplianceReport,
    spec: &RequirementSpec,
    judged: &Judged,
    rate: f64,
    plot_spec: &PlotSpec,
) -> Result<(), WriteError> {
    write_compliance(&dir.join("compliance.json"), report, spec, rate)?;
    write_spectra(&dir.join("asd.csv"), report, &judged.requirement)?;
    if plot_spec.wants("asd") {
        write_asd(dir, report, &judged.requirement, &framing(plot_spec))?;
    }
    Ok(())
}

fn write_budget_files(
    dir: &Path,
    report: &BudgetReport,
    judged: &Judged,
    plot_spec: &PlotSpec,
) -> Result<(), WriteError> {
    write_budget_npz(&dir.join("budget.npz"), report)?;
    write_budget_json(&dir.join("budget.json"), report)?;
    if plot_spec.wants("budget") {
        let judged_rows: Vec<usize> = judged
            .axes
            .iter()
            .map(|&(test_mass, axis)| residual_row(test_mass, axis))
            .collect();
        write_budget(
            dir,
            report,
            &judged.requirement,
            &judged_rows,
            &framing(plot_spec),
        )?;
    }
    Ok(())
}

/// The stem of a series file of a run that ended as `status`: `stem`, or
/// `stem.incomplete` for a run that stopped early, lest a copy of it pass
/// for a whole run.
fn whole_or_not(stem: &str, status: &Status) -> String {
    match status {
        Status::Complete => stem.to_owned(),
        Status::Failed(_) | Status::Interrupted(_) => format!("{stem}.incomplete"),
    }
}

/// How `[plots]` frames the figures.
fn framing(spec: &PlotSpec) -> Framing {
    Framing {
        window: spec.window,
        width: spec.width,
        height: spec.height,
        settle: spec.settle,
    }
}
