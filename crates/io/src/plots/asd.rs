//! `asd.png` and `asd.svg`: the ASDs of each judged test-mass axis's
//! residual acceleration (plain Welch and the log-binned estimate judged)
//! against the requirement's curve, on log-log axes.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use dfacs_analysis::closed_loop::{AxisReport, ComplianceReport};
use dfacs_analysis::compliance::Requirement;

use crate::AXES;

use super::{Drawable, PlotError, lines_with_legend, write_png_and_svg};

fn log_points(frequency: &[f64], asd: &[f64]) -> Vec<(f64, f64)> {
    frequency
        .iter()
        .zip(asd)
        .filter(|(f, a)| **f > 0.0 && **a > 0.0)
        .map(|(f, a)| (f.log10(), a.log10()))
        .collect()
}

fn draw_axis<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    a: &AxisReport,
    requirement: &Requirement,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let total = log_points(&a.total.frequency, &a.total.asd);
    let coupling = log_points(&a.coupling.frequency, &a.coupling.asd);
    let binned: Vec<(f64, f64)> = a
        .binned
        .bins
        .iter()
        .filter(|b| b.frequency > 0.0 && b.asd > 0.0)
        .map(|b| (b.frequency.log10(), b.asd.log10()))
        .collect();
    let (low, high) = requirement.band;
    #[allow(clippy::cast_precision_loss)]
    let curve: Vec<(f64, f64)> = (0..=200)
        .map(|k| low * (high / low).powf(k as f64 / 200.0))
        .map(|f| (f.log10(), requirement.curve.asd(f).log10()))
        .collect();
    let (x_lo, x_hi) = total
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.0), hi.max(p.0))
        });
    // The y range spans the estimate and the requirement, not the
    // numerical floor of a quiet coupling term.
    let (y_lo, y_hi) = binned
        .iter()
        .chain(&curve)
        .chain(&total)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    let (x_lo, x_hi) = (x_lo.floor(), x_hi.ceil());
    let (y_lo, y_hi) = ((y_lo - 0.5).floor(), (y_hi + 0.5).ceil());
    let verdict = if a.verdict.pass { "pass" } else { "FAIL" };
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "TM{} {}: {verdict}, worst {:.2}x at {:.2e} Hz",
                a.test_mass, AXES[a.axis], a.verdict.worst_ratio, a.verdict.worst_at_hz
            ),
            ("sans-serif", 22),
        )
        .margin(12)
        .margin_right(25)
        .x_label_area_size(50)
        .y_label_area_size(100)
        // Drawn as log10 on linear axes: plotters' log axes lose their labels
        // on ranges this small.
        .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)
        .map_err(err)?;
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let (x_labels, y_labels) = ((x_hi - x_lo) as usize + 1, (y_hi - y_lo) as usize + 1);
    chart
        .configure_mesh()
        .x_desc("frequency [Hz]")
        .y_desc("ASD [m/s²/√Hz]")
        .x_labels(x_labels)
        .y_labels(y_labels)
        .x_label_formatter(&|v| format!("1e{v:.0}"))
        .y_label_formatter(&|v| format!("1e{v:.0}"))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    let series = [
        (
            total,
            "total F_M/m_M, Welch".to_owned(),
            RGBColor(150, 170, 230).stroke_width(1),
        ),
        (
            coupling,
            "coupling and actuation (F_C + F_E)/m_M".to_owned(),
            RED.stroke_width(1),
        ),
        (
            binned,
            "total, log-binned (judged)".to_owned(),
            BLUE.stroke_width(3),
        ),
        (curve, "requirement".to_owned(), BLACK.stroke_width(3)),
    ];
    lines_with_legend(&mut chart, series.into(), SeriesLabelPosition::UpperRight)
        .map_err(|e| e.0)?;
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    report: &ComplianceReport,
    requirement: &Requirement,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let cols = report.axes.len().clamp(1, 3);
    let rows = report.axes.len().div_ceil(cols).max(1);
    for (panel, a) in root.split_evenly((rows, cols)).iter().zip(&report.axes) {
        draw_axis(panel, a, requirement)?;
    }
    root.present().map_err(err)
}

struct AsdFigure<'a>(&'a ComplianceReport, &'a Requirement);

impl Drawable for AsdFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        draw(root, self.0, self.1).map_err(PlotError)
    }
}

/// Writes `asd.png` and `asd.svg` into `dir`: one panel per judged axis.
pub fn write_plot(
    dir: &Path,
    report: &ComplianceReport,
    requirement: &Requirement,
) -> Result<(), PlotError> {
    let cols = report.axes.len().clamp(1, 3);
    let rows = report.axes.len().div_ceil(cols).max(1);
    #[allow(clippy::cast_possible_truncation)]
    let size = (800 * cols as u32, 620 * rows as u32);
    write_png_and_svg(dir, "asd", size, &AsdFigure(report, requirement)).map(drop)
}
