//! The system-state curves of a run (the paper's section 4.1, item 7), as
//! PNG and SVG: inertial states of the virtual centre and the spacecraft,
//! the spacecraft relative to the formation frame, each test mass relative
//! to its optical assembly, and the optical assemblies' angles and rates.
//!
//! Each figure has four or two panels sharing the time axis; every axis is
//! labelled with its quantity and unit, scaled to an SI prefix that makes
//! its numbers readable (um, nrad, ...).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use dfacs_core::blocks;
use dfacs_core::inertial::track;
use dfacs_core::inputs::ASTRONOMICAL_UNIT;
use dfacs_core::params::Params;
use dfacs_core::rotation::attitude_error;
use dfacs_core::simulate::History;
use dfacs_core::state::{ASSEMBLIES, State, nominal, quaternion, vector};
use nalgebra::{Vector3, Vector4};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::output::write_atomic;

pub mod asd;
pub mod budget;
mod legend;
pub mod validation;

/// The font every label uses, shipped with the program (the bitmap
/// backend has no system fonts to fall back on).
const FONT: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");

/// Most points drawn per curve; longer histories keep each bucket's extremes.
const MAX_POINTS: usize = 4000;

/// Curves with more points than this are drawn one pixel wide.
const DENSE: usize = 500;

/// Why a figure could not be made.
#[derive(Debug)]
pub struct PlotError(pub String);

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "plot: {}", self.0)
    }
}

impl std::error::Error for PlotError {}

fn plot_error(e: impl std::fmt::Display) -> PlotError {
    PlotError(e.to_string())
}

/// Registers the shipped font once, as plotters' "sans-serif".
fn register_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
                .map_err(|_| "the shipped font does not load".to_owned())
        })
        .clone()
        .map_err(PlotError)
}

/// How a panel's values are shown.
#[derive(Clone, Copy)]
enum Unit {
    /// An SI unit, given the prefix that suits the data (`m` as `um`).
    Si(&'static str),
    /// A fixed unit: values divided by `per` (the AU).
    Fixed(&'static str, f64),
}

struct Series {
    label: String,
    values: Vec<f64>,
}

struct Panel {
    /// What the panel shows, its caption.
    title: &'static str,
    /// The quantity on the y axis, e.g. `r_M1`.
    symbol: String,
    unit: Unit,
    series: Vec<Series>,
}

struct Figure {
    stem: String,
    title: String,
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

fn panel(title: &'static str, symbol: &str, unit: Unit, series: Vec<Series>) -> Panel {
    Panel {
        title,
        symbol: symbol.to_owned(),
        unit,
        series,
    }
}

/// The figures of a run.
fn figures(history: &History, params: &Params<f64>) -> Vec<Figure> {
    let nominal = nominal(params);
    let track = track(history, params);
    let states: Vec<State<f64>> = history.x.iter().map(State::from_flat).collect();
    let quaternion_series = ["q0", "q1", "q2", "q3"]
        .iter()
        .enumerate()
        .map(|(k, l)| Series {
            label: (*l).to_owned(),
            values: track.q_si.iter().map(|q: &Vector4<f64>| q[k]).collect(),
        })
        .collect();
    let au = Unit::Fixed("AU", ASTRONOMICAL_UNIT);
    let inertial = Figure {
        stem: "inertial".into(),
        title: "Inertial states (IRF): virtual centre O and spacecraft S".into(),
        grid: (3, 2),
        panels: vec![
            panel(
                "virtual centre position",
                "r_O",
                au,
                components(&crate::AXES, &track.r_o),
            ),
            panel(
                "virtual centre velocity",
                "v_O",
                Unit::Si("m/s"),
                components(&crate::AXES, &track.v_o),
            ),
            panel(
                "spacecraft from the centre",
                "r_S - r_O",
                Unit::Si("m"),
                components(&crate::AXES, &track.r_so),
            ),
            panel(
                "spacecraft velocity from the centre's",
                "v_S - v_O",
                Unit::Si("m/s"),
                components(&crate::AXES, &track.v_so),
            ),
            panel(
                "spacecraft attitude",
                "q_SI",
                Unit::Fixed("1", 1.0),
                quaternion_series,
            ),
            panel(
                "spacecraft rate (SRF)",
                "w_SI",
                Unit::Si("rad/s"),
                components(&crate::AXES, &track.w_si),
            ),
        ],
    };

    let pick = |f: &dyn Fn(&State<f64>) -> Vector3<f64>| states.iter().map(f).collect::<Vec<_>>();
    let q_nominal = quaternion(nominal.q_s);
    let spacecraft = Figure {
        stem: "spacecraft".into(),
        title: "Spacecraft relative to the formation frame (FRF)".into(),
        grid: (2, 2),
        panels: vec![
            panel(
                "position from nominal (FRF)",
                "r_s - r_s,nominal",
                Unit::Si("m"),
                components(
                    &crate::AXES,
                    &pick(&|x| vector(x.r_s) - vector(nominal.r_s)),
                ),
            ),
            panel(
                "velocity (FRF)",
                "v_s",
                Unit::Si("m/s"),
                components(&crate::AXES, &pick(&|x| vector(x.v_s))),
            ),
            panel(
                "attitude error from nominal (SRF)",
                "dtheta_s",
                Unit::Si("rad"),
                components(
                    &crate::AXES,
                    &pick(&|x| attitude_error(&q_nominal, &quaternion(x.q_s))),
                ),
            ),
            panel(
                "rate relative to FRF (SRF)",
                "w_s",
                Unit::Si("rad/s"),
                components(&crate::AXES, &pick(&|x| vector(x.w_s))),
            ),
        ],
    };

    let identity = Vector4::new(1.0, 0.0, 0.0, 0.0);
    let test_mass = |i: usize| {
        let name = |s: &str| format!("{s}{}", i + 1);
        Figure {
            stem: format!("tm{}", i + 1),
            title: format!(
                "Test mass {} relative to its housing (ORF_{})",
                i + 1,
                i + 1
            ),
            grid: (2, 2),
            panels: vec![
                panel(
                    "position (ORF)",
                    &name("r_M"),
                    Unit::Si("m"),
                    components(&crate::AXES, &pick(&|x| vector(x.tm[i].r_m))),
                ),
                panel(
                    "velocity (ORF)",
                    &name("v_M"),
                    Unit::Si("m/s"),
                    components(&crate::AXES, &pick(&|x| vector(x.tm[i].v_m))),
                ),
                panel(
                    "attitude, small angles (ORF)",
                    &name("theta_M"),
                    Unit::Si("rad"),
                    components(
                        &crate::AXES,
                        &pick(&|x| attitude_error(&identity, &quaternion(x.tm[i].q_m))),
                    ),
                ),
                panel(
                    "rate relative to ORF (MRF)",
                    &name("w_M"),
                    Unit::Si("rad/s"),
                    components(&crate::AXES, &pick(&|x| vector(x.tm[i].w_m))),
                ),
            ],
        }
    };

    let joints = |value: fn(&dfacs_core::state::Joint<f64>) -> f64| {
        (0..ASSEMBLIES)
            .map(|i| Series {
                label: format!("OA{}", i + 1),
                values: states.iter().map(|x| value(&x.oa[i])).collect(),
            })
            .collect()
    };
    let assemblies = Figure {
        stem: "oa".into(),
        title: "Optical assemblies: angle from nominal and rate".into(),
        grid: (2, 1),
        panels: vec![
            panel(
                "angle from nominal",
                "zeta",
                Unit::Si("rad"),
                joints(|j| j.zeta),
            ),
            panel("rate", "dzeta", Unit::Si("rad/s"), joints(|j| j.dzeta)),
        ],
    };
    let mut out = vec![inertial, spacecraft];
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
                            crate::AXES.get(k).copied().unwrap_or("?").to_owned()
                        },
                        values: history.u.iter().map(|u| u[i]).collect(),
                    })
                    .collect();
                panel(b.name, b.name, Unit::Si(b.unit), series)
            })
            .collect::<Vec<_>>();
        out.push(Figure {
            stem: "inputs".into(),
            title: "Control input u as applied (held command, saturation, actuator noise)".into(),
            grid: (panels.len().div_ceil(2), 2),
            panels,
        });
    }
    out
}

/// The stems of a run's figures, in order (`inputs` where the run
/// recorded u, as `dfacs simulate` does).
pub fn figure_stems() -> Vec<String> {
    let mut stems = vec!["inertial".to_owned(), "spacecraft".to_owned()];
    stems.extend((1..=ASSEMBLIES).map(|i| format!("tm{i}")));
    stems.push("oa".to_owned());
    stems.push("inputs".to_owned());
    stems
}

/// The SI prefix (as a power of 1000) that puts `magnitude` in [1, 1000).
fn prefix(magnitude: f64) -> (i32, &'static str) {
    const PREFIXES: [(i32, &str); 10] = [
        (9, "G"),
        (6, "M"),
        (3, "k"),
        (0, ""),
        (-3, "m"),
        (-6, "µ"),
        (-9, "n"),
        (-12, "p"),
        (-15, "f"),
        (-18, "a"),
    ];
    if !(magnitude > 0.0 && magnitude.is_finite()) {
        return (0, "");
    }
    // The exponent is small: |log10| of a finite f64 is below 400.
    #[allow(clippy::cast_possible_truncation)]
    let exponent = ((magnitude.log10() / 3.0).floor() as i32 * 3).clamp(-18, 9);
    PREFIXES
        .iter()
        .find(|(e, _)| *e == exponent)
        .copied()
        .unwrap_or((0, ""))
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

const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// Tick labels with as many decimals as ticks a tenth of `range` apart
/// need, and no negative zero.
fn tick_label(value: f64, range: f64) -> String {
    // Decimals for a tick spacing of range/10; at most 6.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let decimals = (-(range / 10.0).log10()).ceil().clamp(0.0, 6.0) as usize;
    let text = format!("{:.*}", decimals, value + 0.0);
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_owned()
    } else {
        text
    }
}

/// The y range of the values, in display units, padded 5%; a constant gets
/// a band around it.
fn y_range(panel: &Panel, per: f64) -> (f64, f64) {
    let (lo, hi) = panel
        .series
        .iter()
        .flat_map(|s| s.values.iter())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v / per), hi.max(v / per))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        (-1.0, 1.0)
    } else if !(hi - lo).is_finite() {
        // A run that blew up: keep the axis itself finite.
        (lo.max(-1e300), hi.min(1e300))
    } else if hi - lo <= 1e-9 * hi.abs().max(lo.abs()) || hi == lo {
        let pad = if hi == 0.0 { 1.0 } else { 1e-3 * hi.abs() };
        (lo - pad, hi + pad)
    } else {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    t: &[f64],
    (t_unit, t_per): (&str, f64),
) -> Result<(), PlotError> {
    let (unit, per) = match panel.unit {
        Unit::Fixed(unit, per) => (unit.to_owned(), per),
        Unit::Si(unit) => {
            let magnitude = panel
                .series
                .iter()
                .flat_map(|s| s.values.iter())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let (exponent, p) = prefix(magnitude);
            (format!("{p}{unit}"), 10f64.powi(exponent))
        }
    };
    let (lo, hi) = y_range(panel, per);
    let t_end = (t.last().copied().unwrap_or(0.0) / t_per).max(f64::MIN_POSITIVE);
    let mut chart = ChartBuilder::on(area)
        .caption(panel.title, ("sans-serif", 22))
        .margin(10)
        .margin_right(30)
        .x_label_area_size(50)
        .y_label_area_size(110)
        .build_cartesian_2d(0.0..t_end, lo..hi)
        .map_err(plot_error)?;
    let x_label = |v: &f64| tick_label(*v, t_end);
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
    let lines = panel
        .series
        .iter()
        .zip(COLOURS.iter().cycle())
        .map(|(series, colour)| {
            let points: Vec<(f64, f64)> = decimate(&series.values)
                .into_iter()
                .map(|i| (t[i] / t_per, series.values[i] / per))
                .collect();
            // Wide strokes join a dense zigzag (noise) with miters that
            // reach far outside the plotting area.
            let width = if points.len() > DENSE { 1 } else { 2 };
            (points, series.label.clone(), colour.stroke_width(width))
        })
        .collect();
    lines_with_legend(&mut chart, lines, SeriesLabelPosition::UpperRight)
}

/// A chart on f64 axes.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A labelled line: its points, legend label and style.
pub(crate) type Line = (Vec<(f64, f64)>, String, ShapeStyle);

/// Draws labelled lines and their legend box.
pub(crate) fn lines_with_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    lines: Vec<Line>,
    position: SeriesLabelPosition,
) -> Result<(), PlotError> {
    for (points, label, style) in lines {
        chart
            .draw_series(LineSeries::new(points, style))
            .map_err(plot_error)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font(("sans-serif", 16))
        .draw()
        .map_err(plot_error)
}

fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    figure: &Figure,
    t: &[f64],
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(plot_error)?;
    let root = root
        .titled(&figure.title, ("sans-serif", 30))
        .map_err(plot_error)?;
    let time = time_unit(t.last().copied().unwrap_or(0.0));
    for (area, panel) in root.split_evenly(figure.grid).iter().zip(&figure.panels) {
        draw_panel(area, panel, t, time)?;
    }
    root.present().map_err(plot_error)
}

/// A figure that can draw itself on any plotters backend.
pub(crate) trait Drawable {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError>;
}

/// Writes `figure` as `dir/STEM.png` and `dir/STEM.svg`, each through a
/// partial file renamed when whole; returns the two paths.
pub(crate) fn write_png_and_svg(
    dir: &Path,
    stem: &str,
    pixels: (u32, u32),
    figure: &impl Drawable,
) -> Result<[PathBuf; 2], PlotError> {
    register_font()?;
    // The bitmap backend picks its encoder from the extension, so the
    // partial file is `STEM.partial.png`.
    let png = dir.join(format!("{stem}.png"));
    let partial = dir.join(format!("{stem}.partial.png"));
    figure.draw(BitMapBackend::new(&partial, pixels).into_drawing_area())?;
    std::fs::rename(&partial, &png).map_err(plot_error)?;
    let svg = dir.join(format!("{stem}.svg"));
    let mut text = String::new();
    figure.draw(SVGBackend::with_string(&mut text, pixels).into_drawing_area())?;
    write_atomic(&svg, |w| std::io::Write::write_all(w, text.as_bytes())).map_err(plot_error)?;
    Ok([png, svg])
}

/// A state figure over the run's times.
struct TimeFigure<'a> {
    figure: &'a Figure,
    t: &'a [f64],
}

impl Drawable for TimeFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        draw_figure(root, self.figure, self.t)
    }
}

/// Pixel size of a figure with `rows` rows of panels.
fn size(rows: usize) -> (u32, u32) {
    if rows > 2 { (1400, 1400) } else { (1400, 1000) }
}

/// Renders every figure of `history` into `dir` as `STEM.png` and
/// `STEM.svg`; returns the files written.
pub fn render(
    dir: &Path,
    history: &History,
    params: &Params<f64>,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for figure in figures(history, params) {
        let drawable = TimeFigure {
            figure: &figure,
            t: &history.t,
        };
        written.extend(write_png_and_svg(
            dir,
            &figure.stem,
            size(figure.grid.0),
            &drawable,
        )?);
    }
    Ok(written)
}
