//! The summary of a judged run, as `dfacs simulate` prints it and the
//! Python result holds it.

use std::fmt::Write as _;
use std::path::Path;

use dfacs_core::state::State;
use dfacs_scenario::{AXES, DisturbanceSpec};

use crate::prepare::Flown;
use crate::verdict::Verdict;

impl Flown {
    /// The summary: what was flown and how, the loop's stability first
    /// where it is not stable, the work, the test masses, the verdict, and
    /// the files written into `dir` (none without one).
    pub fn summary(&self, verdict: &Verdict<'_>, dir: Option<&Path>) -> String {
        let r = &self.resolved;
        let mut out = format!("dfacs simulate: {} ({})\n", r.name, self.origin);
        if let Some(line) = verdict.stability.sentence() {
            let _ = writeln!(out, "  {line}");
        }
        let _ = writeln!(
            out,
            "  span {} s, {} rows every {} s; {}; {}; {}",
            r.span,
            self.outcome.history.t.len(),
            r.output_interval,
            self.method(),
            self.control(),
            self.disturbances()
        );
        let s = &self.outcome.stats;
        let secs = self.wall.as_secs_f64();
        let _ = writeln!(
            out,
            "  {} steps ({} rejected), {} evaluations of f, {} control samples; {secs:.2} s wall, {:.0}x real time",
            s.accepted,
            s.rejected,
            s.rhs_evaluations,
            self.outcome.samples,
            r.span / secs.max(1e-9),
        );
        if let Some(x) = self.outcome.history.x.last() {
            for (i, tm) in State::from_flat(x).tm.iter().enumerate() {
                let _ = writeln!(
                    out,
                    "  TM{} at the end: r_M = ({:.3e}, {:.3e}, {:.3e}) m",
                    i + 1,
                    tm.r_m[0],
                    tm.r_m[1],
                    tm.r_m[2]
                );
            }
        }
        out += &match verdict.warnings.len() {
            0 => "  no warnings\n".to_owned(),
            n => format!("  {n} warning(s), on stderr and in run.json\n"),
        };
        if let Some(dir) = dir {
            let _ = writeln!(
                out,
                "  wrote {}: history.csv, history.npz, run.json, {} (.png, .svg)",
                dir.display(),
                r.plots.figure_stems(r.controller.is_some()).join(", ")
            );
        }
        out += &closed_loop_lines(verdict);
        out
    }

    fn method(&self) -> String {
        let i = &self.resolved.integrator;
        match (&i.step, &i.rtol) {
            (Some(h), _) => format!("rk4, steps of at most {h} s"),
            (None, Some(rtol)) => format!("{:?} with rtol {rtol:e}", i.method).to_lowercase(),
            (None, None) => format!("{:?}", i.method).to_lowercase(),
        }
    }

    fn control(&self) -> String {
        let r = &self.resolved;
        match (&r.control, &r.controller) {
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
        }
    }

    fn disturbances(&self) -> String {
        let d = &self.resolved.disturbances;
        if d.is_empty() {
            return "no disturbances".to_owned();
        }
        let kinds: Vec<&str> = d
            .iter()
            .map(|d| match d {
                DisturbanceSpec::Constant { .. } => "constant",
                DisturbanceSpec::Srp { .. } => "solar radiation pressure",
            })
            .collect();
        format!("disturbances: {}", kinds.join(", "))
    }
}

/// The closed-loop lines of a complete run: the loops' poles and margins,
/// the excursions, the requirement per axis and the noise budget.
fn closed_loop_lines(verdict: &Verdict<'_>) -> String {
    let mut out = String::new();
    let (Some(record), Some(_)) = (&verdict.loops, &verdict.compliance) else {
        return out;
    };
    let figures = [
        (
            "design model",
            record.design.as_ref().map(|d| &d.on_design_model),
        ),
        ("truth model", record.flown.as_ref()),
    ];
    for (model, figures) in figures {
        let Some(figures) = figures else { continue };
        let _ = writeln!(
            out,
            "  loop on the {model}: {} closed-loop poles, largest modulus {:.6}",
            figures.closed_loop_poles.len(),
            figures.largest_modulus
        );
        if let Some(((pm, pm_loop), (gm, gm_loop))) = figures.worst_margins() {
            let _ = writeln!(
                out,
                "    smallest margins: phase {pm:.1} deg ({pm_loop}), gain {gm:.1} dB ({gm_loop})"
            );
        }
    }
    for (tm, e) in verdict.excursions.iter().enumerate() {
        let _ = writeln!(
            out,
            "  TM{} largest excursion: ({:.3e}, {:.3e}, {:.3e}) m; {:.2e} of the gap along {}",
            tm + 1,
            e.offset[0],
            e.offset[1],
            e.offset[2],
            e.share_of_gap,
            AXES[e.axis]
        );
    }
    match &verdict.compliance {
        Some(Ok(report)) => {
            for a in &report.axes {
                let v = &a.verdict;
                let _ = writeln!(
                    out,
                    "  TM{} {} residual acceleration: {}, worst {:.2}x the requirement at {:.2e} Hz",
                    a.test_mass,
                    AXES[a.axis],
                    if v.pass { "pass" } else { "FAIL" },
                    v.worst_ratio,
                    v.worst_at_hz
                );
            }
            let _ = writeln!(
                out,
                "  requirement {} (pass probability of a run like this one {:.3})",
                if report.pass() { "met" } else { "NOT met" },
                report.pass_probability()
            );
        }
        Some(Err(why)) => {
            let _ = writeln!(out, "  {why}");
        }
        None => {}
    }
    match &verdict.budget {
        Some(Ok(report)) => {
            let agreeing = report.agreement.iter().filter(|a| a.agrees).count();
            let _ = writeln!(
                out,
                "  noise budget against the run: {agreeing} of {} residuals agree (budget.json)",
                report.agreement.len()
            );
            for (a, saturated) in report.agreement.iter().zip(&report.saturated) {
                let why: String = saturated
                    .iter()
                    .map(|(command, samples)| {
                        let plural = if *samples == 1.0 { "" } else { "s" };
                        format!("; {command} saturated in {samples} sample{plural}")
                    })
                    .collect();
                let _ = writeln!(
                    out,
                    "    {}: {} of {} bins inside{why}",
                    a.output,
                    a.inside,
                    a.bins.len()
                );
            }
        }
        Some(Err(why)) => {
            let _ = writeln!(out, "  {why}");
        }
        None => {}
    }
    out
}
