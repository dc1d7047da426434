//! The files of `dfacs linearize`: `linear.json` (everything, with names,
//! units, operating point and parameters), `linear.npz` (numpy) and
//! `linear.mat` (MATLAB level 5) with the same matrices.
//!
//! The model in all three is the reduced form with `C = I` (every state is
//! an output) and `D = 0`; the full 43-state Jacobians and the reduction
//! maps come along under their own names. In `.npz` vectors are 1-D and
//! scalars 0-d; in `.mat` vectors are columns, scalars 1 x 1. Names are
//! signal names (`dfacs_core::blocks::signal_name`: `F_T_1`), with their units and
//! the inputs' groups (the blocks of u and w): numpy text arrays in `.npz`,
//! cell arrays of char in `.mat` (written here, as mat5 writes numeric
//! classes only), so `ss(..., 'StateName', S.state_names)` takes them
//! (`dfacs_ss.m`, written beside the files, builds the whole model). All
//! three carry the program's version and the generated model's hashes.

use std::io::{self, Write};
use std::path::Path;

use mat5::{DenseMatrix, MatFile, Matrix, NamedArray, Values};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use dfacs_analysis::control::loop_model::with_delays;
use dfacs_analysis::linear::discrete::Discrete;
use dfacs_analysis::linear::modes::{Behaviour, Mode};
use dfacs_analysis::linear::{Linearization, Signal, disturbances, inputs};

use dfacs_core::blocks;
use dfacs_core::state::{NU, NW};

use dfacs_scenario::ParamsJson;

use crate::atomic::write_atomic;
use crate::mat_text;
use crate::npz;
use crate::record::{ModelHash, model_hash};

/// One numeric variable of the `.npz` and `.mat` files.
enum Data {
    Matrix(DMatrix<f64>),
    Vector(Vec<f64>),
    Scalar(f64),
}

/// The model's outputs: every state (`C = I`), or a scenario's sensors
/// with their delays.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensing {
    /// `y = C dx_r` (`D = 0`).
    pub c: DMatrix<f64>,
    /// What each output is.
    pub outputs: Vec<Signal>,
    /// Each output's delay [samples of Ts].
    pub delays: Vec<usize>,
    /// Samples between a command and its application.
    pub computation_delay: usize,
}

impl Sensing {
    /// Every reduced state an output, no delay.
    pub fn states(lin: &Linearization) -> Self {
        let n = lin.reduced.a.nrows();
        Self {
            c: DMatrix::identity(n, n),
            outputs: lin.reduced.states.clone(),
            delays: vec![0; n],
            computation_delay: 0,
        }
    }

    /// The discrete model with its delays as states ([`with_delays`]):
    /// `Ad_delayed`, `Bd_delayed` (u only; w enters undelayed through
    /// `[Ed; 0]`), `cd_delayed`, `Cd_delayed`.
    fn delayed(&self, disc: &Discrete) -> [DMatrix<f64>; 4] {
        with_delays(
            &disc.a,
            &disc.b,
            &disc.c,
            &self.c,
            &self.delays,
            self.computation_delay,
        )
    }
}

/// The numeric variables, in file order.
fn variables(lin: &Linearization, disc: &Discrete, sensing: &Sensing) -> Vec<(&'static str, Data)> {
    let r = &lin.reduced;
    let vector = |v: &DVector<f64>| Data::Vector(v.as_slice().to_vec());
    let [ad, bd, cd, md] = sensing.delayed(disc);
    #[allow(clippy::cast_precision_loss)] // delays are small counts
    let delays = sensing.delays.iter().map(|&d| d as f64).collect();
    #[allow(clippy::cast_precision_loss)]
    let computation = sensing.computation_delay as f64;
    vec![
        ("A", Data::Matrix(r.a.clone())),
        ("B", Data::Matrix(r.b.clone())),
        ("E", Data::Matrix(r.e.clone())),
        ("c", vector(&r.c)),
        ("C", Data::Matrix(sensing.c.clone())),
        (
            "D",
            Data::Matrix(DMatrix::zeros(sensing.c.nrows(), r.b.ncols())),
        ),
        ("output_delay", Data::Vector(delays)),
        ("computation_delay", Data::Scalar(computation)),
        ("Ts", Data::Scalar(disc.ts)),
        ("Ad", Data::Matrix(disc.a.clone())),
        ("Bd", Data::Matrix(disc.b.clone())),
        ("Ed", Data::Matrix(disc.e.clone())),
        ("cd", vector(&disc.c)),
        ("Ad_delayed", Data::Matrix(ad)),
        ("Bd_delayed", Data::Matrix(bd)),
        ("cd_delayed", Data::Vector(cd.as_slice().to_vec())),
        ("Cd_delayed", Data::Matrix(md)),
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

/// The name lists of the `.mat` and `.npz` files: signal names and units
/// of the states (and outputs, `C = I`), inputs, disturbances and the full
/// state; the group names of the inputs (the blocks of u, then of w).
fn name_lists(lin: &Linearization, sensing: &Sensing) -> Vec<(String, Vec<String>)> {
    let mut out = Vec::new();
    out.extend(names_and_units("state", &lin.reduced.states));
    out.extend(names_and_units("output", &sensing.outputs));
    out.extend(names_and_units("input", &inputs()));
    out.extend(names_and_units("disturbance", &disturbances()));
    out.extend(names_and_units("full_state", &lin.full.states));
    let groups = blocks::U
        .iter()
        .chain(&blocks::W)
        .map(|b| b.name.to_owned());
    out.push(("input_group_names".to_owned(), groups.collect()));
    out
}

/// For each entry of `[u; w]`, the 1-based index of its group in
/// `input_group_names`.
fn input_group_of() -> Vec<f64> {
    let mut of = Vec::with_capacity(NU + NW);
    for (g, b) in blocks::U.iter().chain(&blocks::W).enumerate() {
        // Group indices are small counts, exact in f64.
        #[allow(clippy::cast_precision_loss)]
        of.extend(std::iter::repeat_n((g + 1) as f64, b.len));
    }
    of
}

/// The provenance strings of every linear file: name and value.
fn provenance() -> Vec<(&'static str, String)> {
    let m = model_hash();
    vec![
        // The suite's name; its crates share the workspace version.
        ("program", "dfacs".to_owned()),
        ("program_version", env!("CARGO_PKG_VERSION").to_owned()),
        ("model_derive_sha256", m.derive_sha256.to_owned()),
        ("model_rhs_ir_sha256", m.rhs_ir_sha256.to_owned()),
        ("model_ir_sha256", m.ir_sha256.to_owned()),
        ("casadi_version", m.casadi_version.to_owned()),
        ("codegen_version", m.codegen_version.to_owned()),
    ]
}

/// Everything `linear.npz` holds: the numeric variables (name, shape, and
/// values in C order, as numpy keeps arrays), the name lists, and the
/// provenance strings.
pub struct NpzContents {
    /// (name, shape, values in C order) of each numeric variable.
    pub arrays: Vec<(&'static str, Vec<u64>, Vec<f64>)>,
    /// (name, texts) of each name list.
    pub names: Vec<(String, Vec<String>)>,
    /// (name, text) of each provenance string.
    pub provenance: Vec<(&'static str, String)>,
}

/// What `linear.npz` holds of the model, for a writer or a door that hands
/// the arrays on (the Python package).
pub fn npz_contents(lin: &Linearization, disc: &Discrete, sensing: &Sensing) -> NpzContents {
    let mut vars = variables(lin, disc, sensing);
    vars.push(("input_group_of", Data::Vector(input_group_of())));
    let arrays = vars
        .into_iter()
        .map(|(name, d)| match d {
            // The transpose's column-major storage is the row-major order.
            Data::Matrix(m) => (
                name,
                vec![m.nrows() as u64, m.ncols() as u64],
                m.transpose().as_slice().to_vec(),
            ),
            Data::Vector(v) => (name, vec![v.len() as u64], v),
            Data::Scalar(s) => (name, Vec::new(), vec![s]),
        })
        .collect();
    NpzContents {
        arrays,
        names: name_lists(lin, sensing),
        provenance: provenance(),
    }
}

/// Writes `linear.npz` (C order, as numpy keeps arrays; names and
/// provenance as numpy text).
pub fn write_npz(
    path: &Path,
    lin: &Linearization,
    disc: &Discrete,
    sensing: &Sensing,
) -> io::Result<()> {
    let contents = npz_contents(lin, disc, sensing);
    let arrays: Vec<npz::Array<'_>> = contents
        .arrays
        .iter()
        .map(|(name, shape, data)| npz::Array { name, shape, data })
        .collect();
    let shapes: Vec<[u64; 1]> = contents
        .names
        .iter()
        .map(|(_, l)| [l.len() as u64])
        .collect();
    let provenance: Vec<(&str, [String; 1])> = contents
        .provenance
        .into_iter()
        .map(|(k, v)| (k, [v]))
        .collect();
    let mut texts: Vec<npz::Text<'_>> = contents
        .names
        .iter()
        .zip(&shapes)
        .map(|((name, values), shape)| npz::Text {
            name,
            shape,
            values,
        })
        .collect();
    texts.extend(provenance.iter().map(|(name, value)| npz::Text {
        name,
        shape: &[],
        values: value,
    }));
    write_atomic(path, |out| npz::write(out, &arrays, &texts).map(drop))
}

fn dense(rows: usize, cols: usize, values: Values) -> Matrix {
    Matrix::Dense(DenseMatrix { rows, cols, values })
}

/// Writes `linear.mat` (MATLAB level 5, column-major as MATLAB keeps arrays).
pub fn write_mat(
    path: &Path,
    lin: &Linearization,
    disc: &Discrete,
    sensing: &Sensing,
) -> io::Result<()> {
    let mut arrays: Vec<NamedArray> = variables(lin, disc, sensing)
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
    arrays.push(NamedArray {
        name: "input_group_of".to_owned(),
        matrix: {
            let of = input_group_of();
            dense(of.len(), 1, Values::F64(of))
        },
    });
    let file = MatFile {
        header_text: "MATLAB 5.0 MAT-file, created by dfacs linearize".to_owned(),
        arrays,
    };
    let mut bytes = file.write_bytes().map_err(io::Error::other)?;
    for (name, list) in name_lists(lin, sensing) {
        bytes.extend(mat_text::cell_of_text(&name, &list));
    }
    for (name, value) in provenance() {
        bytes.extend(mat_text::char_row(name, &value));
    }
    write_atomic(path, |out| out.write_all(&bytes))
}

/// `dfacs_ss.m`: builds the MATLAB/Octave `ss` of `linear.mat`.
pub const DFACS_SS_M: &str = include_str!("../../../matlab/dfacs_ss.m");

/// Writes `dfacs_ss.m` beside the files.
pub fn write_dfacs_ss(path: &Path) -> io::Result<()> {
    write_atomic(path, |out| out.write_all(DFACS_SS_M.as_bytes()))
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
    /// With each output's delay and the computation delay as states.
    output_delay: Vec<usize>,
    computation_delay: usize,
    Ad_delayed: Vec<Vec<f64>>,
    Bd_delayed: Vec<Vec<f64>>,
    cd_delayed: Vec<f64>,
    Cd_delayed: Vec<Vec<f64>>,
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
    program: &'static str,
    program_version: &'static str,
    /// The generated model's provenance (as in `run.json`).
    generated_model: ModelHash,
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
pub fn json(
    lin: &Linearization,
    disc: &Discrete,
    modes: &[Mode],
    sensing: &Sensing,
) -> serde_json::Result<String> {
    let r = &lin.reduced;
    let [ad, bd, cd, md] = sensing.delayed(disc);
    let file = JsonFile {
        format: "dfacs linear model, version 1 (docs/linear-models.md)",
        program: "dfacs",
        program_version: env!("CARGO_PKG_VERSION"),
        generated_model: model_hash(),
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
        outputs: &sensing.outputs,
        A: rows(&r.a),
        B: rows(&r.b),
        E: rows(&r.e),
        c: r.c.as_slice().to_vec(),
        C: rows(&sensing.c),
        D: rows(&DMatrix::zeros(sensing.c.nrows(), r.b.ncols())),
        discrete: JsonDiscrete {
            Ts: disc.ts,
            Ad: rows(&disc.a),
            Bd: rows(&disc.b),
            Ed: rows(&disc.e),
            cd: disc.c.as_slice().to_vec(),
            output_delay: sensing.delays.clone(),
            computation_delay: sensing.computation_delay,
            Ad_delayed: rows(&ad),
            Bd_delayed: rows(&bd),
            cd_delayed: cd.as_slice().to_vec(),
            Cd_delayed: rows(&md),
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
    sensing: &Sensing,
) -> io::Result<()> {
    let text = json(lin, disc, modes, sensing).map_err(io::Error::other)?;
    write_atomic(path, |out| out.write_all(text.as_bytes()))
}
