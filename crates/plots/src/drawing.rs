//! What every figure shares: the shipped font, the error, SI prefixes and
//! tick labels, the palette, y ranges, legends above the data, and the
//! writing of a figure as PNG and SVG.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use dfacs_files::{partial_path, write_atomic};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::glyphs;

/// The font every label uses, shipped with the program (the bitmap
/// backend has no system fonts to fall back on).
const FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Why a figure could not be made.
#[derive(Debug)]
pub struct PlotError(pub String);

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "plot: {}", self.0)
    }
}

impl std::error::Error for PlotError {}

pub(crate) fn plot_error(e: impl std::fmt::Display) -> PlotError {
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

/// The SI prefix (as a power of 1000) that puts `magnitude` in [1, 1000).
pub(crate) fn prefix(magnitude: f64) -> (i32, &'static str) {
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

/// A log10 axis value `v` labelled as the power it stands for, `1e-3`.
pub(crate) fn exponent_label(v: f64) -> String {
    format!("1e{}", v.round())
}

/// Ten colours told apart in print and by most colour-blind readers
/// (Tableau 10).
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Tick labels with as many decimals as ticks a tenth of `range` apart
/// need, and no negative zero.
pub(crate) fn tick_label(value: f64, range: f64) -> String {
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

/// The y range of `(lo, hi)` padded 5%; a constant gets a band around it.
pub(crate) fn y_range((lo, hi): (f64, f64)) -> (f64, f64) {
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

/// The runs of consecutive `points` inside `y` (x is inside by the
/// caller's choice of rows): plotters pins points outside the plotting
/// area to its edge, which would draw an off-scale transient as a line
/// along the frame.
pub(crate) fn inside(points: &[(f64, f64)], y: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    points
        .split(|p| !(y.0..=y.1).contains(&p.1))
        .filter(|run| !run.is_empty())
        .map(<[_]>::to_vec)
        .collect()
}

/// Draws `entries` (a label and its line's style each) in rows across the
/// top of `area`, beside the data rather than on it; returns the area
/// below them.
pub(crate) fn legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, ShapeStyle)],
) -> Result<DrawingArea<DB, Shift>, PlotError> {
    const ROW: i32 = 24;
    const SWATCH: i32 = 26;
    let font = ("sans-serif", 16)
        .into_text_style(area)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let (width, _) = area.dim_in_pixel();
    let width = i32::try_from(width).unwrap_or(i32::MAX);
    // Each entry's width: swatch, gap, label, space before the next.
    let sizes = entries
        .iter()
        .map(|(label, _)| {
            let (w, _) = area.estimate_text_size(label, &font).map_err(plot_error)?;
            Ok(SWATCH + 6 + i32::try_from(w).unwrap_or(0) + 22)
        })
        .collect::<Result<Vec<i32>, PlotError>>()?;
    let mut rows: Vec<Vec<usize>> = vec![Vec::new()];
    let mut used = 0;
    for (k, w) in sizes.iter().enumerate() {
        if used + w > width - 20 && rows.last().is_some_and(|r| !r.is_empty()) {
            rows.push(Vec::new());
            used = 0;
        }
        used += w;
        if let Some(row) = rows.last_mut() {
            row.push(k);
        }
    }
    for (r, row) in (0i32..).zip(&rows) {
        let y = ROW * r + ROW / 2;
        let total: i32 = row.iter().map(|&k| sizes[k]).sum();
        let mut x = (width - total) / 2;
        for &k in row {
            let (label, style) = &entries[k];
            area.draw(&PathElement::new(vec![(x, y), (x + SWATCH, y)], *style))
                .map_err(plot_error)?;
            area.draw(&Text::new(label.clone(), (x + SWATCH + 6, y), font.clone()))
                .map_err(plot_error)?;
            x += sizes[k];
        }
    }
    let height = i32::try_from(rows.len()).unwrap_or(1) * ROW + 4;
    Ok(area.split_vertically(height).1)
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
    let png = dir.join(format!("{stem}.png"));
    // Hidden and unique to the process, as `write_atomic`'s partial files;
    // the bitmap backend picks its encoder from the extension, so it ends
    // in `.png` (`.STEM.png.PID.partial.png`).
    let mut partial = partial_path(&png).into_os_string();
    partial.push(".png");
    let partial = PathBuf::from(partial);
    let drawn = figure
        .draw(glyphs::Glyphs(BitMapBackend::new(&partial, pixels)).into_drawing_area())
        .and_then(|()| std::fs::rename(&partial, &png).map_err(plot_error));
    if drawn.is_err() {
        // A full disk leaves no partial file behind.
        let _ = std::fs::remove_file(&partial);
    }
    drawn?;
    let svg = dir.join(format!("{stem}.svg"));
    let mut text = String::new();
    figure.draw(SVGBackend::with_string(&mut text, pixels).into_drawing_area())?;
    write_atomic(&svg, |w| std::io::Write::write_all(w, text.as_bytes())).map_err(plot_error)?;
    Ok([png, svg])
}

/// How a run's figures are framed: the time window drawn, one size for
/// every figure, and the time before which samples are left out of the y
/// autoscale (found from each panel's data where not given).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Framing {
    /// `[t0, t1]` [s] drawn; the whole history when absent.
    pub window: Option<[f64; 2]>,
    /// Every figure's width [px]; each figure's own when absent.
    pub width: Option<u32>,
    /// Every figure's height [px]; each figure's own when absent.
    pub height: Option<u32>,
    /// Time [s] before which samples are left out of the y autoscale.
    pub settle: Option<f64>,
}

impl Framing {
    /// Pixel size of a figure: the framing's, else `default`.
    pub(crate) fn size(&self, default: (u32, u32)) -> (u32, u32) {
        (
            self.width.unwrap_or(default.0),
            self.height.unwrap_or(default.1),
        )
    }
}
