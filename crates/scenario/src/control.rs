//! `[control]`: a linear feedback on the state, sampled and held or
//! continuous.

use core::ops::Range;

use dfacs_core::blocks::{self, Kind};
use dfacs_core::inputs::{Feature, FeedbackTerm, LinearFeedback};
use dfacs_core::state::{NU, NX};
use serde::{Deserialize, Serialize};

use crate::error::{FieldError, finite, positive};
use crate::initial::{Offset, rotation_name, state_entry};
use crate::named::{InputBlocks, NamedBlocks};

/// `[control]`: `u = u0 + sum of feedback terms`, sampled every
/// `sample_period` and held (zero-order hold), or evaluated continuously
/// without one.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    #[serde(skip_serializing_if = "Option::is_none")]
    /// Period [s] of the zero-order hold; continuous without it.
    pub sample_period: Option<f64>,
    /// Constant part, by block of u (`F_T`, `M_T`, `F_E1`, ..., `tau_2`).
    #[serde(default, skip_serializing_if = "NamedBlocks::is_empty")]
    pub u0: NamedBlocks<InputBlocks>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    /// The feedback terms, added up.
    pub feedback: Vec<FeedbackSpec>,
}

/// `[[control.feedback]]`: `u[input] += gain * (state - nominal)`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FeedbackSpec {
    /// A block of u.
    pub input: String,
    /// A non-quaternion block of x, or an attitude error `dtheta_s`,
    /// `dtheta_M1`, `dtheta_M2` (small angles from the nominal attitude).
    pub state: String,
    /// Full gain, one row per entry of `input`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gain: Option<Vec<Vec<f64>>>,
    /// Diagonal gain, when `input` and `state` have the same size.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diagonal: Option<Vec<f64>>,
}

/// A state feature by name: a non-quaternion block of x, or the small-angle
/// attitude error of a quaternion block (`dtheta_s`, also spelt `dth_s`).
fn state_feature(name: &str) -> Option<Feature> {
    match state_entry(name, false)? {
        Offset::Add(block) => Some(Feature::Offset(blocks::range(block))),
        Offset::Rotation(block) => Some(Feature::Attitude { at: block.start }),
        Offset::Quaternion(_) => None,
    }
}

/// Names a [`FeedbackSpec::state`] may take, for messages.
fn state_feature_names() -> String {
    let names: Vec<String> = blocks::X
        .iter()
        .map(|b| match (b.kind, b.angles) {
            (Kind::Quaternion, Some(angles)) => rotation_name(angles),
            _ => b.name.to_owned(),
        })
        .collect();
    names.join(", ")
}

impl FeedbackSpec {
    fn build(&self, field: &str) -> Result<FeedbackTerm, FieldError> {
        let f = |name: &str| format!("{field}.{name}");
        let input: Range<usize> = blocks::named(&blocks::U, &self.input)
            .map(blocks::range)
            .map_err(|e| {
                (
                    f("input"),
                    format!(
                        "unknown input block `{}`, expected one of {}",
                        e.name,
                        e.expected.join(", ")
                    ),
                )
            })?;
        let feature = state_feature(&self.state).ok_or_else(|| {
            (
                f("state"),
                format!(
                    "unknown state `{}`, expected one of {}",
                    self.state,
                    state_feature_names()
                ),
            )
        })?;
        let (rows, cols) = (input.len(), feature.len());
        let shape = format!("{} from {}", self.input, self.state);
        let gain = match (&self.gain, &self.diagonal) {
            (Some(g), None) => {
                if g.len() != rows || g.iter().any(|r| r.len() != cols) {
                    return Err((
                        f("gain"),
                        format!("must be {rows} x {cols} ({shape}), as rows"),
                    ));
                }
                g.concat()
            }
            (None, Some(d)) => {
                if rows != cols || d.len() != rows {
                    return Err((
                        f("diagonal"),
                        format!(
                            "needs input and state of one size and {rows} entries ({shape}, {rows} x {cols})"
                        ),
                    ));
                }
                let mut g = vec![0.0; rows * cols];
                for (i, v) in d.iter().enumerate() {
                    g[i * cols + i] = *v;
                }
                g
            }
            _ => {
                return Err((
                    field.to_owned(),
                    "give exactly one of gain and diagonal".into(),
                ));
            }
        };
        finite(
            &f(if self.gain.is_some() {
                "gain"
            } else {
                "diagonal"
            }),
            &gain,
        )?;
        Ok(FeedbackTerm {
            input,
            feature,
            gain,
        })
    }
}

impl ControlSpec {
    pub(crate) fn build(
        &self,
        x_ref: &[f64; NX],
    ) -> Result<(LinearFeedback, Option<f64>), FieldError> {
        if let Some(t) = self.sample_period {
            positive(t).map_err(|m| ("control.sample_period".to_owned(), m))?;
        }
        let u0: [f64; NU] = self.u0.flat();
        finite("control.u0", &u0)?;
        let terms = self
            .feedback
            .iter()
            .enumerate()
            .map(|(i, t)| t.build(&format!("control.feedback[{i}]")))
            .collect::<Result<_, _>>()?;
        let law = LinearFeedback {
            u0,
            x_ref: *x_ref,
            terms,
        };
        Ok((law, self.sample_period))
    }
}
