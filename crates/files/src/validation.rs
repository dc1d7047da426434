//! The Table-2-style summary of the validation, the convergence sweep's
//! table, and the JSON form of both.

use std::fmt::Write;
use std::path::Path;

use dfacs_core::blocks::{self, Kind};
use dfacs_core::validation::CaseResult;
use dfacs_core::validation::convergence::Convergence;
use dfacs_core::validation::scenario::CaseMethod;
use serde::Serialize;

use crate::atomic::write_atomic;

/// One case's figures, as written to the JSON file.
#[derive(Serialize)]
pub(crate) struct CaseFigures {
    /// The case's number.
    pub case: u8,
    /// The integrator both paths ran with.
    pub integrator: String,
    /// The simulated span [s].
    pub span_s: f64,
    /// Largest test-mass position difference between the paths [m].
    pub tm_position_difference_m: f64,
    /// Largest test-mass velocity difference between the paths [m/s].
    pub tm_velocity_difference_m_per_s: f64,
    /// The paper's position difference [m].
    pub paper_position_m: f64,
    /// The paper's velocity difference [m/s].
    pub paper_velocity_m_per_s: f64,
    /// Largest test-mass offset over the span [m].
    pub largest_tm_offset_m: f64,
    /// Largest test-mass velocity over the span [m/s].
    pub largest_tm_velocity_m_per_s: f64,
    /// Largest difference per state block over the span, in the block's
    /// unit (the rotation angle [rad] for attitudes).
    pub block_differences: Vec<(String, f64)>,
    /// Wall time of the relative path [s].
    pub relative_wall_s: f64,
    /// Right-hand-side evaluations of the relative path.
    pub relative_rhs_evaluations: u64,
    /// Wall time of the absolute path [s].
    pub absolute_wall_s: f64,
    /// Right-hand-side evaluations of the absolute path.
    pub absolute_rhs_evaluations: u64,
}

fn integrator_name(i: &CaseMethod) -> String {
    match i {
        CaseMethod::Rk4 { step } => format!("RK4 {step} s"),
        CaseMethod::DormandPrince => "Dormand-Prince".into(),
    }
}

impl From<&CaseResult> for CaseFigures {
    fn from(r: &CaseResult) -> Self {
        CaseFigures {
            case: r.case.number,
            integrator: integrator_name(&r.case.integrator),
            span_s: r.case.span,
            tm_position_difference_m: r.tm_position(),
            tm_velocity_difference_m_per_s: r.tm_velocity(),
            paper_position_m: r.case.paper_position,
            paper_velocity_m_per_s: r.case.paper_velocity,
            largest_tm_offset_m: r.largest_tm_offset,
            largest_tm_velocity_m_per_s: r.largest_tm_velocity,
            block_differences: blocks::X
                .iter()
                .map(|b| (b.name.to_string(), r.max_where(|x| x.name == b.name)))
                .collect(),
            relative_wall_s: r.relative.wall_s,
            relative_rhs_evaluations: r.relative.stats.rhs_evaluations,
            absolute_wall_s: r.absolute.wall_s,
            absolute_rhs_evaluations: r.absolute.stats.rhs_evaluations,
        }
    }
}

/// The table printed by `dfacs validate`.
pub fn table(results: &[CaseResult]) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(
        out,
        "{:<4} {:<15} {:>11} {:>11} {:>9} {:>11} {:>11} {:>9} {:>11} {:>11} {:>9} {:>9} {:>10} {:>10}",
        "case",
        "integrator",
        "dr_TM [m]",
        "paper",
        "ratio",
        "dv_TM [m/s]",
        "paper",
        "ratio",
        "max|r_TM|",
        "max|v_TM|",
        "rel [s]",
        "abs [s]",
        "rel evals",
        "abs evals"
    );
    for r in results {
        let f = CaseFigures::from(r);
        let _ = writeln!(
            out,
            "{:<4} {:<15} {:>11.4e} {:>11.4e} {:>9.2e} {:>11.4e} {:>11.4e} {:>9.2e} {:>11.4e} {:>11.4e} {:>9.2} {:>9.2} {:>10} {:>10}",
            f.case,
            f.integrator,
            f.tm_position_difference_m,
            f.paper_position_m,
            f.tm_position_difference_m / f.paper_position_m,
            f.tm_velocity_difference_m_per_s,
            f.paper_velocity_m_per_s,
            f.tm_velocity_difference_m_per_s / f.paper_velocity_m_per_s,
            f.largest_tm_offset_m,
            f.largest_tm_velocity_m_per_s,
            f.relative_wall_s,
            f.absolute_wall_s,
            f.relative_rhs_evaluations,
            f.absolute_rhs_evaluations,
        );
    }
    let _ = writeln!(
        out,
        "\nlargest difference per block over the span (unit of the block; attitudes: angle [rad]):"
    );
    let _ = write!(out, "{:<7}", "block");
    for r in results {
        let _ = write!(out, " {:>11}", format!("case {}", r.case.number));
    }
    let _ = writeln!(out);
    for b in &blocks::X {
        let _ = write!(out, "{:<7}", b.name);
        for r in results {
            let _ = write!(out, " {:>11.3e}", r.max_where(|x| x.name == b.name));
        }
        let unit = if b.kind == Kind::Quaternion {
            "rad (angle)"
        } else {
            b.unit
        };
        let _ = writeln!(out, "  {unit}");
    }
    out
}

/// The table of `dfacs validate --convergence`.
pub fn convergence_table(c: &Convergence) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(
        out,
        "RK4 step sweep over case 1 (1 year), path difference against the step:"
    );
    let _ = writeln!(
        out,
        "{:>10} {:>14} {:>16} {:>14}",
        "step [s]", "dr_TM [m]", "dv_TM [m/s]", "dr_s [m]"
    );
    for p in &c.points {
        let _ = writeln!(
            out,
            "{:>10} {:>14.4e} {:>16.4e} {:>14.4e}",
            p.step_s,
            p.tm_position_difference_m,
            p.tm_velocity_difference_m_per_s,
            p.spacecraft_position_difference_m
        );
    }
    let _ = writeln!(
        out,
        "fitted order: TM position {:.2} (on {} points above 10x the floor), spacecraft position {:.2}",
        c.tm_position_order, c.points_fitted, c.spacecraft_position_order
    );
    let _ = writeln!(
        out,
        "floor: {:.3e} m = {:.2e} of the largest TM offset {:.3e} m: the smallest difference of the sweep, RK4's error at the finest step with the f64 rounding of the relative path's right-hand side",
        c.tm_position_floor_m,
        c.tm_position_floor_m / c.largest_tm_offset_m,
        c.largest_tm_offset_m
    );
    out
}

/// What `dfacs validate --json` writes.
#[derive(Serialize)]
struct Figures<'a> {
    program_version: &'a str,
    absolute_path_precision: &'a str,
    cases: Vec<CaseFigures>,
    #[serde(skip_serializing_if = "Option::is_none")]
    convergence: Option<&'a Convergence>,
}

/// Writes every figure of the cases and of the sweep as JSON to `path`.
pub fn write_json(
    path: &Path,
    program_version: &str,
    results: &[CaseResult],
    convergence: Option<&Convergence>,
) -> std::io::Result<()> {
    let figures = Figures {
        program_version,
        absolute_path_precision: "double-double (about 32 significant digits)",
        cases: results.iter().map(CaseFigures::from).collect(),
        convergence,
    };
    let text = serde_json::to_string_pretty(&figures).map_err(std::io::Error::other)?;
    write_atomic(path, |w| std::io::Write::write_all(w, text.as_bytes()))
}
