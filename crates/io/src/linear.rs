//! The files of `dfacs linearize`: `linear.json` (everything, with names,
//! units, operating point and parameters), `linear.npz` (numpy) and
//! `linear.mat` (MATLAB level 5) with the same matrices.
//!
//! The model in all three is the reduced form with `C = I` (every state is
//! an output) and `D = 0`; the full 43-state Jacobians and the reduction
//! maps come along under their own names. In `.npz` vectors are 1-D and
//! scalars 0-d; in `.mat` vectors are columns, scalars 1 x 1, and the names
//! are character codes, one name per row padded with spaces (mat5 writes
//! numeric classes only), so `cellstr(char(S.state_names))` gives them.

use std::io::{self, Write};
use std::path::Path;

use mat5::{DenseMatrix, MatFile, Matrix, NamedArray, Values};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use dfacs_analysis::linear::discrete::Discrete;
use dfacs_analysis::linear::modes::{Behaviour, Mode};
use dfacs_analysis::linear::{Linearization, Signal, disturbances, inputs};

use crate::output::{npz, write_atomic};
use crate::params::ParamsJson;

/// One numeric variable of the `.npz` and `.mat` files.
enum Data {
    Matrix(DMatrix<f64>),
    Vector(Vec<f64>),
    Scalar(f64),
}

/// The numeric variables, in file order.
fn variables(lin: &Linearization, disc: &Discrete) -> Vec<(&'static str, Data)> {
    let r = &lin.reduced;
    let n = r.a.nrows();
    let vector = |v: &DVector<f64>| Data::Vector(v.as_slice().to_vec());
    vec![
        ("A", Data::Matrix(r.a.clone())),
        ("B", Data::Matrix(r.b.clone())),
        ("E", Data::Matrix(r.e.clone())),
        ("c", vector(&r.c)),
        ("C", Data::Matrix(DMatrix::identity(n, n))),
        ("D", Data::Matrix(DMatrix::zeros(n, r.b.ncols()))),
        ("Ts", Data::Scalar(disc.ts)),
        ("Ad", Data::Matrix(disc.a.clone())),
        ("Bd", Data::Matrix(disc.b.clone())),
        ("Ed", Data::Matrix(disc.e.clone())),
        ("cd", vector(&disc.c)),
        ("t0", Data::Scalar(lin.point.t)),
        ("x0", Data::Vector(lin.point.x.to_vec())),
        ("u0", Data::Vector(lin.point.u.to_vec())),
        ("w0", Data::Vector(lin.point.w.to_vec())),
        ("A_full", Data::Matrix(lin.full.a.clone())),
        ("B_full", Data::Matrix(lin.full.b.clone())),
        ("E_full", Data::Matrix(lin.full.e.clone())),
        ("c_full", vector(&lin.full.c)),
        ("T", Data::Matrix(lin.reduction.t.clone())),
        ("T_pinv", Data::Matrix(lin.reduction.t_pinv.clone())),
    ]
}

fn names_and_units(prefix: &str, signals: &[Signal]) -> [(String, Vec<String>); 2] {
    [
        (
            format!("{prefix}_names"),
            signals.iter().map(|s| s.name.clone()).collect(),
        ),
        (
            format!("{prefix}_units"),
            signals.iter().map(|s| s.unit.clone()).collect(),
        ),
    ]
}

/// The name lists of the `.mat` file.
fn name_lists(lin: &Linearization) -> Vec<(String, Vec<String>)> {
    let mut out = Vec::new();
    out.extend(names_and_units("state", &lin.reduced.states));
    out.extend(names_and_units("input", &inputs()));
    out.extend(names_and_units("disturbance", &disturbances()));
    out.extend(names_and_units("full_state", &lin.full.states));
    out
}

/// Writes `linear.npz` (C order, as numpy keeps arrays).
pub fn write_npz(path: &Path, lin: &Linearization, disc: &Discrete) -> io::Result<()> {
    let vars = variables(lin, disc);
    let flat: Vec<(Vec<u64>, Vec<f64>)> = vars
        .iter()
        .map(|(_, d)| match d {
            // The transpose's column-major storage is the row-major order.
            Data::Matrix(m) => (
                vec![m.nrows() as u64, m.ncols() as u64],
                m.transpose().as_slice().to_vec(),
            ),
            Data::Vector(v) => (vec![v.len() as u64], v.clone()),
            Data::Scalar(s) => (Vec::new(), vec![*s]),
        })
        .collect();
    let arrays: Vec<npz::Array<'_>> = vars
        .iter()
        .zip(&flat)
        .map(|((name, _), (shape, data))| npz::Array { name, shape, data })
        .collect();
    write_atomic(path, |out| npz::write(out, &arrays).map(drop))
}

fn dense(rows: usize, cols: usize, values: Values) -> Matrix {
    Matrix::Dense(DenseMatrix { rows, cols, values })
}

/// Names as a MATLAB character matrix: one per row, padded with spaces,
/// stored as UTF-16 code units.
fn char_matrix(names: &[String]) -> Matrix {
    let rows: Vec<Vec<u16>> = names.iter().map(|s| s.encode_utf16().collect()).collect();
    let width = rows.iter().map(Vec::len).max().unwrap_or(0);
    let mut values = vec![u16::from(b' '); rows.len() * width];
    for (i, row) in rows.iter().enumerate() {
        for (j, &c) in row.iter().enumerate() {
            // Column-major: entry (i, j) at i + j * rows.
            values[i + j * rows.len()] = c;
        }
    }
    dense(rows.len(), width, Values::U16(values))
}

/// Writes `linear.mat` (MATLAB level 5, column-major as MATLAB keeps arrays).
pub fn write_mat(path: &Path, lin: &Linearization, disc: &Discrete) -> io::Result<()> {
    let mut arrays: Vec<NamedArray> = variables(lin, disc)
        .into_iter()
        .map(|(name, d)| NamedArray {
            name: name.to_owned(),
            matrix: match d {
                Data::Matrix(m) => dense(m.nrows(), m.ncols(), Values::F64(m.as_slice().to_vec())),
                Data::Vector(v) => dense(v.len(), 1, Values::F64(v)),
                Data::Scalar(s) => dense(1, 1, Values::F64(vec![s])),
            },
        })
        .collect();
    arrays.extend(name_lists(lin).into_iter().map(|(name, list)| NamedArray {
        name,
        matrix: char_matrix(&list),
    }));
    let file = MatFile {
        header_text: "MATLAB 5.0 MAT-file, created by dfacs linearize".to_owned(),
        arrays,
    };
    let bytes = file.write_bytes().map_err(io::Error::other)?;
    write_atomic(path, |out| out.write_all(&bytes))
}

/// Row-major nested lists, the layout numpy and MATLAB read as a matrix.
fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

#[derive(Serialize)]
struct JsonPoint<'a> {
    t: f64,
    x: &'a [f64],
    u: &'a [f64],
    w: &'a [f64],
}

#[derive(Serialize)]
#[allow(non_snake_case)]
struct JsonDiscrete {
    Ts: f64,
    Ad: Vec<Vec<f64>>,
    Bd: Vec<Vec<f64>>,
    Ed: Vec<Vec<f64>>,
    cd: Vec<f64>,
}

#[derive(Serialize)]
#[allow(non_snake_case)]
struct JsonFull<'a> {
    states: &'a [Signal],
    A: Vec<Vec<f64>>,
    B: Vec<Vec<f64>>,
    E: Vec<Vec<f64>>,
    c: Vec<f64>,
    T: Vec<Vec<f64>>,
    T_pinv: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct JsonShare {
    dof: String,
    share: f64,
}

#[derive(Serialize)]
struct JsonMode {
    /// `[re, im]` [rad/s].
    eigenvalue: [f64; 2],
    /// Hz, for complex pairs.
    #[serde(skip_serializing_if = "Option::is_none")]
    frequency: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    damping: Option<f64>,
    /// Seconds, for real eigenvalues.
    #[serde(skip_serializing_if = "Option::is_none")]
    e_folding: Option<f64>,
    shares: Vec<JsonShare>,
    dominant: String,
}

impl From<&Mode> for JsonMode {
    fn from(m: &Mode) -> Self {
        let (frequency, damping, e_folding) = match m.behaviour() {
            Behaviour::Oscillation { frequency, damping } => (Some(frequency), Some(damping), None),
            Behaviour::Exponential { e_folding, .. } => (None, None, Some(e_folding)),
            Behaviour::Neutral => (None, None, None),
        };
        Self {
            eigenvalue: [m.eigenvalue.re, m.eigenvalue.im],
            frequency,
            damping,
            e_folding,
            shares: m
                .shares
                .iter()
                .map(|(dof, share)| JsonShare {
                    dof: dof.clone(),
                    share: *share,
                })
                .collect(),
            dominant: m.dominant.clone(),
        }
    }
}

#[derive(Serialize)]
#[allow(non_snake_case)]
struct JsonFile<'a> {
    format: &'static str,
    model: &'static str,
    operating_point: JsonPoint<'a>,
    params: ParamsJson<'a>,
    states: &'a [Signal],
    inputs: Vec<Signal>,
    disturbances: Vec<Signal>,
    outputs: &'a [Signal],
    A: Vec<Vec<f64>>,
    B: Vec<Vec<f64>>,
    E: Vec<Vec<f64>>,
    c: Vec<f64>,
    C: Vec<Vec<f64>>,
    D: Vec<Vec<f64>>,
    discrete: JsonDiscrete,
    full: JsonFull<'a>,
    modes: Vec<JsonMode>,
}

/// The text of `linear.json`.
pub fn json(lin: &Linearization, disc: &Discrete, modes: &[Mode]) -> serde_json::Result<String> {
    let r = &lin.reduced;
    let n = r.a.nrows();
    let file = JsonFile {
        format: "dfacs linear model, version 1 (docs/linear-models.md)",
        model: "d(dx_r)/dt = A dx_r + B du + E dw + c, y = C dx_r + D du; \
                dx_r = T_pinv (x - x0) to first order, attitudes as body-frame \
                small-angle errors dth = 2 vec(q0* (x) q)",
        operating_point: JsonPoint {
            t: lin.point.t,
            x: &lin.point.x,
            u: &lin.point.u,
            w: &lin.point.w,
        },
        params: ParamsJson(&lin.params),
        states: &r.states,
        inputs: inputs(),
        disturbances: disturbances(),
        outputs: &r.states,
        A: rows(&r.a),
        B: rows(&r.b),
        E: rows(&r.e),
        c: r.c.as_slice().to_vec(),
        C: rows(&DMatrix::identity(n, n)),
        D: rows(&DMatrix::zeros(n, r.b.ncols())),
        discrete: JsonDiscrete {
            Ts: disc.ts,
            Ad: rows(&disc.a),
            Bd: rows(&disc.b),
            Ed: rows(&disc.e),
            cd: disc.c.as_slice().to_vec(),
        },
        full: JsonFull {
            states: &lin.full.states,
            A: rows(&lin.full.a),
            B: rows(&lin.full.b),
            E: rows(&lin.full.e),
            c: lin.full.c.as_slice().to_vec(),
            T: rows(&lin.reduction.t),
            T_pinv: rows(&lin.reduction.t_pinv),
        },
        modes: modes.iter().map(JsonMode::from).collect(),
    };
    serde_json::to_string_pretty(&file)
}

/// Writes `linear.json`.
pub fn write_json(
    path: &Path,
    lin: &Linearization,
    disc: &Discrete,
    modes: &[Mode],
) -> io::Result<()> {
    let text = json(lin, disc, modes).map_err(io::Error::other)?;
    write_atomic(path, |out| out.write_all(text.as_bytes()))
}
