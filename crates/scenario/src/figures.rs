//! `[plots]`: which figures a run draws, over which window, at what size.

use dfacs_core::error::Num;
use dfacs_core::state::ASSEMBLIES;
use serde::{Deserialize, Serialize};

use crate::error::{FieldError, finite};

/// Narrowest and widest figure [px].
pub const FIGURE_PIXELS: core::ops::RangeInclusive<u32> = 320..=8000;

/// `[plots]`: which figures a run draws, over which time window, at what
/// size, and how much of the start the y autoscale leaves out.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    /// The figures' stems ([`figure_names`]); all when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub figures: Option<Vec<String>>,
    /// `[t0, t1]` [s] drawn, within the span; the whole span when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<[f64; 2]>,
    /// Every figure's size [px]; each figure's own when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Every figure's height [px]; each figure's own when absent.
    pub height: Option<u32>,
    /// Time [s] before which samples are left out of the y autoscale;
    /// found from each panel's data when absent (by `dfacs-plots`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle: Option<f64>,
}

/// Every figure a run can draw, by stem: the state curves, u as applied,
/// a flown controller's measurements and a judged run's ASD, noise budget
/// and loop shapes.
pub fn figure_names() -> Vec<String> {
    let mut names = vec!["orbit".to_owned(), "spacecraft".to_owned()];
    names.extend((1..=ASSEMBLIES).map(|i| format!("tm{i}")));
    names.extend(["oa", "inputs", "measurements", "asd", "budget", "loops"].map(str::to_owned));
    names
}

/// The figures of a closed loop's frequency-domain files, not of the
/// history.
const FREQUENCY_DOMAIN: [&str; 3] = ["asd", "budget", "loops"];

impl PlotSpec {
    /// Whether the scenario asks for the figure `stem`.
    pub fn wants(&self, stem: &str) -> bool {
        self.figures
            .as_ref()
            .is_none_or(|names| names.iter().any(|n| n == stem))
    }

    /// The stems of the time-history figures a run draws, in order (`inputs`
    /// where the run recorded u, as `dfacs simulate` does; `measurements`
    /// where a controller flew).
    pub fn figure_stems(&self, flown: bool) -> Vec<String> {
        figure_names()
            .into_iter()
            .filter(|s| {
                !FREQUENCY_DOMAIN.contains(&s.as_str())
                    && (flown || s != "measurements")
                    && self.wants(s)
            })
            .collect()
    }

    pub(crate) fn check(&self, span: f64) -> Result<(), FieldError> {
        let bad = |field: &str, message: String| Err((format!("plots.{field}"), message));
        let known = figure_names();
        for (i, name) in self.figures.iter().flatten().enumerate() {
            if !known.contains(name) {
                return bad(
                    &format!("figures[{i}]"),
                    format!("unknown figure {name:?}; known: {}", known.join(", ")),
                );
            }
        }
        if let Some([t0, t1]) = self.window {
            finite("plots.window", &[t0, t1])?;
            if !(0.0 <= t0 && t0 < t1 && t1 <= span) {
                return bad(
                    "window",
                    format!(
                        "must be [t0, t1] with 0 <= t0 < t1 <= the span ({} s), got [{}, {}]",
                        Num(span),
                        Num(t0),
                        Num(t1)
                    ),
                );
            }
        }
        for (field, pixels) in [("width", self.width), ("height", self.height)] {
            if let Some(p) = pixels.filter(|p| !FIGURE_PIXELS.contains(p)) {
                return bad(
                    field,
                    format!(
                        "must be {} to {} pixels, got {p}",
                        FIGURE_PIXELS.start(),
                        FIGURE_PIXELS.end()
                    ),
                );
            }
        }
        if let Some(s) = self.settle.filter(|s| !(*s >= 0.0 && *s < span)) {
            return bad(
                "settle",
                format!(
                    "must be at least 0 and below the span ({} s), got {}",
                    Num(span),
                    Num(s)
                ),
            );
        }
        Ok(())
    }
}
