//! Legends drawn beside the data, in a strip of their own, so that no
//! entry hides a curve.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{PlotError, plot_error};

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

/// One legend entry: its label and how its curve is drawn.
pub(crate) struct Entry {
    pub label: String,
    pub style: ShapeStyle,
    /// A filled swatch (an area) rather than a line.
    pub filled: bool,
}

/// Draws `entries` top-down in `area`, a sample of each curve beside its
/// label.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    entries: &[Entry],
) -> Result<(), PlotError> {
    let font = ("sans-serif", 17).into_font();
    area.draw(&Text::new(
        title.to_owned(),
        (10, 14),
        font.clone().style(FontStyle::Bold),
    ))
    .map_err(plot_error)?;
    for (k, entry) in entries.iter().enumerate() {
        #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap)]
        let y = 48 + 26 * k as i32;
        if entry.filled {
            area.draw(&Rectangle::new(
                [(10, y - 8), (36, y + 8)],
                entry.style.filled(),
            ))
            .map_err(plot_error)?;
        } else {
            area.draw(&PathElement::new(vec![(10, y), (36, y)], entry.style))
                .map_err(plot_error)?;
        }
        area.draw(&Text::new(entry.label.clone(), (44, y - 9), font.clone()))
            .map_err(plot_error)?;
    }
    Ok(())
}
