//! `loops.png` and `loops.svg`: the Bode plots of the flown loop, broken
//! at each plant input with the other loops closed (`loops.npz`): per
//! actuator block a column with the return ratio's magnitude and phase,
//! its gain crossover marked, and the input sensitivity `S` and
//! complementary sensitivity `T` of each of its loops.

use std::path::Path;

use nalgebra::Complex;
use plotters::coord::Shift;
use plotters::prelude::*;

use dfacs_analysis::control::loop_shapes::LoopShapes;
use dfacs_analysis::control::margins::LoopMargins;

use crate::drawing::{
    Drawable, Framing, PALETTE, PlotError, exponent_label, legend_strip, plot_error,
    write_png_and_svg,
};

/// The magnitudes drawn [dB]: a loop's gain runs to 300 dB at 1e-5 rad/s
/// (a double integrator under integral action), which would flatten the
/// crossover region.
const MAGNITUDE_DB: (f64, f64) = (-80.0, 120.0);
const SENSITIVITY_DB: (f64, f64) = (-80.0, 20.0);

struct LoopsFigure<'a> {
    shapes: &'a LoopShapes,
    margins: &'a [LoopMargins],
}

/// The actuator block a loop belongs to: `F_T_1` is in `F_T`.
fn block(input: &str) -> &str {
    input.rsplit_once('_').map_or(input, |(b, _)| b)
}

fn db(v: Complex<f64>) -> f64 {
    20.0 * v.norm().log10()
}

/// The phase in degrees, unwrapped along the frequency, starting in
/// (-270, 90] (a double integrator's -180 and a positive gain's 0 as
/// such).
fn unwrapped_phase(curve: &[Complex<f64>]) -> Vec<f64> {
    let mut out = Vec::with_capacity(curve.len());
    let mut previous: Option<f64> = None;
    for v in curve {
        let p = v.arg().to_degrees();
        let p = match previous {
            None => p - 360.0 * ((p - 90.0) / 360.0).ceil(),
            Some(q) => p + 360.0 * ((q - p) / 360.0).round(),
        };
        if p.is_finite() {
            previous = Some(p);
        }
        out.push(p);
    }
    out
}

impl LoopsFigure<'_> {
    fn panel<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        caption: &str,
        y_desc: &str,
        (x_lo, x_hi): (f64, f64),
        (y_lo, y_hi): (f64, f64),
        curves: Vec<(Vec<(f64, f64)>, ShapeStyle)>,
        marks: &[(f64, f64)],
    ) -> Result<(), PlotError> {
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 18))
            .margin(8)
            .margin_right(16)
            .x_label_area_size(40)
            .y_label_area_size(62)
            .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("ω [rad/s]")
            .y_desc(y_desc)
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&|v| exponent_label(*v))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(plot_error)?;
        for (x, y) in marks {
            if (y_lo..=y_hi).contains(y) {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(x_lo, *y), (x_hi, *y)],
                        RGBColor(120, 120, 120).stroke_width(1),
                    )))
                    .map_err(plot_error)?;
            }
            if x.is_finite() {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(*x, y_lo), (*x, y_hi)],
                        RGBColor(120, 120, 120).stroke_width(1),
                    )))
                    .map_err(plot_error)?;
            }
        }
        for (points, style) in curves {
            // A curve leaves the panel as separate runs, not pinned to its edge.
            for run in points.split(|p| !(y_lo..=y_hi).contains(&p.1)) {
                chart
                    .draw_series(LineSeries::new(run.to_vec(), style))
                    .map_err(plot_error)?;
            }
        }
        Ok(())
    }

    fn column<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        name: &str,
        loops: &[usize],
    ) -> Result<(), PlotError> {
        let s = self.shapes;
        let x: Vec<f64> = s.omega.iter().map(|w| w.log10()).collect();
        let x_range = (
            x.first().copied().unwrap_or(-5.0),
            x.last().copied().unwrap_or(1.0),
        );
        let entries: Vec<(String, ShapeStyle)> = loops
            .iter()
            .enumerate()
            .map(|(k, &j)| {
                let m = self.margins.get(j);
                let figure = |v: Option<f64>, unit: &str| {
                    v.map_or_else(|| "none".to_owned(), |v| format!("{v:.1}{unit}"))
                };
                let crossover = m
                    .and_then(|m| m.crossover)
                    .map_or_else(|| "none".to_owned(), |w| format!("{w:.3} rad/s"));
                let label = format!(
                    "{}: PM {} at {crossover}, GM {}",
                    s.inputs[j],
                    figure(m.and_then(|m| m.phase_margin_deg), "°"),
                    figure(m.and_then(|m| m.gain_margin_up_db), " dB"),
                );
                (label, PALETTE[k % PALETTE.len()].stroke_width(2))
            })
            .collect();
        let below = legend_strip(area, &entries)?;
        let rows = below.split_evenly((3, 1));
        let styled = |k: usize, width: u32, alpha: f64| {
            PALETTE[k % PALETTE.len()].mix(alpha).stroke_width(width)
        };
        let points = |values: Vec<f64>| -> Vec<(f64, f64)> {
            x.iter()
                .zip(values)
                .filter(|(_, v)| v.is_finite())
                .map(|(x, v)| (*x, v))
                .collect()
        };
        let decibels = |curve: &[Complex<f64>]| points(curve.iter().map(|v| db(*v)).collect());
        let crossovers: Vec<(f64, f64)> = loops
            .iter()
            .filter_map(|&j| self.margins.get(j)?.crossover)
            .map(|w| (w.log10(), 0.0))
            .collect();
        let magnitude = loops
            .iter()
            .enumerate()
            .map(|(k, &j)| (decibels(&s.l[j]), styled(k, 2, 1.0)))
            .collect();
        Self::panel(
            &rows[0],
            &format!("{name}: |L|, the loop broken at its input"),
            "|L| [dB]",
            x_range,
            MAGNITUDE_DB,
            magnitude,
            &crossovers,
        )?;
        let phases: Vec<Vec<f64>> = loops.iter().map(|&j| unwrapped_phase(&s.l[j])).collect();
        let (lo, hi) = phases
            .iter()
            .flatten()
            .filter(|v| v.is_finite())
            .fold((-180.0f64, -180.0f64), |(lo, hi), v| {
                (lo.min(*v), hi.max(*v))
            });
        let phase_range = ((lo / 90.0).floor() * 90.0, (hi / 90.0).ceil() * 90.0);
        let marks: Vec<(f64, f64)> = crossovers
            .iter()
            .map(|(w, _)| (*w, -180.0))
            .chain(std::iter::once((f64::NAN, -540.0)))
            .collect();
        let phase_curves = phases
            .into_iter()
            .enumerate()
            .map(|(k, p)| (points(p), styled(k, 2, 1.0)))
            .collect();
        Self::panel(
            &rows[1],
            &format!("{name}: arg L (-180° lines)"),
            "arg L [deg]",
            x_range,
            phase_range,
            phase_curves,
            &marks,
        )?;
        let sensitivity = loops
            .iter()
            .enumerate()
            .flat_map(|(k, &j)| {
                [
                    (decibels(&s.s[j]), styled(k, 2, 1.0)),
                    (decibels(&s.t[j]), styled(k, 1, 0.55)),
                ]
            })
            .collect();
        Self::panel(
            &rows[2],
            &format!("{name}: |S| (bold) and |T| (light)"),
            "[dB]",
            x_range,
            SENSITIVITY_DB,
            sensitivity,
            &[(f64::NAN, 0.0)],
        )
    }
}

impl Drawable for LoopsFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        root.fill(&WHITE).map_err(plot_error)?;
        let root = root
            .titled(
                "The flown loop at the plant input, each loop broken with the others closed",
                ("sans-serif", 28),
            )
            .map_err(plot_error)?;
        let groups = groups(&self.shapes.inputs);
        let columns = root.split_evenly((1, groups.len().max(1)));
        for (area, (name, loops)) in columns.iter().zip(&groups) {
            self.column(area, name, loops)?;
        }
        root.present().map_err(plot_error)
    }
}

/// The loops by actuator block, in order.
fn groups(inputs: &[String]) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    for (j, input) in inputs.iter().enumerate() {
        let name = block(input);
        match out.iter_mut().find(|(n, _)| n == name) {
            Some((_, loops)) => loops.push(j),
            None => out.push((name.to_owned(), vec![j])),
        }
    }
    out
}

/// Writes `loops.png` and `loops.svg` into `dir`.
pub fn write_loops(
    dir: &Path,
    shapes: &LoopShapes,
    margins: &[LoopMargins],
    framing: &Framing,
) -> Result<(), PlotError> {
    #[allow(clippy::cast_possible_truncation)]
    let columns = groups(&shapes.inputs).len().max(1) as u32;
    let pixels = framing.size((560 * columns, 1250));
    write_png_and_svg(dir, "loops", pixels, &LoopsFigure { shapes, margins }).map(drop)
}
