//! `budget.png` and `budget.svg`: the noise budget of each test mass's
//! residual acceleration along each ORF axis, each source's share stacked
//! (as PSDs add) under the budget's total and its own level as a line, with the run's log-binned
//! estimate on top: a point inside its bar (the 99% chi-square interval of
//! an estimate of the budget's spectrum) agrees with the budget, a red one
//! does not. The requirement is drawn on the judged axes.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use dfacs_analysis::closed_loop::BudgetReport;
use dfacs_analysis::compliance::Requirement;

use crate::drawing::{
    Drawable, Framing, PALETTE, PlotError, exponent_label, legend_strip, plot_error,
    write_png_and_svg,
};

struct BudgetFigure<'a> {
    report: &'a BudgetReport,
    requirement: &'a Requirement,
    /// Rows of the budget (`3 (test mass - 1) + axis`) judged against it.
    judged: &'a [usize],
}

fn colour(source: usize) -> RGBColor {
    PALETTE[source % PALETTE.len()]
}

impl BudgetFigure<'_> {
    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        r: usize,
    ) -> Result<(), PlotError> {
        let report = self.report;
        let b = &report.budget;
        let log_f: Vec<f64> = b.frequency.iter().map(|f| f.log10()).collect();
        let total = b.total(r);
        let measured = report.measured.get(r);
        let agreement = report.agreement.get(r);
        let judged = self.judged.contains(&r);
        let (low, high) = report.band;
        let requirement: Vec<(f64, f64)> = if judged {
            #[allow(clippy::cast_precision_loss)]
            (0..=100)
                .map(|k| low * (high / low).powf(k as f64 / 100.0))
                .map(|f| (f.log10(), self.requirement.curve.asd(f).log10()))
                .collect()
        } else {
            Vec::new()
        };
        let finite = |v: &f64| v.is_finite() && *v > 0.0;
        let top = total
            .iter()
            .filter(|v| finite(v))
            .map(|p| 0.5 * p.log10())
            .chain(
                measured
                    .iter()
                    .flat_map(|m| m.bins.iter().map(|b| b.asd.log10())),
            )
            .chain(requirement.iter().map(|p| p.1))
            .fold(f64::NEG_INFINITY, f64::max);
        let bottom = total
            .iter()
            .filter(|v| finite(v))
            .map(|p| 0.5 * p.log10())
            .fold(f64::INFINITY, f64::min);
        if !top.is_finite() || !bottom.is_finite() {
            return Ok(());
        }
        let (y_hi, y_lo) = ((top + 0.3).ceil(), (bottom - 1.0).floor().max(top - 6.0));
        let (x_lo, x_hi) = (
            log_f.first().copied().unwrap_or(-5.0),
            log_f.last().copied().unwrap_or(0.0),
        );
        let caption = match (agreement, report.saturated.get(r)) {
            (Some(a), Some(s)) if !s.is_empty() => format!(
                "{}: {} of {} bins agree; {} saturated",
                a.output,
                a.inside,
                a.bins.len(),
                s.iter()
                    .map(|(c, _)| c.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            (Some(a), _) => format!("{}: {} of {} bins agree", a.output, a.inside, a.bins.len()),
            (None, _) => b.outputs.get(r).cloned().unwrap_or_default(),
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 20))
            .margin(10)
            .margin_right(20)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)
            .map_err(plot_error)?;
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let y_labels = (y_hi - y_lo) as usize + 1;
        chart
            .configure_mesh()
            .x_desc("frequency [Hz]")
            .y_desc("ASD [m/s²/√Hz]")
            .x_labels(8)
            .y_labels(y_labels)
            .x_label_formatter(&|v| exponent_label(*v))
            .y_label_formatter(&|v| exponent_label(*v))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(plot_error)?;
        // The band judged, shaded.
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(low.log10(), y_lo), (high.log10(), y_hi)],
                RGBColor(235, 235, 215).mix(0.5).filled(),
            )))
            .map_err(plot_error)?;
        // Each source's layer between the running sums below and with it,
        // the largest share of the band at the bottom: on a log axis a
        // layer's thickness then grows with its share. Each source's own
        // level is drawn as a thin line of its colour.
        let clip = |psd: f64| {
            if psd > 0.0 {
                (0.5 * psd.log10()).max(y_lo)
            } else {
                y_lo
            }
        };
        let power = b.band_power(r, report.band);
        let mut order: Vec<usize> = (0..power.len()).collect();
        order.sort_by(|&i, &j| power[j].total_cmp(&power[i]));
        let mut below = vec![0.0; b.frequency.len()];
        for &s in &order {
            let layer = &b.psd[r][s];
            let above: Vec<f64> = below.iter().zip(layer).map(|(a, v)| a + v).collect();
            let mut outline: Vec<(f64, f64)> = log_f
                .iter()
                .zip(&above)
                .map(|(x, v)| (*x, clip(*v)))
                .collect();
            outline.extend(log_f.iter().zip(&below).rev().map(|(x, v)| (*x, clip(*v))));
            chart
                .draw_series(std::iter::once(Polygon::new(
                    outline,
                    colour(s).mix(0.75).filled(),
                )))
                .map_err(plot_error)?;
            below = above;
        }
        for &s in &order {
            let own: Vec<(f64, f64)> = log_f
                .iter()
                .zip(&b.psd[r][s])
                .filter(|(_, v)| **v > 0.0 && 0.5 * v.log10() > y_lo)
                .map(|(x, v)| (*x, 0.5 * v.log10()))
                .collect();
            chart
                .draw_series(LineSeries::new(own, colour(s).stroke_width(1)))
                .map_err(plot_error)?;
        }
        let total_line: Vec<(f64, f64)> = log_f
            .iter()
            .zip(&total)
            .filter(|(_, v)| finite(v))
            .map(|(x, v)| (*x, 0.5 * v.log10()))
            .collect();
        chart
            .draw_series(LineSeries::new(total_line, BLACK.stroke_width(2)))
            .map_err(plot_error)?;
        if !requirement.is_empty() {
            chart
                .draw_series(LineSeries::new(
                    requirement,
                    RGBColor(170, 0, 0).stroke_width(3),
                ))
                .map_err(plot_error)?;
        }
        if let Some(a) = agreement {
            for bin in &a.bins {
                let x = bin.frequency.log10();
                let bar = [
                    (x, (bin.predicted * bin.ratio_low).log10()),
                    (x, (bin.predicted * bin.ratio_high).log10()),
                ];
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        bar.to_vec(),
                        RGBColor(90, 90, 90).stroke_width(2),
                    )))
                    .map_err(plot_error)?;
                let dot = if bin.inside {
                    BLACK.filled()
                } else {
                    RGBColor(220, 0, 0).filled()
                };
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (x, bin.measured.log10()),
                        4,
                        dot,
                    )))
                    .map_err(plot_error)?;
            }
        }
        Ok(())
    }
}

impl Drawable for BudgetFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        root.fill(&WHITE).map_err(plot_error)?;
        let root = root
            .titled(
                "Residual acceleration F_M/m_M: the linear noise budget and the run",
                ("sans-serif", 28),
            )
            .map_err(plot_error)?;
        // Areas are shown by a thick stroke of their colour.
        let area = |c: RGBColor| c.mix(0.75).stroke_width(12);
        let mut entries: Vec<(String, ShapeStyle)> = self
            .report
            .budget
            .sources
            .iter()
            .enumerate()
            .map(|(s, (name, kind))| (format!("{name} ({})", kind.as_str()), area(colour(s))))
            .collect();
        entries.extend([
            ("budget total".to_owned(), BLACK.stroke_width(2)),
            (
                "the run, log-binned (red: outside its bar)".to_owned(),
                BLACK.stroke_width(6),
            ),
            (
                "99% interval of an estimate of the budget".to_owned(),
                RGBColor(90, 90, 90).stroke_width(2),
            ),
            (
                "requirement (judged axes)".to_owned(),
                RGBColor(170, 0, 0).stroke_width(3),
            ),
            ("band judged".to_owned(), area(RGBColor(235, 235, 215))),
        ]);
        let panels = legend_strip(&root, &entries)?;
        let outputs = self.report.budget.outputs.len();
        let rows = outputs.div_ceil(3).max(1);
        for (r, area) in panels
            .split_evenly((rows, 3))
            .iter()
            .enumerate()
            .take(outputs)
        {
            self.draw_panel(area, r)?;
        }
        root.present().map_err(plot_error)
    }
}

/// Writes `budget.png` and `budget.svg` into `dir`; `judged` the budget's
/// rows the requirement applies to, at `framing`'s size where it gives one.
pub fn write_budget(
    dir: &Path,
    report: &BudgetReport,
    requirement: &Requirement,
    judged: &[usize],
    framing: &Framing,
) -> Result<(), PlotError> {
    let rows = report.budget.outputs.len().div_ceil(3).max(1);
    #[allow(clippy::cast_possible_truncation)]
    let pixels = framing.size((3 * 640, 110 + 520 * rows as u32));
    let figure = BudgetFigure {
        report,
        requirement,
        judged,
    };
    write_png_and_svg(dir, "budget", pixels, &figure).map(drop)
}
