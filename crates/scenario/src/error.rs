//! Why a scenario is refused: [`ScenarioError`], and what the checks of
//! every table share (the field error before the origin is known, the
//! rules of positive and finite values, the names of a frame's axes).

use core::fmt;

use dfacs_core::error::Num;

/// The names of a frame's three axes, by index.
pub const AXES: [&str; 3] = ["x", "y", "z"];

/// Why a scenario is refused. `Display` gives `ORIGIN[:LINE:COL]: FIELD: RULE`.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The file (or "embedded default").
    pub origin: String,
    /// 1-based line and column, for errors found while reading.
    pub position: Option<(usize, usize)>,
    /// The field's path, e.g. `initial.dq_s` or `disturbance[0].area`.
    pub field: String,
    /// What is wrong: the rule it breaks, and the value.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        if let Some((line, col)) = self.position {
            write!(f, ":{line}:{col}")?;
        }
        if self.field.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": {}: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for ScenarioError {}

/// 1-based line and column of byte `offset` in `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Reads TOML `text` into `T`; an error names `origin`, the line and
/// column, and the field's path (`dispersion[2].sigma`).
pub fn read_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    origin: &str,
) -> Result<T, ScenarioError> {
    let fail = |e: toml::de::Error, field: String| ScenarioError {
        origin: origin.to_owned(),
        position: e.span().map(|s| line_col(text, s.start)),
        field,
        message: e.message().trim_end().to_owned(),
    };
    let de = toml::Deserializer::parse(text).map_err(|e| fail(e, String::new()))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { String::new() } else { path };
        fail(e.into_inner(), field)
    })
}

/// A field error before the origin is known: (field, message).
pub(crate) type FieldError = (String, String);

pub(crate) fn positive(v: f64) -> Result<(), String> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(format!("must be positive and finite, got {}", Num(v)))
    }
}

pub(crate) fn finite(field: &str, values: &[f64]) -> Result<(), FieldError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(k) if values.len() == 1 => Err((
            field.to_owned(),
            format!("not a finite number ({})", values[k]),
        )),
        Some(k) => Err((
            format!("{field}[{k}]"),
            format!("not a finite number ({})", values[k]),
        )),
        None => Ok(()),
    }
}
