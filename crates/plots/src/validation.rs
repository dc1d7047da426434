//! Error-versus-time plots of one case, like the paper's figs. 4-8: the
//! difference between the two paths of each test mass's position and
//! velocity relative to its ORF, on a log scale.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use dfacs_core::blocks;
use dfacs_core::state::ASSEMBLIES;
use dfacs_core::validation::CaseResult;

use crate::drawing::{Drawable, PlotError, exponent_label, lines_with_legend, write_png_and_svg};

/// The difference over time [days] of the block of member `key` of the
/// test-mass group, instance `instance`; empty if the layout lacks it.
fn series(r: &CaseResult, key: &str, instance: usize) -> Vec<(f64, f64)> {
    let Some(b) = blocks::X.iter().position(|b| {
        b.member
            .is_some_and(|m| m.key == key && m.instance == instance)
    }) else {
        return Vec::new();
    };
    r.times
        .iter()
        .zip(&r.differences)
        .map(|(t, d)| (t / 86_400.0, d[b]))
        .collect()
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, r: &CaseResult) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let root = root
        .titled(
            &format!(
                "Case {}: relative path (f64) minus absolute path (double-double)",
                r.case.number
            ),
            ("sans-serif", 28),
        )
        .map_err(err)?;
    let t_end = r.times.last().copied().unwrap_or(1.0) / 86_400.0;
    let panels = [
        ("TM position relative to ORF", "|Δr_M| [m]", "r_M"),
        ("TM velocity relative to ORF", "|Δv_M| [m/s]", "v_M"),
    ];
    for (area, (title, label, key)) in root.split_evenly((2, 1)).iter().zip(panels) {
        let data: Vec<Vec<(f64, f64)>> = (1..=ASSEMBLIES).map(|i| series(r, key, i)).collect();
        // A log axis has no zero: exact agreement is drawn on its floor.
        let positive = data.iter().flatten().map(|p| p.1).filter(|v| *v > 0.0);
        let hi = positive.clone().fold(f64::MIN_POSITIVE, f64::max) * 3.0;
        let lo = positive.fold(hi / 9.0, f64::min) / 3.0;
        // Drawn as log10 on a linear axis: plotters' log axis loses its
        // labels on ranges as small as 1e-18.
        let data: Vec<Vec<(f64, f64)>> = data
            .into_iter()
            .map(|s| s.into_iter().map(|(t, v)| (t, v.max(lo).log10())).collect())
            .collect();
        let (lo, hi) = (lo.log10().floor(), hi.log10().ceil());
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 22))
            .margin(10)
            .margin_right(30)
            .x_label_area_size(50)
            .y_label_area_size(110)
            .build_cartesian_2d(0.0..t_end.max(f64::MIN_POSITIVE), lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("t [days]")
            .y_desc(label)
            .y_labels((hi - lo) as usize + 1)
            .y_label_formatter(&|v| exponent_label(*v))
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        let lines = data
            .into_iter()
            .enumerate()
            .zip([BLUE, RED, GREEN, MAGENTA].iter().cycle())
            .map(|((i, points), colour)| (points, format!("TM{}", i + 1), colour.stroke_width(2)))
            .collect();
        lines_with_legend(&mut chart, lines, SeriesLabelPosition::LowerRight).map_err(|e| e.0)?;
    }
    root.present().map_err(err)
}

struct ErrorFigure<'a>(&'a CaseResult);

impl Drawable for ErrorFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        draw(root, self.0).map_err(PlotError)
    }
}

/// Writes `case-N-error.png` and `.svg` into `dir`; returns the two paths.
pub fn write_case_errors(r: &CaseResult, dir: &Path) -> Result<[std::path::PathBuf; 2], PlotError> {
    let stem = format!("case-{}-error", r.case.number);
    write_png_and_svg(dir, &stem, (1400, 1000), &ErrorFigure(r))
}
