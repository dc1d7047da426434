//! `dfacs._dfacs`: the native half of the `dfacs` Python package. It takes
//! and returns numpy arrays in the layouts of docs/model.md; the Python
//! half (`dfacs/__init__.py`) gives defaults, shapes and dicts. Errors are
//! `ValueError` with the messages of the `dfacs` command line.

use dfacs_core::blocks::signal_name as layout_signal_name;
use dfacs_core::layout::names;
use dfacs_core::model::Model;
use dfacs_core::params::Params;
use dfacs_core::simulate::{SampledNoise, Simulation, simulate_until};
use dfacs_core::state::{NU, NW, NX, nominal};
use dfacs_core::{Classified, Kind};
use dfacs_generated::NP;
use dfacs_io::params::{ParamsJson, ParamsOverride};
use dfacs_io::rhs_json::RequestError;
use dfacs_io::scenario::Scenario;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::DMatrix;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A fixed-size row of `values`, named `field` in the error.
fn row<const N: usize>(field: &'static str, values: &[f64]) -> PyResult<[f64; N]> {
    let array: [f64; N] = values.try_into().map_err(|_| {
        value_error(RequestError::Length {
            field,
            expected: N,
            got: values.len(),
        })
    })?;
    match array.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(value_error(RequestError::NonFinite {
            field: format!("{field}[{k}]"),
        })),
        None => Ok(array),
    }
}

/// The rows of an (N, M) array, each checked as `row`.
fn rows<const M: usize>(
    field: &'static str,
    a: &PyReadonlyArray2<'_, f64>,
) -> PyResult<Vec<[f64; M]>> {
    let flat = a.as_slice()?;
    let cols = a.as_array().ncols();
    if cols != M {
        return Err(value_error(RequestError::Length {
            field,
            expected: M,
            got: cols,
        }));
    }
    flat.chunks_exact(M).map(|r| row::<M>(field, r)).collect()
}

/// The layout's sizes: (NX, NU, NW, NP).
#[pyfunction]
fn sizes() -> (usize, usize, usize, usize) {
    (NX, NU, NW, NP)
}

/// The element names of `vector` ("x", "u", "w" or "p").
#[pyfunction]
fn element_names(vector: &str) -> PyResult<Vec<String>> {
    let list: &[&str] = match vector {
        "x" => &names::X,
        "u" => &names::U,
        "w" => &names::W,
        "p" => &names::P,
        other => {
            return Err(value_error(format!(
                "vector: expected one of x, u, w, p, got `{}`",
                dfacs_core::error::Echo(other)
            )));
        }
    };
    Ok(list.iter().map(|s| (*s).to_owned()).collect())
}

/// The one mapping from element names to signal names (`F_T.1` -> `F_T_1`).
#[pyfunction]
fn signal_name(name: &str) -> String {
    layout_signal_name(name)
}

/// The flat parameter vector of the Taiji default with `overrides` (the
/// JSON of `dfacs rhs`'s "params", by name; partial at every level).
#[pyfunction]
#[pyo3(signature = (overrides=None))]
fn params_flat<'py>(
    py: Python<'py>,
    overrides: Option<&str>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let taiji = Params::taiji();
    let params = match overrides {
        None => taiji,
        Some(text) => {
            let o: ParamsOverride =
                serde_json::from_str(text).map_err(|e| value_error(format!("params: {e}")))?;
            o.apply(&taiji)
                .map_err(|e| value_error(format!("params: {e}")))?
        }
    };
    Ok(params.to_flat().to_vec().into_pyarray(py))
}

/// The parameters of flat vector `p` as the JSON of `dfacs rhs`.
#[pyfunction]
fn params_json(p: PyReadonlyArray1<'_, f64>) -> PyResult<String> {
    let flat = row::<NP>("params", p.as_slice()?)?;
    let params = Params::from_flat(&flat);
    dfacs_core::params::validate(&params).map_err(|e| value_error(format!("params: {e}")))?;
    serde_json::to_string(&ParamsJson(&params)).map_err(value_error)
}

/// The nominal operating point of parameters `p` (docs/model.md section 8).
#[pyfunction]
fn nominal_state<'py>(
    py: Python<'py>,
    p: PyReadonlyArray1<'_, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let flat = row::<NP>("params", p.as_slice()?)?;
    Ok(nominal(&Params::from_flat(&flat))
        .to_flat()
        .to_vec()
        .into_pyarray(py))
}

/// The rows of a batch call, checked: x (N, NX), u (N, NU), w (N, NW)
/// with one row each per state, and p (NP).
type Batch = (Vec<[f64; NX]>, Vec<[f64; NU]>, Vec<[f64; NW]>, [f64; NP]);

fn batch(
    x: &PyReadonlyArray2<'_, f64>,
    u: &PyReadonlyArray2<'_, f64>,
    w: &PyReadonlyArray2<'_, f64>,
    p: &PyReadonlyArray1<'_, f64>,
) -> PyResult<Batch> {
    let (xs, us, ws) = (
        rows::<NX>("x", x)?,
        rows::<NU>("u", u)?,
        rows::<NW>("w", w)?,
    );
    let p = row::<NP>("params", p.as_slice()?)?;
    if us.len() != xs.len() || ws.len() != xs.len() {
        return Err(value_error("x, u and w: one row each per state"));
    }
    Ok((xs, us, ws, p))
}

/// f at each row: x (N, NX), u (N, NU), w (N, NW), p (NP) -> (N, NX).
#[pyfunction]
fn rhs<'py>(
    py: Python<'py>,
    t: f64,
    x: PyReadonlyArray2<'_, f64>,
    u: PyReadonlyArray2<'_, f64>,
    w: PyReadonlyArray2<'_, f64>,
    p: PyReadonlyArray1<'_, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (xs, us, ws, p) = batch(&x, &u, &w, &p)?;
    let out = py.detach(|| {
        let mut out = vec![0.0; xs.len() * NX];
        for (k, chunk) in out.chunks_exact_mut(NX).enumerate() {
            let mut xdot = [0.0; NX];
            dfacs_generated::rhs(t, &xs[k], &us[k], &ws[k], &p, &mut xdot);
            chunk.copy_from_slice(&xdot);
        }
        out
    });
    numpy::ndarray::Array2::from_shape_vec((xs.len(), NX), out)
        .map(|a| a.into_pyarray(py))
        .map_err(value_error)
}

type Jacobians<'py> = (
    Bound<'py, PyArray3<f64>>,
    Bound<'py, PyArray3<f64>>,
    Bound<'py, PyArray3<f64>>,
);

/// df/dx, df/du, df/dw at each row, dense: (N, NX, NX), (N, NX, NU), (N, NX, NW).
#[pyfunction]
fn jacobians<'py>(
    py: Python<'py>,
    t: f64,
    x: PyReadonlyArray2<'_, f64>,
    u: PyReadonlyArray2<'_, f64>,
    w: PyReadonlyArray2<'_, f64>,
    p: PyReadonlyArray1<'_, f64>,
) -> PyResult<Jacobians<'py>> {
    let (xs, us, ws, p) = batch(&x, &u, &w, &p)?;
    let n = xs.len();
    let (jx, ju, jw) = py.detach(|| {
        let (mut jx, mut ju, mut jw) = (
            vec![0.0; n * NX * NX],
            vec![0.0; n * NX * NU],
            vec![0.0; n * NX * NW],
        );
        let params = Params::from_flat(&p);
        for k in 0..n {
            let jac = Model::Generated.jacobians(t, &xs[k], &us[k], &ws[k], &params);
            // Row-major: the transpose's column-major storage.
            jx[k * NX * NX..(k + 1) * NX * NX].copy_from_slice(jac.x.transpose().as_slice());
            ju[k * NX * NU..(k + 1) * NX * NU].copy_from_slice(jac.u.transpose().as_slice());
            jw[k * NX * NW..(k + 1) * NX * NW].copy_from_slice(jac.w.transpose().as_slice());
        }
        (jx, ju, jw)
    });
    let a = |v: Vec<f64>, c: usize| {
        numpy::ndarray::Array3::from_shape_vec((n, NX, c), v)
            .map(|a| a.into_pyarray(py))
            .map_err(value_error)
    };
    Ok((a(jx, NX)?, a(ju, NU)?, a(jw, NW)?))
}

/// Set while a `simulate` runs; a KeyboardInterrupt seen by the watcher
/// stops it after its current step.
static STOP: AtomicBool = AtomicBool::new(false);

/// What a run gives back to Python: plain data, made without the GIL.
struct Run {
    t: Vec<f64>,
    x: Vec<[f64; NX]>,
    error: Option<(Kind, String)>,
    stats: [u64; 4],
    notes: Vec<String>,
}

/// Reads, resolves and runs a scenario (TOML `text`), all without the GIL.
fn run_scenario(text: &str, origin: &str) -> Result<Run, String> {
    let scenario = Scenario::parse(text, origin).map_err(|e| e.to_string())?;
    let (resolved, inputs) = scenario.resolve(origin).map_err(|e| e.to_string())?;
    let (control, _design) = inputs
        .law
        .into_control(&resolved.params)
        .map_err(|e| format!("{origin}: controller: {e}"))?;
    let mut noise = inputs.noise;
    let sim = Simulation {
        params: &resolved.params,
        x0: inputs.x0,
        span: resolved.span,
        output_interval: resolved.output_interval,
        integrator: inputs.integrator,
        control,
        disturbances: &inputs.disturbances,
        noise: noise.as_mut().map(|n| n as &mut dyn SampledNoise),
        on_sample: None,
    };
    let outcome = simulate_until(sim, &mut |_| {}, &STOP);
    let s = outcome.stats;
    Ok(Run {
        t: outcome.history.t,
        x: outcome.history.x,
        error: outcome.error.map(|e| (e.kind(), e.to_string())),
        stats: [s.rhs_evaluations, s.accepted, s.rejected, outcome.samples],
        notes: resolved.notes,
    })
}

/// Runs a scenario given as TOML text (`origin` names it in errors) and
/// returns its history and metadata as a dict: `t` (N,), `x` (N, NX),
/// `status` ("complete", or why it stopped), the work and the notes. The
/// GIL is released while it runs; Ctrl-C stops it after its step and
/// raises KeyboardInterrupt.
#[pyfunction]
fn simulate<'py>(py: Python<'py>, text: &str, origin: &str) -> PyResult<Bound<'py, PyDict>> {
    STOP.store(false, Ordering::SeqCst);
    let done = AtomicBool::new(false);
    let (text, origin) = (text.to_owned(), origin.to_owned());
    // Signals reach Python only with the GIL: a watcher thread asks for
    // them while the run holds none of it.
    // The whole scope runs without the GIL, so that the watcher can take it
    // and this thread never waits for the watcher while holding it.
    let run = py
        .detach(|| {
            std::thread::scope(|scope| {
                scope.spawn(|| {
                    while !done.load(Ordering::SeqCst) {
                        std::thread::sleep(std::time::Duration::from_millis(50));
                        if Python::attach(|py| py.check_signals().is_err()) {
                            STOP.store(true, Ordering::SeqCst);
                            return;
                        }
                    }
                });
                let run = run_scenario(&text, &origin);
                done.store(true, Ordering::SeqCst);
                run
            })
        })
        .map_err(value_error)?;
    match &run.error {
        Some((Kind::Interrupted, why)) => {
            return Err(PyKeyboardInterrupt::new_err(format!("the run was {why}")));
        }
        Some((Kind::Input, why)) => return Err(value_error(why)),
        _ => {}
    }
    let rows = run.t.len();
    let dict = PyDict::new(py);
    dict.set_item("t", run.t.into_pyarray(py))?;
    let x = numpy::ndarray::Array2::from_shape_vec((rows, NX), run.x.concat())
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    dict.set_item("x", x.into_pyarray(py))?;
    let status = match &run.error {
        None => "complete".to_owned(),
        Some((_, why)) => format!("failed: {why}"),
    };
    dict.set_item("status", status)?;
    let [evaluations, accepted, rejected, samples] = run.stats;
    dict.set_item("rhs_evaluations", evaluations)?;
    dict.set_item("accepted_steps", accepted)?;
    dict.set_item("rejected_steps", rejected)?;
    dict.set_item("control_samples", samples)?;
    dict.set_item("notes", run.notes)?;
    Ok(dict)
}

/// A dense matrix as a row-major (rows, cols) numpy array.
fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    numpy::ndarray::Array2::from_shape_vec(
        (m.nrows(), m.ncols()),
        m.transpose().as_slice().to_vec(),
    )
    .map(|a| a.into_pyarray(py))
    .map_err(value_error)
}

/// The linear model at the nominal operating point of `p` at time `t0`
/// (docs/linear-models.md): the reduced continuous (A, B, E, c, C, D) and
/// zero-order-hold (Ad, Bd, Ed, cd, Ts) forms, the full Jacobians, the
/// signal names and units, the eigenvalues and the provenance.
#[pyfunction]
fn linearize<'py>(
    py: Python<'py>,
    p: PyReadonlyArray1<'_, f64>,
    t0: f64,
    ts: f64,
) -> PyResult<Bound<'py, PyDict>> {
    use dfacs_analysis::linear::{self, OperatingPoint, discrete, modes};
    let flat = row::<NP>("params", p.as_slice()?)?;
    let params = Params::from_flat(&flat);
    if !t0.is_finite() {
        return Err(value_error(format!("t0: must be finite, got {t0}")));
    }
    let point = OperatingPoint::nominal(&params, t0);
    let lin = linear::linearize(&params, &point).map_err(value_error)?;
    let disc = discrete::zoh(&lin.reduced, ts).map_err(value_error)?;
    let modes = modes::analyse(&lin.reduced, &modes::dofs(&params)).map_err(value_error)?;
    let r = &lin.reduced;
    let d = PyDict::new(py);
    let n = r.a.nrows();
    for (key, m) in [
        ("A", &r.a),
        ("B", &r.b),
        ("E", &r.e),
        ("Ad", &disc.a),
        ("Bd", &disc.b),
        ("Ed", &disc.e),
        ("A_full", &lin.full.a),
        ("B_full", &lin.full.b),
        ("E_full", &lin.full.e),
        ("T", &lin.reduction.t),
        ("T_pinv", &lin.reduction.t_pinv),
    ] {
        d.set_item(key, matrix(py, m)?)?;
    }
    d.set_item("C", matrix(py, &DMatrix::identity(n, n))?)?;
    d.set_item("D", matrix(py, &DMatrix::zeros(n, r.b.ncols()))?)?;
    d.set_item("c", r.c.as_slice().to_vec().into_pyarray(py))?;
    d.set_item("cd", disc.c.as_slice().to_vec().into_pyarray(py))?;
    d.set_item("Ts", disc.ts)?;
    let signals = |list: &[linear::Signal]| -> (Vec<String>, Vec<String>) {
        (
            list.iter().map(|s| layout_signal_name(&s.name)).collect(),
            list.iter().map(|s| s.unit.clone()).collect(),
        )
    };
    for (key, list) in [
        ("state", r.states.clone()),
        ("input", linear::inputs()),
        ("disturbance", linear::disturbances()),
        ("full_state", lin.full.states.clone()),
    ] {
        let (names, units) = signals(&list);
        d.set_item(format!("{key}_names"), names)?;
        d.set_item(format!("{key}_units"), units)?;
    }
    let eig: Vec<numpy::Complex64> = modes
        .iter()
        .map(|m| numpy::Complex64::new(m.eigenvalue.re, m.eigenvalue.im))
        .collect();
    d.set_item("eigenvalues", eig.into_pyarray(py))?;
    let hash = dfacs_io::output::model_hash();
    d.set_item("model_derive_sha256", hash.derive_sha256)?;
    d.set_item("model_ir_sha256", hash.ir_sha256)?;
    d.set_item("program_version", env!("CARGO_PKG_VERSION"))?;
    Ok(d)
}

/// f at one state: x (NX,), u (NU,), w (NW,), p (NP,) -> (NX,).
#[pyfunction]
fn rhs1<'py>(
    py: Python<'py>,
    t: f64,
    x: PyReadonlyArray1<'_, f64>,
    u: PyReadonlyArray1<'_, f64>,
    w: PyReadonlyArray1<'_, f64>,
    p: PyReadonlyArray1<'_, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let x = row::<NX>("x", x.as_slice()?)?;
    let u = row::<NU>("u", u.as_slice()?)?;
    let w = row::<NW>("w", w.as_slice()?)?;
    let p = row::<NP>("params", p.as_slice()?)?;
    let mut xdot = [0.0; NX];
    dfacs_generated::rhs(t, &x, &u, &w, &p, &mut xdot);
    Ok(PyArray1::from_slice(py, &xdot))
}

#[pymodule]
fn _dfacs(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sizes, m)?)?;
    m.add_function(wrap_pyfunction!(element_names, m)?)?;
    m.add_function(wrap_pyfunction!(signal_name, m)?)?;
    m.add_function(wrap_pyfunction!(params_flat, m)?)?;
    m.add_function(wrap_pyfunction!(params_json, m)?)?;
    m.add_function(wrap_pyfunction!(nominal_state, m)?)?;
    m.add_function(wrap_pyfunction!(rhs, m)?)?;
    m.add_function(wrap_pyfunction!(jacobians, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(linearize, m)?)?;
    m.add_function(wrap_pyfunction!(rhs1, m)?)?;
    Ok(())
}
