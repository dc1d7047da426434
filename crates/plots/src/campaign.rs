//! The campaign's figures beside `campaign.json`, each as PNG and SVG:
//! `metrics`, every metric's empirical CDF over the finished runs against
//! its limit, and `worst-asd`, each judged axis's log-binned ASD of the
//! runs nearest failing over all the others, against the requirement.

use std::path::Path;

use dfacs_analysis::compliance::Requirement;
use dfacs_scenario::AXES;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::asd::{MARGIN, asd_axes, draw_ticks, log_points, log_ticks, requirement_curve};
use crate::drawing::{
    Drawable, PALETTE, PlotError, legend_strip, plot_error, prefix, tick_label, write_png_and_svg,
    y_range,
};

/// Positive values spanning more decades than this are drawn on a log axis.
const LOG_SPAN: f64 = 2.0;

/// A limit this far outside the data (in spans of it, or decades on a log
/// axis) is named in the title instead of squeezing the curve.
const LIMIT_REACH: f64 = 1.0;

const LIMIT: RGBColor = RGBColor(200, 0, 0);
const OTHER_RUNS: RGBColor = RGBColor(200, 200, 200);
const UNRESOLVED: RGBColor = RGBColor(225, 215, 160);

/// One metric over a campaign's runs, for its CDF panel.
#[derive(Clone, Copy, Debug)]
pub struct MetricSeries<'a> {
    /// The metric's name, as `summary.csv` heads its column.
    pub name: &'a str,
    /// Its unit (`1` for a ratio).
    pub unit: &'a str,
    /// What a run must stay below, where the metric has a limit.
    pub limit: Option<f64>,
    /// Per run (`None`: the run failed before it).
    pub values: &'a [Option<f64>],
}

/// One run's log-binned ASD on a judged axis.
#[derive(Clone, Copy, Debug)]
pub struct RunAsd<'a> {
    /// The run's index in its campaign.
    pub index: u64,
    /// Its largest ASD over the requirement among the bins judged.
    pub worst_ratio: f64,
    /// Whether no bin violates.
    pub pass: bool,
    /// The bins judged: centre [Hz].
    pub frequency: &'a [f64],
    /// The bins' ASD [m/s^2/sqrt(Hz)].
    pub asd: &'a [f64],
}

/// A judged axis over the finished runs.
#[derive(Clone, Debug)]
pub struct AxisRuns<'a> {
    /// 1-based.
    pub test_mass: usize,
    /// 0, 1, 2 for x, y, z (ORF).
    pub axis: usize,
    /// The runs, the largest worst ratio first.
    pub runs: Vec<RunAsd<'a>>,
}

/// What a campaign's figures show.
#[derive(Clone, Debug)]
pub struct CampaignFigures<'a> {
    /// The campaign's name, for the titles.
    pub name: &'a str,
    /// The runs that finished.
    pub finished: usize,
    /// The requirement's band [Hz].
    pub band: [f64; 2],
    /// The requirement's curve, where it has one to draw.
    pub requirement: Option<&'a Requirement>,
    /// Every metric, in `summary.csv`'s order.
    pub metrics: Vec<MetricSeries<'a>>,
    /// Every judged axis.
    pub axes: Vec<AxisRuns<'a>>,
    /// How many of each axis's runs are drawn in colour (the rest grey).
    pub worst: usize,
}

/// Writes `metrics` and `worst-asd` (`.png` and `.svg`) into `dir`;
/// returns the stems written, leaving out a figure with nothing to draw
/// (no finished run, no metric that varies).
pub fn write_campaign(dir: &Path, figures: &CampaignFigures<'_>) -> Result<Vec<String>, PlotError> {
    let mut stems = Vec::new();
    let metrics = MetricsFigure::new(figures);
    if !metrics.panels.is_empty() {
        write_png_and_svg(dir, "metrics", metrics.pixels(), &metrics)?;
        stems.push("metrics".to_owned());
    }
    let worst = WorstAsdFigure::new(figures);
    if !worst.panels.is_empty() {
        write_png_and_svg(dir, "worst-asd", worst.pixels(), &worst)?;
        stems.push("worst-asd".to_owned());
    }
    Ok(stems)
}

/// Rows and columns for `n` panels, at most four across.
fn grid(n: usize) -> (usize, usize) {
    let cols = match n {
        0..=3 => n.max(1),
        4 => 2,
        5..=9 => 3,
        _ => 4,
    };
    (n.div_ceil(cols).max(1), cols)
}

/// A figure's pixels: `panel` per grid cell and `header` above them.
fn pixels((rows, cols): (usize, usize), panel: (u32, u32), header: u32) -> (u32, u32) {
    let count = |n: usize| u32::try_from(n).unwrap_or(1);
    (panel.0 * count(cols), header + panel.1 * count(rows))
}

/// One metric's panel: the empirical CDF of its finite values over the
/// finished runs.
struct Cdf {
    title: String,
    x_desc: String,
    /// The values as the x axis places them (log10 on a log axis, scaled
    /// to the unit's prefix on a linear one), ascending.
    x: Vec<f64>,
    /// The limit as the axis places it, where it lies on the axis.
    limit: Option<f64>,
    range: (f64, f64),
    log: bool,
}

impl Cdf {
    /// `column`'s panel; none where no finished run's value differs from
    /// zero (a saturation never reached).
    fn new(column: &MetricSeries<'_>) -> Option<Self> {
        let mut values: Vec<f64> = column
            .values
            .iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        if values.iter().all(|v| *v == 0.0) {
            return None;
        }
        values.sort_by(f64::total_cmp);
        let (lo, hi) = (*values.first()?, *values.last()?);
        let log = lo > 0.0 && (hi / lo).log10() > LOG_SPAN;
        // A linear axis in the prefix that suits the data (um, or 1e-3 of
        // a share) keeps its tick labels short; a log one is labelled in
        // powers of ten.
        let (exponent, p) = if log {
            (0, "")
        } else {
            prefix(lo.abs().max(hi.abs()))
        };
        let x_desc = match (column.unit, exponent) {
            ("1", 0) => column.name.to_owned(),
            ("1", e) => format!("{} [1e{e}]", column.name),
            (unit, _) => format!("{} [{p}{unit}]", column.name),
        };
        let per = 10f64.powi(exponent);
        let place = |v: f64| if log { v.log10() } else { v / per };
        let x: Vec<f64> = values.iter().map(|v| place(*v)).collect();
        let data = (place(lo), place(hi));
        let limit = column
            .limit
            .filter(|l| !log || *l > 0.0)
            .map(place)
            .filter(|l| reaches(data, *l, log));
        let range = if log {
            let pad = 0.05 * (data.1 - data.0);
            let (a, b) = limit.map_or(data, |l| (data.0.min(l), data.1.max(l)));
            (a - pad, b + pad)
        } else {
            y_range(limit.map_or(data, |l| (data.0.min(l), data.1.max(l))))
        };
        Some(Self {
            title: title(column),
            x_desc,
            x,
            limit,
            range,
            log,
        })
    }

    /// The CDF as steps across the x range: each run lifts it by 1/n at
    /// its value.
    #[allow(clippy::cast_precision_loss)]
    fn steps(&self) -> Vec<(f64, f64)> {
        let n = self.x.len() as f64;
        let mut points = Vec::with_capacity(2 * self.x.len() + 2);
        points.push((self.range.0, 0.0));
        for (i, x) in self.x.iter().enumerate() {
            points.push((*x, i as f64 / n));
            points.push((*x, (i + 1) as f64 / n));
        }
        points.push((self.range.1, 1.0));
        points
    }

    /// The share of runs at or below `x`.
    #[allow(clippy::cast_precision_loss)]
    fn below(&self, x: f64) -> f64 {
        self.x.partition_point(|v| *v <= x) as f64 / self.x.len().max(1) as f64
    }
}

/// Whether `limit` lies close enough to `data` to be drawn with it.
fn reaches(data: (f64, f64), limit: f64, log: bool) -> bool {
    let reach = if log {
        LIMIT_REACH
    } else {
        LIMIT_REACH * (data.1 - data.0)
    };
    (data.0 - reach..=data.1 + reach).contains(&limit)
}

/// A panel's title: the metric and, where it has a limit, how many runs
/// exceed it (as `campaign.json` counts them, over every finished run).
fn title(column: &MetricSeries<'_>) -> String {
    let Some(limit) = column.limit else {
        return column.name.to_owned();
    };
    let values = column.values.iter().flatten();
    let above = values.clone().filter(|v| **v > limit).count();
    format!(
        "{}: {above} of {} above {limit}",
        column.name,
        values.count()
    )
}

fn draw_cdf<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, cdf: &Cdf) -> Result<(), PlotError> {
    let body = area
        .titled(&cdf.title, ("sans-serif", 19))
        .map_err(plot_error)?;
    let (x0, x1) = cdf.range;
    let mut chart = ChartBuilder::on(&body)
        .margin(10)
        .margin_top(4)
        .margin_right(30)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(x0..x1, 0.0..1.0)
        .map_err(plot_error)?;
    let x_label = |v: &f64| tick_label(*v, x1 - x0);
    let y_label = |v: &f64| tick_label(*v, 1.0);
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(cdf.x_desc.as_str())
        .y_desc("fraction of runs")
        .x_labels(6)
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235));
    // Plotters' ticks on a log10 axis would fall between the decades.
    if cdf.log {
        mesh.disable_x_mesh().x_labels(0);
    }
    mesh.draw().map_err(plot_error)?;
    if cdf.log {
        draw_ticks(&body, &mut chart, &log_ticks(cdf.range), &[])?;
    }
    if let Some(limit) = cdf.limit {
        chart
            .draw_series(DashedLineSeries::new(
                [(limit, 0.0), (limit, 1.0)],
                8,
                5,
                LIMIT.stroke_width(2),
            ))
            .map_err(plot_error)?;
        // The label where the curve is not: low where most runs lie below
        // the limit, and on the side of the line with room for it.
        let y = if cdf.below(limit) > 0.5 { 0.08 } else { 0.92 };
        let (dx, anchor) = if limit > x0 + 0.8 * (x1 - x0) {
            (-6, HPos::Right)
        } else {
            (6, HPos::Left)
        };
        let font = ("sans-serif", 15)
            .into_font()
            .color(&LIMIT)
            .pos(Pos::new(anchor, VPos::Center));
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((limit, y)) + Text::new("limit", (dx, 0), font),
            ))
            .map_err(plot_error)?;
    }
    chart
        .draw_series(LineSeries::new(cdf.steps(), PALETTE[0].stroke_width(2)))
        .map_err(plot_error)?;
    Ok(())
}

/// `metrics`: a panel per metric that varies over the runs.
struct MetricsFigure {
    title: String,
    panels: Vec<Cdf>,
}

impl MetricsFigure {
    fn new(figures: &CampaignFigures<'_>) -> Self {
        Self {
            title: format!(
                "{}: each metric over the {} finished runs (empirical CDF)",
                figures.name, figures.finished
            ),
            panels: figures.metrics.iter().filter_map(Cdf::new).collect(),
        }
    }

    fn pixels(&self) -> (u32, u32) {
        pixels(grid(self.panels.len()), (560, 400), 90)
    }
}

impl Drawable for MetricsFigure {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        root.fill(&WHITE).map_err(plot_error)?;
        let root = root
            .titled(&self.title, ("sans-serif", 28))
            .map_err(plot_error)?;
        let entries = [
            (
                "fraction of runs at or below the value".to_owned(),
                PALETTE[0].stroke_width(2),
            ),
            (
                "limit (where on scale; the title counts the runs above it)".to_owned(),
                LIMIT.stroke_width(2),
            ),
        ];
        let body = legend_strip(&root, &entries)?;
        for (area, cdf) in body
            .split_evenly(grid(self.panels.len()))
            .iter()
            .zip(&self.panels)
        {
            draw_cdf(area, cdf)?;
        }
        root.present().map_err(plot_error)
    }
}

/// `worst-asd`: a panel per judged axis.
struct WorstAsdFigure<'a> {
    title: String,
    /// The requirement's band [Hz].
    band: (f64, f64),
    requirement: Option<&'a Requirement>,
    panels: &'a [AxisRuns<'a>],
    worst: usize,
}

impl<'a> WorstAsdFigure<'a> {
    fn new(figures: &'a CampaignFigures<'a>) -> Self {
        let [low, high] = figures.band;
        let requirement = figures.requirement;
        let worst = figures.worst;
        let curve = if requirement.is_some() {
            ""
        } else {
            " (the requirement has no curve to draw)"
        };
        Self {
            title: format!(
                "{}: the {worst} runs of largest worst ASD ratio{curve}",
                figures.name
            ),
            band: (low, high),
            requirement,
            panels: &figures.axes,
            worst,
        }
    }

    fn pixels(&self) -> (u32, u32) {
        pixels(grid(self.panels.len()), (1000, 700), 50)
    }
}

impl Drawable for WorstAsdFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        root.fill(&WHITE).map_err(plot_error)?;
        let root = root
            .titled(&self.title, ("sans-serif", 24))
            .map_err(plot_error)?;
        for (area, panel) in root
            .split_evenly(grid(self.panels.len()))
            .iter()
            .zip(self.panels)
        {
            draw_axis(area, panel, self.band, self.requirement, self.worst)?;
        }
        root.present().map_err(plot_error)
    }
}

/// The bounds of the points' y, padded as `asd.png` pads them.
fn asd_range<'a>(points: impl Iterator<Item = &'a (f64, f64)>) -> (f64, f64) {
    let (lo, hi) = points.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
        (lo.min(p.1), hi.max(p.1))
    });
    if lo < hi {
        (lo - 2.0 * MARGIN, hi + MARGIN)
    } else {
        (-16.0, -12.0)
    }
}

fn draw_axis<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &AxisRuns<'_>,
    (low, high): (f64, f64),
    requirement: Option<&Requirement>,
    worst: usize,
) -> Result<(), PlotError> {
    let x = (low.log10() - MARGIN, high.log10() + MARGIN);
    let lines: Vec<Vec<(f64, f64)>> = panel
        .runs
        .iter()
        .map(|m| log_points(m.frequency.iter().copied().zip(m.asd.iter().copied()), x))
        .collect();
    let curve = requirement.map(requirement_curve).unwrap_or_default();
    let y = asd_range(lines.iter().flatten().chain(&curve));
    // Below every run's lowest bin judged (as campaign.json's
    // asd_lowest_judged_hz) the band is not resolved: too short a run.
    let lowest = panel
        .runs
        .iter()
        .filter_map(|m| m.frequency.first().copied())
        .max_by(f64::total_cmp)
        .filter(|f| *f > low);

    let passing = panel.runs.iter().filter(|m| m.pass).count();
    let mut caption = format!(
        "TM{} {}: {passing} of {} runs pass",
        panel.test_mass,
        AXES.get(panel.axis).copied().unwrap_or("?"),
        panel.runs.len()
    );
    if let Some(m) = panel.runs.first() {
        caption += &format!(
            "; worst bin {:.2}x the requirement (run {})",
            m.worst_ratio, m.index
        );
    }
    let body = area
        .titled(&caption, ("sans-serif", 22))
        .map_err(plot_error)?;
    let worst = panel.runs.len().min(worst);
    let colour = |k: usize| PALETTE[k % PALETTE.len()];
    let mut entries: Vec<(String, ShapeStyle)> = panel
        .runs
        .iter()
        .take(worst)
        .enumerate()
        .map(|(k, m)| {
            (
                format!("run {}: {:.2}x", m.index, m.worst_ratio),
                colour(k).stroke_width(2),
            )
        })
        .collect();
    if panel.runs.len() > worst {
        entries.push(("other runs".to_owned(), OTHER_RUNS.stroke_width(2)));
    }
    if requirement.is_some() {
        entries.push(("requirement (dashed)".to_owned(), BLACK.stroke_width(2)));
    }
    if let Some(f) = lowest {
        entries.push((
            format!("band below the lowest bin judged ({f:.2e} Hz)"),
            UNRESOLVED.stroke_width(12),
        ));
    }
    let body = legend_strip(&body, &entries)?;
    let mut chart = asd_axes(&body, x, y)?;
    for line in lines.iter().skip(worst) {
        chart
            .draw_series(LineSeries::new(line.iter().copied(), OTHER_RUNS))
            .map_err(plot_error)?;
    }
    chart
        .draw_series(DashedLineSeries::new(curve, 10, 6, BLACK.stroke_width(2)))
        .map_err(plot_error)?;
    // The worst run drawn last, on top.
    for (k, line) in lines.iter().enumerate().take(worst).rev() {
        let style = colour(k).stroke_width(2);
        chart
            .draw_series(LineSeries::new(line.iter().copied(), style))
            .map_err(plot_error)?;
        chart
            .draw_series(line.iter().map(|p| Circle::new(*p, 3, style.filled())))
            .map_err(plot_error)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The panel of a metric `m` over `values` and one run that failed
    /// before it.
    fn cdf(values: &[f64], limit: Option<f64>) -> Option<Cdf> {
        let values: Vec<Option<f64>> = values.iter().copied().map(Some).chain([None]).collect();
        Cdf::new(&MetricSeries {
            name: "m",
            unit: "1",
            limit,
            values: &values,
        })
    }

    #[test]
    fn a_cdf_steps_to_one_on_the_axis_its_values_need() {
        assert!(cdf(&[0.0, 0.0], Some(1.0)).is_none());
        let spread = cdf(&[3e-6, 1e-3, 2e-4], Some(1.0)).unwrap();
        assert!(spread.log);
        // Two decades past the data: named in the title, not drawn.
        assert_eq!(spread.limit, None);
        assert_eq!(spread.title, "m: 0 of 3 above 1");
        let steps = spread.steps();
        assert!(
            steps
                .windows(2)
                .all(|w| w[0].0 <= w[1].0 && w[0].1 <= w[1].1)
        );
        assert_eq!(steps.last().map(|p| p.1), Some(1.0));
        let near = cdf(&[0.8, 1.2, 1.1], Some(1.0)).unwrap();
        assert!(!near.log);
        assert_eq!(near.limit, Some(1.0));
        assert!((near.below(1.0) - 1.0 / 3.0).abs() < 1e-12);
    }
}
