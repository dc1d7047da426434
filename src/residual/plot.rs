//! `asd.png` and `asd.svg`: the ASDs of TM_1's residual acceleration
//! against the requirement, on log-log axes.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{BAND, NoiseReport, REQUIREMENT_ASD};
use crate::output::write_atomically;
use crate::plots::{PlotError, register_font};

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
    for (points, name, style) in series {
        chart
            .draw_series(LineSeries::new(points, style))
            .map_err(err)?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font(("sans-serif", 16))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

/// Writes `asd.png` and `asd.svg` into `dir`.
pub fn write_plot(dir: &Path, report: &NoiseReport) -> Result<(), PlotError> {
    register_font()?;
    let size = (1400, 900);
    // The bitmap backend picks its encoder from the extension.
    let partial = dir.join("asd.partial.png");
    draw(
        BitMapBackend::new(&partial, size).into_drawing_area(),
        report,
    )
    .map_err(PlotError)?;
    std::fs::rename(&partial, dir.join("asd.png")).map_err(|e| PlotError(e.to_string()))?;
    let mut text = String::new();
    draw(
        SVGBackend::with_string(&mut text, size).into_drawing_area(),
        report,
    )
    .map_err(PlotError)?;
    write_atomically(&dir.join("asd.svg"), text.as_bytes()).map_err(|e| PlotError(e.to_string()))
}
