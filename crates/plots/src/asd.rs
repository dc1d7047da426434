//! `asd.png` and `asd.svg`: the ASDs of each judged test-mass axis's
//! residual acceleration against the requirement's curve, on log-log axes
//! over the requirement's band: the log-binned estimate judged, as a line
//! with markers, over the plain Welch estimate it bins, with each bin's
//! pass threshold (`asd.csv` holds the coupling and actuation part).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use dfacs_analysis::closed_loop::{AxisReport, ComplianceReport};
use dfacs_analysis::compliance::Requirement;

use crate::drawing::{
    Chart, Drawable, Framing, PlotError, inside, legend_strip, plot_error, write_png_and_svg,
};
use dfacs_scenario::AXES;

/// Margin about the requirement's band and the data [decades].
pub(crate) const MARGIN: f64 = 0.15;

/// `(log10 f, log10 asd)` of the positive points with f in `x` (decades).
pub(crate) fn log_points(
    points: impl Iterator<Item = (f64, f64)>,
    x: (f64, f64),
) -> Vec<(f64, f64)> {
    points
        .filter(|(f, a)| *f > 0.0 && *a > 0.0)
        .map(|(f, a)| (f.log10(), a.log10()))
        .filter(|(f, _)| (x.0..=x.1).contains(f))
        .collect()
}

/// `(log10 f, log10 asd)` of the requirement's curve over its band.
#[allow(clippy::cast_precision_loss)]
pub(crate) fn requirement_curve(requirement: &Requirement) -> Vec<(f64, f64)> {
    let (low, high) = requirement.band;
    (0..=200)
        .map(|k| low * (high / low).powf(k as f64 / 200.0))
        .map(|f| (f.log10(), requirement.curve.asd(f).log10()))
        .collect()
}

/// The labelled ticks of a log10 axis over `(lo, hi)`, as (log10 value,
/// label): each decade, and 2 and 5 times it where the axis spans under
/// three decades. Drawn by hand: plotters' log axes lose their labels on
/// ranges this small, and its linear ticks fall between decades.
pub(crate) fn log_ticks((lo, hi): (f64, f64)) -> Vec<(f64, String)> {
    let mantissas: &[f64] = if hi - lo < 3.0 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    // The exponents are small: these are log10 of finite ASDs.
    #[allow(clippy::cast_possible_truncation)]
    let decades = lo.floor() as i32..=hi.ceil() as i32;
    decades
        .flat_map(|d| {
            mantissas
                .iter()
                .map(move |m| (f64::from(d) + m.log10(), format!("{m}e{d}")))
        })
        .filter(|(v, _)| (lo..=hi).contains(v))
        .collect()
}

/// The log-log axes of an ASD over `body`: frequency [Hz] on x, the
/// acceleration ASD on y, both spans given in log10, with their decade
/// ticks and grid.
pub(crate) fn asd_axes<'a, DB: DrawingBackend>(
    body: &'a DrawingArea<DB, Shift>,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<Chart<'a, DB>, PlotError> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| PlotError(e.to_string());
    let mut chart = ChartBuilder::on(body)
        .margin(12)
        .margin_right(25)
        .x_label_area_size(50)
        .y_label_area_size(100)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .x_desc("frequency [Hz]")
        .y_desc("ASD [m/s²/√Hz]")
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(err)?;
    draw_ticks(body, &mut chart, &log_ticks(x), &log_ticks(y))?;
    Ok(chart)
}

/// Draws ticks placed by hand (as [`log_ticks`] gives them) on `chart`,
/// which `body` holds: a grid line across the plotting area at each, its
/// label a little below the x axis or left of the y axis. Either list may
/// be empty where plotters labels that axis itself.
pub(crate) fn draw_ticks<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    chart: &mut Chart<'_, DB>,
    x_ticks: &[(f64, String)],
    y_ticks: &[(f64, String)],
) -> Result<(), PlotError> {
    let (x, y) = (chart.x_range(), chart.y_range());
    let grid = RGBColor(215, 215, 215);
    chart
        .draw_series(
            x_ticks
                .iter()
                .map(|(v, _)| PathElement::new(vec![(*v, y.start), (*v, y.end)], grid))
                .chain(
                    y_ticks
                        .iter()
                        .map(|(v, _)| PathElement::new(vec![(x.start, *v), (x.end, *v)], grid)),
                ),
        )
        .map_err(plot_error)?;
    let (bx, by) = body.get_base_pixel();
    let label = ("sans-serif", 15).into_text_style(body);
    // Each label a little below its x tick, or left of its y tick.
    let below = (Pos::new(HPos::Center, VPos::Top), (0, 8));
    let left = (Pos::new(HPos::Right, VPos::Center), (-8, 0));
    for ((_, text), at, (anchor, (dx, dy))) in x_ticks
        .iter()
        .map(|t| (t, (t.0, y.start), below))
        .chain(y_ticks.iter().map(|t| (t, (x.start, t.0), left)))
    {
        let (px, py) = chart.backend_coord(&at);
        body.draw(&Text::new(
            text.clone(),
            (px - bx + dx, py - by + dy),
            label.clone().pos(anchor),
        ))
        .map_err(plot_error)?;
    }
    Ok(())
}

fn draw_axis<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    a: &AxisReport,
    requirement: &Requirement,
) -> Result<(), PlotError> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| PlotError(e.to_string());
    let (low, high) = requirement.band;
    let x = (low.log10() - MARGIN, high.log10() + MARGIN);
    let welch = log_points(
        a.total
            .frequency
            .iter()
            .copied()
            .zip(a.total.asd.iter().copied()),
        x,
    );
    let binned = log_points(a.binned.bins.iter().map(|b| (b.frequency, b.asd)), x);
    let threshold = log_points(
        a.verdict
            .bins
            .iter()
            .map(|b| (b.frequency, b.requirement * b.threshold_ratio)),
        x,
    );
    let curve = requirement_curve(requirement);
    // The y range spans what is judged: the binned estimate, the
    // requirement and its threshold; the Welch scatter may run off it.
    let (y_lo, y_hi) = binned
        .iter()
        .chain(&curve)
        .chain(&threshold)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    let (y_lo, y_hi) = if y_lo < y_hi {
        (y_lo - 2.0 * MARGIN, y_hi + MARGIN)
    } else {
        (-16.0, -12.0)
    };
    let verdict = if a.verdict.pass { "pass" } else { "FAIL" };
    let body = root
        .titled(
            &format!(
                "TM{} {}: {verdict}, worst {:.2}x at {:.2e} Hz",
                a.test_mass, AXES[a.axis], a.verdict.worst_ratio, a.verdict.worst_at_hz
            ),
            ("sans-serif", 22),
        )
        .map_err(err)?;
    let light = RGBColor(170, 185, 225);
    let series = [
        ("total F_M/m_M, Welch", light.stroke_width(1), welch),
        (
            "pass threshold per bin",
            RGBColor(120, 120, 120).stroke_width(2),
            threshold,
        ),
        ("requirement", BLACK.stroke_width(3), curve),
        ("total, log-binned (judged)", BLUE.stroke_width(2), binned),
    ];
    let entries: Vec<(String, ShapeStyle)> = series
        .iter()
        .map(|(label, style, _)| ((*label).to_owned(), *style))
        .collect();
    let body = legend_strip(&body, &entries)?;
    let mut chart = asd_axes(&body, x, (y_lo, y_hi))?;
    for (label, style, points) in &series {
        for run in inside(points, (y_lo, y_hi)) {
            chart
                .draw_series(LineSeries::new(run, *style))
                .map_err(err)?;
        }
        if label.starts_with("total, log-binned") {
            chart
                .draw_series(
                    points
                        .iter()
                        .filter(|p| (y_lo..=y_hi).contains(&p.1))
                        .map(|p| Circle::new(*p, 4, style.filled())),
                )
                .map_err(err)?;
        }
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    report: &ComplianceReport,
    requirement: &Requirement,
) -> Result<(), PlotError> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| PlotError(e.to_string());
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
        draw(root, self.0, self.1)
    }
}

/// Writes `asd.png` and `asd.svg` into `dir`: one panel per judged axis,
/// at `framing`'s size where it gives one.
pub fn write_asd(
    dir: &Path,
    report: &ComplianceReport,
    requirement: &Requirement,
    framing: &Framing,
) -> Result<(), PlotError> {
    let cols = report.axes.len().clamp(1, 3);
    let rows = report.axes.len().div_ceil(cols).max(1);
    #[allow(clippy::cast_possible_truncation)]
    let default = (900 * cols as u32, 700 * rows as u32);
    write_png_and_svg(
        dir,
        "asd",
        framing.size(default),
        &AsdFigure(report, requirement),
    )
    .map(drop)
}
