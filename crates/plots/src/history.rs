//! The system-state curves of a run (the paper's section 4.1, item 7), as
//! PNG and SVG: the spacecraft's drift from its nominal position (its
//! orbit), the spacecraft relative to the formation frame, each test mass
//! relative to its optical assembly, the optical assemblies' angles and
//! rates, u as applied and a flown controller's measurements.
//!
//! Each figure has panels sharing the time axis, their legends above the
//! data; every axis is labelled with its quantity and unit, scaled to an
//! SI prefix that makes its numbers readable (um, nrad, ...). The y axis
//! spans the data after its settling transient ([`settled`]), which is
//! shaded and may run off scale. `[plots]` in the scenario picks the
//! figures, the time window, their size and the settling time.

use std::ops::Range;
use std::path::{Path, PathBuf};

use dfacs_analysis::control::flight::TelemetryLayout;
use dfacs_core::blocks;
use dfacs_core::params::Params;
use dfacs_core::rotation::attitude_error;
use dfacs_core::simulate::History;
use dfacs_core::state::{ASSEMBLIES, State, nominal, quaternion, vector};
use dfacs_scenario::AXES;
use nalgebra::{Vector3, Vector4};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::drawing::{
    Drawable, Framing, PALETTE, PlotError, inside, legend_strip, plot_error, prefix, tick_label,
    write_png_and_svg, y_range,
};

/// Most points drawn per curve; longer histories keep each bucket's extremes.
const MAX_POINTS: usize = 4000;

/// Curves with more points than this are drawn one pixel wide.
const DENSE: usize = 500;

/// A panel's SI unit, shown with the prefix that suits its data (`m` as
/// `um` or `km`).
fn si(unit: &str) -> String {
    unit.to_owned()
}

struct Series {
    label: String,
    values: Vec<f64>,
}

struct Panel {
    /// What the panel shows, its caption.
    title: String,
    /// The quantity on the y axis, e.g. `r_M1`.
    symbol: String,
    /// Its SI unit, prefixed to suit the data when drawn.
    unit: String,
    series: Vec<Series>,
}

struct Figure {
    stem: String,
    title: String,
    /// A line under the panels, where the figure needs one to be read right.
    note: Option<&'static str>,
    /// Rows and columns of panels.
    grid: (usize, usize),
    panels: Vec<Panel>,
}

/// One series per component of a per-row vector.
fn components(labels: &[&str; 3], rows: &[Vector3<f64>]) -> Vec<Series> {
    labels
        .iter()
        .enumerate()
        .map(|(k, l)| Series {
            label: (*l).to_owned(),
            values: rows.iter().map(|v| v[k]).collect(),
        })
        .collect()
}

fn panel(title: &str, symbol: &str, unit: String, series: Vec<Series>) -> Panel {
    Panel {
        title: title.to_owned(),
        symbol: symbol.to_owned(),
        unit,
        series,
    }
}

fn figure(stem: &str, title: &str, grid: (usize, usize), panels: Vec<Panel>) -> Figure {
    Figure {
        stem: stem.to_owned(),
        title: title.to_owned(),
        note: None,
        grid,
        panels,
    }
}

/// The block a measurement belongs to and its label in the block's
/// panel: `r_M1_2` is `r_M1`'s y, `zeta1` the `zeta` block's `zeta1`.
fn measured_block(name: &str) -> (&str, String) {
    let component = name.rsplit_once('_').and_then(|(block, k)| {
        let axis = AXES.get(k.parse::<usize>().ok()?.checked_sub(1)?)?;
        Some((block, (*axis).to_owned()))
    });
    component.unwrap_or_else(|| {
        (
            name.trim_end_matches(|c: char| c.is_ascii_digit()),
            name.to_owned(),
        )
    })
}

/// A flown controller's measurements `y`, one panel per measured block
/// (consecutive entries of one block and unit), as the controller took
/// them at its latest sample before each row.
fn measurements(history: &History, layout: &TelemetryLayout) -> Option<Figure> {
    let width = history.telemetry_width;
    if width == 0 || layout.width() != width || history.telemetry.len() != width * history.t.len() {
        return None;
    }
    let mut panels: Vec<Panel> = Vec::new();
    for (k, signal) in layout.measurements.iter().enumerate() {
        let (block, label) = measured_block(&signal.name);
        // The caption names the columns as history.csv does (`y_r_M1_1`).
        let symbol = block.to_owned();
        let series = Series {
            label,
            values: history
                .telemetry
                .chunks_exact(width)
                .map(|row| row[k])
                .collect(),
        };
        match panels.last_mut() {
            Some(p) if p.symbol == symbol && p.unit == signal.unit => {
                p.series.push(series);
            }
            _ => panels.push(panel(
                &format!("{block} as measured (y.{block})"),
                &symbol,
                si(&signal.unit),
                vec![series],
            )),
        }
    }
    Some(figure(
        "measurements",
        "Measurements y as the controller took them (sensor noise included)",
        (panels.len().div_ceil(2), 2),
        panels,
    ))
}

/// The figures of a run.
fn figures(
    history: &History,
    params: &Params<f64>,
    telemetry: Option<&TelemetryLayout>,
) -> Vec<Figure> {
    let nominal = nominal(params);
    let states: Vec<State<f64>> = history.x.iter().map(State::from_flat).collect();
    let pick = |f: &dyn Fn(&State<f64>) -> Vector3<f64>| states.iter().map(f).collect::<Vec<_>>();

    let offset = pick(&|x| vector(x.r_s) - vector(nominal.r_s));
    let mut offset_series = components(&AXES, &offset);
    offset_series.push(Series {
        label: "|r|".to_owned(),
        values: offset.iter().map(Vector3::norm).collect(),
    });
    let orbit = Figure {
        note: Some(
            "The DFACS does not control the orbit: this drift is the spacecraft's free orbit \
             departing from the formation's nominal point, not a control error.",
        ),
        ..figure(
            "orbit",
            "Spacecraft offset from its nominal position in the formation frame (FRF)",
            (2, 1),
            vec![
                panel(
                    "position from nominal (FRF)",
                    "r_s - r_s,nominal",
                    si("m"),
                    offset_series,
                ),
                panel(
                    "velocity from nominal (FRF)",
                    "v_s - v_s,nominal",
                    si("m/s"),
                    components(&AXES, &pick(&|x| vector(x.v_s) - vector(nominal.v_s))),
                ),
            ],
        )
    };

    let q_nominal = quaternion(nominal.q_s);
    let spacecraft = figure(
        "spacecraft",
        "Spacecraft relative to the formation frame (FRF)",
        (2, 2),
        vec![
            panel(
                "position from nominal (FRF)",
                "r_s - r_s,nominal",
                si("m"),
                components(&AXES, &offset),
            ),
            panel(
                "velocity (FRF)",
                "v_s",
                si("m/s"),
                components(&AXES, &pick(&|x| vector(x.v_s))),
            ),
            panel(
                "attitude error from nominal (SRF)",
                "dtheta_s",
                si("rad"),
                components(
                    &AXES,
                    &pick(&|x| attitude_error(&q_nominal, &quaternion(x.q_s))),
                ),
            ),
            panel(
                "rate relative to FRF (SRF)",
                "w_s",
                si("rad/s"),
                components(&AXES, &pick(&|x| vector(x.w_s))),
            ),
        ],
    );

    let identity = Vector4::new(1.0, 0.0, 0.0, 0.0);
    let test_mass = |i: usize| {
        let name = |s: &str| format!("{s}{}", i + 1);
        figure(
            &format!("tm{}", i + 1),
            &format!(
                "Test mass {} relative to its housing (ORF_{})",
                i + 1,
                i + 1
            ),
            (2, 2),
            vec![
                panel(
                    "position (ORF)",
                    &name("r_M"),
                    si("m"),
                    components(&AXES, &pick(&|x| vector(x.tm[i].r_m))),
                ),
                panel(
                    "velocity (ORF)",
                    &name("v_M"),
                    si("m/s"),
                    components(&AXES, &pick(&|x| vector(x.tm[i].v_m))),
                ),
                panel(
                    "attitude, small angles (ORF)",
                    &name("theta_M"),
                    si("rad"),
                    components(
                        &AXES,
                        &pick(&|x| attitude_error(&identity, &quaternion(x.tm[i].q_m))),
                    ),
                ),
                panel(
                    "rate relative to ORF (MRF)",
                    &name("w_M"),
                    si("rad/s"),
                    components(&AXES, &pick(&|x| vector(x.tm[i].w_m))),
                ),
            ],
        )
    };

    let joints = |value: fn(&dfacs_core::state::Joint<f64>) -> f64| {
        (0..ASSEMBLIES)
            .map(|i| Series {
                label: format!("OA{}", i + 1),
                values: states.iter().map(|x| value(&x.oa[i])).collect(),
            })
            .collect()
    };
    let assemblies = figure(
        "oa",
        "Optical assemblies: angle from nominal and rate",
        (2, 1),
        vec![
            panel("angle from nominal", "zeta", si("rad"), joints(|j| j.zeta)),
            panel("rate", "dzeta", si("rad/s"), joints(|j| j.dzeta)),
        ],
    );
    let mut out = vec![orbit, spacecraft];
    out.extend((0..ASSEMBLIES).map(test_mass));
    out.push(assemblies);
    // u as applied, one panel per block, where the run recorded it.
    if history.u.len() == history.t.len() {
        let panels = blocks::U
            .iter()
            .map(|b| {
                let series = blocks::range(b)
                    .enumerate()
                    .map(|(k, i)| Series {
                        label: if b.len == 1 {
                            b.name.to_owned()
                        } else {
                            AXES.get(k).copied().unwrap_or("?").to_owned()
                        },
                        values: history.u.iter().map(|u| u[i]).collect(),
                    })
                    .collect();
                panel(b.name, b.name, si(b.unit), series)
            })
            .collect::<Vec<_>>();
        out.push(figure(
            "inputs",
            "Control input u as applied (held command, saturation, actuator noise)",
            (panels.len().div_ceil(2), 2),
            panels,
        ));
    }
    out.extend(telemetry.and_then(|layout| measurements(history, layout)));
    out
}

/// The time axis: seconds, minutes, hours or days, by span.
fn time_unit(span: f64) -> (&'static str, f64) {
    match span {
        s if s <= 1200.0 => ("s", 1.0),
        s if s <= 36_000.0 => ("min", 60.0),
        s if s <= 864_000.0 => ("h", 3600.0),
        _ => ("d", 86_400.0),
    }
}

/// Indices to draw: all of them, or each bucket's first, lowest and highest
/// value so that peaks survive.
fn decimate(values: &[f64]) -> Vec<usize> {
    if values.len() <= MAX_POINTS {
        return (0..values.len()).collect();
    }
    let bucket = values.len().div_ceil(MAX_POINTS / 3);
    let mut keep = Vec::new();
    for start in (0..values.len()).step_by(bucket) {
        let end = (start + bucket).min(values.len());
        let slice = &values[start..end];
        let arg = |better: fn(f64, f64) -> bool| {
            (0..slice.len()).fold(0, |best, i| {
                if better(slice[i], slice[best]) {
                    i
                } else {
                    best
                }
            })
        };
        let mut idx = [start, start + arg(|a, b| a < b), start + arg(|a, b| a > b)];
        idx.sort_unstable();
        keep.extend(idx);
    }
    keep.dedup();
    keep.push(values.len() - 1);
    keep.dedup();
    keep
}

const COLOURS: [RGBColor; 4] = [PALETTE[0], PALETTE[3], PALETTE[2], PALETTE[4]];

/// The lowest and highest of `values`, NaN left out.
fn bounds<'a>(values: impl IntoIterator<Item = &'a f64>) -> (f64, f64) {
    values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        })
}

/// The index from which `values` have settled: past the last sample of
/// the first half lying further outside the second half's range than that
/// range is wide. Noise, an oscillation or a drift (even one starting
/// from rest) stays within that band; a transient decaying into them does
/// not, and is left out of the y autoscale, so that the steady state
/// spans at least a third of the axis.
fn settled(values: &[f64]) -> usize {
    let half = values.len() / 2;
    let (lo, hi) = bounds(&values[half..]);
    let width = hi - lo;
    values[..half]
        .iter()
        .rposition(|v| *v < lo - width || *v > hi + width)
        .map_or(0, |i| i + 1)
}

/// What a figure's panels draw: the rows in the time window and where
/// the y autoscale starts, if given.
struct View<'a> {
    t: &'a [f64],
    rows: Range<usize>,
    /// The window [s].
    window: (f64, f64),
    settle: Option<f64>,
}

fn draw_panel<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &'a Panel,
    view: &View,
    (t_unit, t_per): (&str, f64),
) -> Result<(), PlotError> {
    let rows = view.rows.clone();
    // Every series has a value per row; one that had not would draw empty.
    let window = |s: &'a Series| s.values.get(rows.clone()).unwrap_or(&[]);
    let start = match view.settle {
        Some(s) => view.t[rows.clone()].partition_point(|t| *t < s),
        None => panel
            .series
            .iter()
            .map(|s| settled(window(s)))
            .max()
            .unwrap_or(0),
    };
    // A window that ends before the settling time is scaled whole.
    let start = if start < rows.len() { start } else { 0 };
    let steady = || {
        panel
            .series
            .iter()
            .flat_map(|s| window(s).get(start..).unwrap_or(&[]))
    };
    let magnitude = steady().fold(0.0f64, |m, v| m.max(v.abs()));
    let (exponent, p) = prefix(magnitude);
    let (unit, per) = (format!("{p}{}", panel.unit), 10f64.powi(exponent));
    let (lo, hi) = bounds(steady());
    let (lo, hi) = y_range((lo / per, hi / per));
    let (t0, t1) = (view.window.0 / t_per, view.window.1 / t_per);
    let entries: Vec<(String, ShapeStyle)> = panel
        .series
        .iter()
        .zip(COLOURS.iter().cycle())
        .map(|(s, c)| (s.label.clone(), c.stroke_width(2)))
        .collect();
    let body = area
        .titled(&panel.title, ("sans-serif", 22))
        .map_err(plot_error)?;
    let body = legend_strip(&body, &entries)?;
    let mut chart = ChartBuilder::on(&body)
        .margin(10)
        .margin_top(4)
        .margin_right(30)
        .x_label_area_size(50)
        .y_label_area_size(110)
        .build_cartesian_2d(t0..t1, lo..hi)
        .map_err(plot_error)?;
    let x_label = |v: &f64| tick_label(*v, t1 - t0);
    let y_label = |v: &f64| tick_label(*v, hi - lo);
    chart
        .configure_mesh()
        .x_desc(format!("t [{t_unit}]"))
        .y_desc(format!("{} [{unit}]", panel.symbol))
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(plot_error)?;
    // Shaded: the transient left out of the y scale, up to its last
    // sample off scale.
    let off_scale = panel
        .series
        .iter()
        .filter_map(|s| {
            window(s)
                .get(..start)?
                .iter()
                .rposition(|v| !(lo..=hi).contains(&(v / per)))
        })
        .max();
    if let Some(last) = off_scale {
        let settle = view.t[rows.start + last + 1] / t_per;
        chart
            .draw_series([Rectangle::new(
                [(t0, lo), (settle, hi)],
                RGBColor(120, 120, 120).mix(0.12).filled(),
            )])
            .map_err(plot_error)?;
    }
    for (series, (_, style)) in panel.series.iter().zip(&entries) {
        let values = window(series);
        let points: Vec<(f64, f64)> = decimate(values)
            .into_iter()
            .map(|i| (view.t[rows.start + i] / t_per, values[i] / per))
            .collect();
        // Wide strokes join a dense zigzag (noise) with miters that
        // reach far outside the plotting area.
        let style = if points.len() > DENSE {
            style.stroke_width(1)
        } else {
            *style
        };
        for run in inside(&points, (lo, hi)) {
            chart
                .draw_series(LineSeries::new(run, style))
                .map_err(plot_error)?;
        }
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    figure: &Figure,
    view: &View,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(plot_error)?;
    let mut root = root
        .titled(&figure.title, ("sans-serif", 30))
        .map_err(plot_error)?;
    if let Some(note) = figure.note {
        let (_, height) = root.dim_in_pixel();
        let (body, foot) = root.split_vertically(height.saturating_sub(40));
        foot.draw(&Text::new(
            note,
            (30, 14),
            ("sans-serif", 18).into_font().color(&RGBColor(80, 80, 80)),
        ))
        .map_err(plot_error)?;
        root = body;
    }
    let time = time_unit(view.window.1 - view.window.0);
    for (area, panel) in root.split_evenly(figure.grid).iter().zip(&figure.panels) {
        draw_panel(area, panel, view, time)?;
    }
    root.present().map_err(plot_error)
}

/// A state figure over the run's times.
struct TimeFigure<'a> {
    figure: &'a Figure,
    view: &'a View<'a>,
}

impl Drawable for TimeFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        draw_figure(root, self.figure, self.view)
    }
}

/// Renders the figures of `history` named in `stems` into `dir` as
/// `STEM.png` and `STEM.svg`, framed as `framing` says, with a flown
/// controller's measurements where `telemetry` says what its telemetry
/// holds; returns the files written.
pub fn render(
    dir: &Path,
    history: &History,
    params: &Params<f64>,
    telemetry: Option<&TelemetryLayout>,
    stems: &[String],
    framing: &Framing,
) -> Result<Vec<PathBuf>, PlotError> {
    let t = &history.t;
    let window = framing
        .window
        .map_or((0.0, t.last().copied().unwrap_or(0.0)), |[t0, t1]| (t0, t1));
    let view = View {
        t,
        rows: t.partition_point(|t| *t < window.0)..t.partition_point(|t| *t <= window.1),
        window: (window.0, window.1.max(window.0 + f64::MIN_POSITIVE)),
        settle: framing.settle,
    };
    let mut written = Vec::new();
    for figure in figures(history, params, telemetry) {
        if !stems.contains(&figure.stem) {
            continue;
        }
        let default = if figure.grid.0 > 2 {
            (1400, 1400)
        } else {
            (1400, 1000)
        };
        let drawable = TimeFigure {
            figure: &figure,
            view: &view,
        };
        written.extend(write_png_and_svg(
            dir,
            &figure.stem,
            framing.size(default),
            &drawable,
        )?);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_decaying_transient_is_left_out_and_a_drift_or_oscillation_kept() {
        // A transient of 100 decaying with a 50-sample time constant into
        // noise of amplitude 1: scaled from where it has fallen to a few.
        let transient: Vec<f64> = (0..2000)
            .map(|i| 100.0 * (-f64::from(i) / 50.0).exp() + (-1f64).powi(i))
            .collect();
        let from = settled(&transient);
        assert!((150..300).contains(&from), "{from}");
        // A drift from rest, a quadratic one and an oscillation: all kept
        // (a ramp's first sample lies one step beyond the band's edge).
        let ramp: Vec<f64> = (0..2000).map(f64::from).collect();
        let square: Vec<f64> = (0..2000).map(|i| f64::from(i).powi(2)).collect();
        let wave: Vec<f64> = (0..2000).map(|i| (f64::from(i) / 30.0).sin()).collect();
        for values in [&ramp, &square, &wave] {
            assert!(settled(values) <= 1, "{}", settled(values));
        }
        assert_eq!(settled(&[]), 0);
    }

    #[test]
    fn measurements_are_grouped_by_block() {
        assert_eq!(measured_block("r_M1_2"), ("r_M1", "y".to_owned()));
        assert_eq!(measured_block("dth_s_3"), ("dth_s", "z".to_owned()));
        assert_eq!(measured_block("zeta2"), ("zeta", "zeta2".to_owned()));
    }

    #[test]
    fn points_off_scale_split_a_line() {
        let points = [(0.0, 5.0), (1.0, 0.5), (2.0, 0.7), (3.0, 9.0), (4.0, 0.1)];
        assert_eq!(
            inside(&points, (0.0, 1.0)),
            [vec![(1.0, 0.5), (2.0, 0.7)], vec![(4.0, 0.1)]]
        );
    }
}
