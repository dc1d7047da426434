//! `asd.png` and `asd.svg`: the ASDs of TM_1's residual acceleration
//! against the requirement, on log-log axes.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use dfacs_analysis::closed_loop::{BAND, NoiseReport, REQUIREMENT_ASD};

use super::{Drawable, PlotError, lines_with_legend, write_png_and_svg};

fn log_points(frequency: &[f64], asd: &[f64]) -> Vec<(f64, f64)> {
    frequency
        .iter()
        .zip(asd)
        .filter(|(f, a)| **f > 0.0 && **a > 0.0)
        .map(|(f, a)| (f.log10(), a.log10()))
        .collect()
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    report: &NoiseReport,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let total = log_points(&report.total.frequency, &report.total.asd);
    let coupling = log_points(&report.coupling.frequency, &report.coupling.asd);
    let all = total.iter().chain(&coupling);
    let (x_lo, x_hi) = all
        .clone()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.0), hi.max(p.0))
        });
    let (y_lo, y_hi) = all.fold(
        (REQUIREMENT_ASD.log10(), REQUIREMENT_ASD.log10()),
        |(lo, hi), p| (lo.min(p.1), hi.max(p.1)),
    );
    let (x_lo, x_hi) = (x_lo.floor(), x_hi.ceil());
    let (y_lo, y_hi) = ((y_lo - 0.5).floor(), (y_hi + 0.5).ceil());
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "TM1 residual acceleration, sensitive axis (Welch, {} segments)",
                report.total.segments
            ),
            ("sans-serif", 26),
        )
        .margin(15)
        .margin_right(30)
        .x_label_area_size(55)
        .y_label_area_size(110)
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
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    let requirement = vec![
        (BAND.0.log10(), REQUIREMENT_ASD.log10()),
        (BAND.1.log10(), REQUIREMENT_ASD.log10()),
    ];
    let series = [
        (total, "total F_M/m_M".to_owned(), BLUE.stroke_width(2)),
        (
            coupling,
            "coupling and actuation (F_C + F_E)/m_M".to_owned(),
            RED.stroke_width(2),
        ),
        (
            requirement,
            "requirement 3e-15 m/s²/√Hz, 0.1-30 mHz".to_owned(),
            BLACK.stroke_width(4),
        ),
    ];
    lines_with_legend(&mut chart, series.into(), SeriesLabelPosition::UpperRight)
        .map_err(|e| e.0)?;
    root.present().map_err(err)
}

struct AsdFigure<'a>(&'a NoiseReport);

impl Drawable for AsdFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        draw(root, self.0).map_err(PlotError)
    }
}

/// Writes `asd.png` and `asd.svg` into `dir`.
pub fn write_plot(dir: &Path, report: &NoiseReport) -> Result<(), PlotError> {
    write_png_and_svg(dir, "asd", (1400, 900), &AsdFigure(report)).map(drop)
}
