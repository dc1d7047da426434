//! The `dfacs rhs` interface: one JSON request in, one JSON response out.
//!
//! Request: `{"t": s, "x": [NX], "u": [NU], "w": [NW], "params": {...},
//! "jacobians": false, "model": "generated"}`; `t` and `x` are required, `u`
//! and `w` default to zeros, `params` to the Taiji default (partial at every
//! level). `u` and `w` may also name their blocks, `{"F_DM1": [1e-14, 0,
//! 0]}`, the others zero. Response: `{"xdot": [NX]}`, plus `jac_x`, `jac_u`,
//! `jac_w` as rows when `jacobians` is true.

use std::fmt;

use dfacs_core::blocks::{self, Kind};
use dfacs_core::error::Num;
use dfacs_core::model::Model;
use dfacs_core::params::Params;
use dfacs_core::state::{NU, NW, NX};
use dfacs_core::{Classified, Kind as ErrorKind};
use nalgebra::SMatrix;
use serde::{Deserialize, Serialize};

use dfacs_scenario::{DisturbanceBlocks, FlatOrNamed, InputBlocks, ParamsOverride};

/// Why a request was refused; `Display` is the one-line message for the user.
#[derive(Debug, Clone, PartialEq)]
pub enum RequestError {
    /// Malformed JSON, a wrong type, or an unknown or missing field.
    Json {
        /// Where in the request.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A vector with the wrong number of entries.
    Length {
        /// The field.
        field: &'static str,
        /// The entries it takes.
        expected: usize,
        /// The entries given.
        got: usize,
    },
    /// A NaN or infinite input.
    NonFinite {
        /// The field and entry.
        field: String,
    },
    /// A quaternion whose length the model cannot square and normalise
    /// (zero, or outside [`QUATERNION_NORMS`]).
    QuaternionNorm {
        /// The field.
        field: String,
        /// Its length.
        norm: f64,
    },
    /// Parameters that are not physical.
    Params(String),
    /// The chosen model does not implement the whole layout.
    Unsupported(String),
    /// The model produced a NaN or infinity.
    NonFiniteResult {
        /// The output and entry.
        output: String,
    },
}

impl fmt::Display for RequestError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RequestError::Json { path, message } if path.is_empty() || path == "." => {
                write!(f, "invalid request: {message}")
            }
            RequestError::Json { path, message } => {
                write!(f, "invalid request at {path}: {message}")
            }
            RequestError::Length {
                field,
                expected,
                got,
            } => write!(f, "{field}: expected {expected} entries, got {got}"),
            RequestError::NonFinite { field } => write!(f, "{field}: not a finite number"),
            RequestError::QuaternionNorm { field, norm } => write!(
                f,
                "{field}: |q| = {} is outside [{}, {}], where the model normalises it",
                Num(*norm),
                Num(QUATERNION_NORMS.0),
                Num(QUATERNION_NORMS.1)
            ),
            RequestError::Params(message) => write!(f, "params: {message}"),
            RequestError::Unsupported(message) => write!(f, "model: {message}"),
            RequestError::NonFiniteResult { output } => {
                write!(f, "the model returned a non-finite value in {output}")
            }
        }
    }
}

impl std::error::Error for RequestError {}

impl Classified for RequestError {
    fn kind(&self) -> ErrorKind {
        ErrorKind::Input
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Request {
    t: f64,
    x: Vec<f64>,
    #[serde(default)]
    u: Option<FlatOrNamed<InputBlocks>>,
    #[serde(default)]
    w: Option<FlatOrNamed<DisturbanceBlocks>>,
    #[serde(default)]
    params: Option<ParamsOverride>,
    #[serde(default)]
    jacobians: bool,
    #[serde(default)]
    model: ModelName,
}

#[derive(Deserialize, Default, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum ModelName {
    #[default]
    Generated,
    Reference,
}

#[derive(Serialize)]
struct Response {
    xdot: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    jac_x: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    jac_u: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    jac_w: Option<Vec<Vec<f64>>>,
}

/// Largest request read (a full request with every parameter is a few kB).
pub const MAX_REQUEST_BYTES: u64 = 1 << 20;

/// The quaternion lengths the model takes: it uses `q / |q|`, and squares
/// `|q|` on the way, which overflows or underflows beyond these.
pub const QUATERNION_NORMS: (f64, f64) = (1e-100, 1e100);

/// How far from unit length a quaternion may be before a warning: finite
/// differences of about 1e-8 stay well inside.
pub const QUATERNION_WARNING: f64 = 1e-6;

/// A response, and what the caller should be told beside it.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The response as JSON text.
    pub json: String,
    /// Accepted inputs worth a word (off-sphere quaternions).
    pub warnings: Vec<String>,
}

/// Evaluates one request given as JSON text.
pub fn evaluate(request: &str) -> Result<Evaluation, RequestError> {
    let mut de = serde_json::Deserializer::from_str(request);
    let req: Request =
        serde_path_to_error::deserialize(&mut de).map_err(|e| RequestError::Json {
            path: e.path().to_string(),
            message: e.inner().to_string(),
        })?;
    de.end().map_err(|e| RequestError::Json {
        path: String::new(),
        message: e.to_string(),
    })?;

    let t = time(req.t)?;
    let x: [f64; NX] = fixed("x", &req.x)?;
    let u: [f64; NU] = input("u", req.u.as_ref())?;
    let w: [f64; NW] = input("w", req.w.as_ref())?;
    let warnings = quaternions("x", &x)?.into_iter().map(|(_, w)| w).collect();
    let params = req
        .params
        .unwrap_or_default()
        .apply(&Params::taiji())
        .map_err(|e| RequestError::Params(e.to_string()))?;

    let model = match req.model {
        ModelName::Generated => Model::Generated,
        ModelName::Reference => Model::Reference,
    };
    model
        .check()
        .map_err(|e| RequestError::Unsupported(e.to_string()))?;
    let xdot = model.rhs(t, &x, &u, &w, &params);
    finite("xdot", &xdot)?;
    let mut response = Response {
        xdot: xdot.to_vec(),
        jac_x: None,
        jac_u: None,
        jac_w: None,
    };
    if req.jacobians {
        let jac = model.jacobians(t, &x, &u, &w, &params);
        response.jac_x = Some(rows("jac_x", &jac.x)?);
        response.jac_u = Some(rows("jac_u", &jac.u)?);
        response.jac_w = Some(rows("jac_w", &jac.w)?);
    }
    let json = serde_json::to_string(&response).map_err(|e| RequestError::Json {
        path: String::new(),
        message: e.to_string(),
    })?;
    Ok(Evaluation { json, warnings })
}

/// `t`, refused unless finite.
pub fn time(t: f64) -> Result<f64, RequestError> {
    if t.is_finite() {
        Ok(t)
    } else {
        Err(RequestError::NonFinite { field: "t".into() })
    }
}

/// The check of each quaternion block of state `x`, named `field` (`x`,
/// or a batch row's `x[3]`), that every door to the model applies: a
/// length the model cannot normalise (zero among them) is refused; one
/// more than [`QUATERNION_WARNING`] from unit length is accepted (the model
/// uses `q / |q|`) with its block's name and the warning returned.
pub fn quaternions(
    field: &str,
    x: &[f64; NX],
) -> Result<Vec<(&'static str, String)>, RequestError> {
    let mut warnings = Vec::new();
    for block in blocks::X.iter().filter(|b| b.kind == Kind::Quaternion) {
        let field = format!("{field}.{}", block.name);
        let q = blocks::entries(x, block);
        // Scaled, so that the length itself cannot overflow; a zero
        // quaternion is |q| = 0, not the 0/0 of its scaling.
        let scale = q.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let norm = if scale == 0.0 {
            0.0
        } else {
            scale * q.iter().map(|v| (v / scale).powi(2)).sum::<f64>().sqrt()
        };
        if !(QUATERNION_NORMS.0..=QUATERNION_NORMS.1).contains(&norm) {
            return Err(RequestError::QuaternionNorm { field, norm });
        }
        if (norm - 1.0).abs() > QUATERNION_WARNING {
            let warning = format!(
                "{field}: |q| = {} is more than {} from unit length; the model uses q / |q|",
                Num(norm),
                Num(QUATERNION_WARNING)
            );
            warnings.push((block.name, warning));
        }
    }
    Ok(warnings)
}

/// An input vector, zero where the request gives nothing.
fn input<S, const N: usize>(
    field: &'static str,
    given: Option<&FlatOrNamed<S>>,
) -> Result<[f64; N], RequestError> {
    match given {
        None => Ok([0.0; N]),
        Some(FlatOrNamed::Flat(values)) => fixed(field, values),
        Some(FlatOrNamed::Named(named)) => fixed(field, &named.flat::<N>()),
    }
}

/// A checked fixed-size copy of a finite input vector named `field`.
pub fn fixed<const N: usize>(
    field: &'static str,
    values: &[f64],
) -> Result<[f64; N], RequestError> {
    let array: [f64; N] = values.try_into().map_err(|_| RequestError::Length {
        field,
        expected: N,
        got: values.len(),
    })?;
    match array.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(RequestError::NonFinite {
            field: format!("{field}[{k}]"),
        }),
        None => Ok(array),
    }
}

fn finite(output: &str, values: &[f64]) -> Result<(), RequestError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(RequestError::NonFiniteResult {
            output: format!("{output}[{k}]"),
        }),
        None => Ok(()),
    }
}

/// Row-major nested lists, the layout numpy and MATLAB read as a matrix.
fn rows<const R: usize, const C: usize>(
    output: &str,
    m: &SMatrix<f64, R, C>,
) -> Result<Vec<Vec<f64>>, RequestError> {
    finite(output, m.as_slice())?;
    Ok(m.row_iter().map(|r| r.iter().copied().collect()).collect())
}
