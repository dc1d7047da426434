//! `dfacs._dfacs`: the native half of the `dfacs` Python package. It takes
//! and returns numpy arrays in the layouts of docs/model.md; the Python
//! half (`dfacs/__init__.py`) gives defaults, shapes and dicts. Errors are
//! `ValueError` with the messages of the `dfacs` command line.

use dfacs_analysis::control::flight::TelemetryLayout;
use dfacs_campaign::{Campaign, CampaignFolder, CampaignRun, Identity};
use dfacs_core::Kind;
use dfacs_core::blocks::signal_name as layout_signal_name;
use dfacs_core::layout::names;
use dfacs_core::model::Model;
use dfacs_core::params::Params;
use dfacs_core::simulate::History;
use dfacs_core::state::{NU, NW, NX, nominal};
use dfacs_files::{
    RequestError, RunFolder, Status, Table, npz_contents, rhs_fixed, rhs_quaternions, rhs_time,
};
use dfacs_generated::{NP, rhs_and_jacobians as fused};
use dfacs_run::{FlyOptions, Format, LinearModel, Prepared, Source};
use dfacs_scenario::{ParamsJson, ParamsOverride};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
};
use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A fixed-size row of `values`, named `field` in the error: the command
/// line's check.
fn row<const N: usize>(field: &'static str, values: &[f64]) -> PyResult<[f64; N]> {
    rhs_fixed(field, values).map_err(value_error)
}

create_exception!(
    _dfacs,
    QuaternionWarning,
    PyUserWarning,
    "A quaternion of x more than 1e-6 from unit length (the warning of `dfacs rhs`): \
     accepted, the model uses q / |q|. `warnings.filterwarnings(\"error\", \
     category=dfacs.QuaternionWarning)` refuses such states, \"ignore\" silences it."
);

/// The command line's checks of the time and each state's quaternions
/// (`dfacs rhs`): a quaternion the model cannot normalise is a
/// `ValueError`, one off unit length a `QuaternionWarning` with the
/// command line's message, raised at the caller of the package's function.
/// The rows of a batch are `x[k]`, one row alone `x`; a batch warns once
/// per block, at its first row off unit length, with the count of others.
fn check_states(py: Python<'_>, t: f64, xs: &[[f64; NX]]) -> PyResult<()> {
    rhs_time(t).map_err(value_error)?;
    // Per block: its first warning and the rows after it that warn too.
    let mut warned: Vec<(&str, String, usize)> = Vec::new();
    for (k, x) in xs.iter().enumerate() {
        let field = if xs.len() == 1 {
            "x".to_owned()
        } else {
            format!("x[{k}]")
        };
        for (block, warning) in rhs_quaternions(&field, x).map_err(value_error)? {
            match warned.iter_mut().find(|(b, ..)| *b == block) {
                Some((.., more)) => *more += 1,
                None => warned.push((block, warning, 0)),
            }
        }
    }
    for (_, warning, more) in warned {
        let message = match more {
            0 => warning,
            1 => format!("{warning} (and in 1 more row of the batch)"),
            n => format!("{warning} (and in {n} more rows of the batch)"),
        };
        let message = std::ffi::CString::new(message).map_err(value_error)?;
        // 2: the frame that called the package's function, not its own.
        PyErr::warn(py, &py.get_type::<QuaternionWarning>(), &message, 2)?;
    }
    Ok(())
}

/// The rows of a C-contiguous (N, M) array, borrowed, each checked as
/// `row`.
fn rows<'a, const M: usize>(
    field: &'static str,
    a: &'a PyReadonlyArray2<'_, f64>,
) -> PyResult<&'a [[f64; M]]> {
    let cols = a.as_array().ncols();
    if cols != M {
        return Err(value_error(RequestError::Length {
            field,
            expected: M,
            got: cols,
        }));
    }
    let (rows, _) = a.as_slice()?.as_chunks::<M>();
    for r in rows {
        row::<M>(field, r)?;
    }
    Ok(rows)
}

/// A new C-ordered (N, M) array of zeros.
fn output<'py, const M: usize>(py: Python<'py>, n: usize) -> Bound<'py, PyArray2<f64>> {
    PyArray2::zeros(py, (n, M), false)
}

/// The layout's sizes: (NX, NU, NW, NP).
#[pyfunction]
fn sizes() -> (usize, usize, usize, usize) {
    (NX, NU, NW, NP)
}

/// The signal names of `vector`'s entries ("x", "u", "w" or "p"): `F_T_1`,
/// the names of every file.
#[pyfunction]
fn signal_names(vector: &str) -> PyResult<Vec<String>> {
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
    Ok(dfacs_core::blocks::signal_names(list))
}

/// The one mapping from docs/model.md's element names to signal names
/// (`F_T.1` -> `F_T_1`); the identity on a signal name.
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

/// The rows of a batch call, checked and borrowed: x (N, NX), u and w one
/// row for every state or one each (`u(k)`, `w(k)`), and p (NP).
struct Batch<'a> {
    xs: &'a [[f64; NX]],
    us: &'a [[f64; NU]],
    ws: &'a [[f64; NW]],
    p: [f64; NP],
}

impl Batch<'_> {
    fn u(&self, k: usize) -> &[f64; NU] {
        &self.us[if self.us.len() == 1 { 0 } else { k }]
    }

    fn w(&self, k: usize) -> &[f64; NW] {
        &self.ws[if self.ws.len() == 1 { 0 } else { k }]
    }
}

fn batch<'a>(
    py: Python<'_>,
    t: f64,
    x: &'a PyReadonlyArray2<'_, f64>,
    u: &'a PyReadonlyArray2<'_, f64>,
    w: &'a PyReadonlyArray2<'_, f64>,
    p: &PyReadonlyArray1<'_, f64>,
) -> PyResult<Batch<'a>> {
    let (xs, us, ws) = (
        rows::<NX>("x", x)?,
        rows::<NU>("u", u)?,
        rows::<NW>("w", w)?,
    );
    let p = row::<NP>("params", p.as_slice()?)?;
    check_states(py, t, xs)?;
    for (field, n) in [("u", us.len()), ("w", ws.len())] {
        if n != 1 && n != xs.len() {
            return Err(value_error(format!(
                "{field}: one row for every state or one per state ({}), got {n}",
                xs.len()
            )));
        }
    }
    Ok(Batch { xs, us, ws, p })
}

/// A new array's write access (numpy's borrow check cannot refuse it).
fn writable<'py>(a: &Bound<'py, PyArray2<f64>>) -> PyResult<numpy::PyReadwriteArray2<'py, f64>> {
    a.try_readwrite()
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Runs `fill` over the rows of `out` without the GIL.
fn fill<const M: usize>(
    py: Python<'_>,
    out: &Bound<'_, PyArray2<f64>>,
    fill: impl Fn(usize, &mut [f64; M]) + Send + Sync,
) -> PyResult<()> {
    let mut out = writable(out)?;
    let (rows, _) = out.as_slice_mut()?.as_chunks_mut::<M>();
    py.detach(|| {
        for (k, row) in rows.iter_mut().enumerate() {
            fill(k, row);
        }
    });
    Ok(())
}

/// Three new (N, A), (N, B), (N, C) arrays, their k-th rows filled by
/// `fill(k, ...)` without the GIL.
fn fill3<'py, const A: usize, const B: usize, const C: usize>(
    py: Python<'py>,
    n: usize,
    fill: impl Fn(usize, &mut [f64; A], &mut [f64; B], &mut [f64; C]) + Send + Sync,
) -> PyResult<[Bound<'py, PyArray2<f64>>; 3]> {
    let arrays = [output::<A>(py, n), output::<B>(py, n), output::<C>(py, n)];
    let [a, b, c] = &arrays;
    let (mut a, mut b, mut c) = (writable(a)?, writable(b)?, writable(c)?);
    let (a, _) = a.as_slice_mut()?.as_chunks_mut::<A>();
    let (b, _) = b.as_slice_mut()?.as_chunks_mut::<B>();
    let (c, _) = c.as_slice_mut()?.as_chunks_mut::<C>();
    py.detach(|| {
        for (k, ((a, b), c)) in a.iter_mut().zip(b.iter_mut()).zip(c.iter_mut()).enumerate() {
            fill(k, a, b, c);
        }
    });
    Ok(arrays)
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
    let b = batch(py, t, &x, &u, &w, &p)?;
    let out = output::<NX>(py, b.xs.len());
    fill(py, &out, |k, xdot: &mut [f64; NX]| {
        dfacs_generated::rhs(t, &b.xs[k], b.u(k), b.w(k), &b.p, xdot);
    })?;
    Ok(out)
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
    let b = batch(py, t, &x, &u, &w, &p)?;
    let n = b.xs.len();
    let params = Params::from_flat(&b.p);
    let [jx, ju, jw] = fill3(
        py,
        n,
        |k, jx: &mut [f64; NX * NX], ju: &mut [f64; NX * NU], jw: &mut [f64; NX * NW]| {
            let jac = Model::Generated.jacobians(t, &b.xs[k], b.u(k), b.w(k), &params);
            // Row-major: the transpose's column-major storage.
            jx.copy_from_slice(jac.x.transpose().as_slice());
            ju.copy_from_slice(jac.u.transpose().as_slice());
            jw.copy_from_slice(jac.w.transpose().as_slice());
        },
    )?;
    let shape = |a: Bound<'py, PyArray2<f64>>, c: usize| a.reshape([n, NX, c]);
    Ok((shape(jx, NX)?, shape(ju, NU)?, shape(jw, NW)?))
}

/// The compressed-column patterns of df/dx, df/du and df/dw: for each,
/// the column pointers (ncols + 1) and the row indices (nnz), the layout of
/// `scipy.sparse.csc_matrix((values, indices, indptr))`.
#[pyfunction]
fn jacobian_patterns() -> [(Vec<usize>, Vec<usize>); 3] {
    [
        (fused::JAC_X_COLIND.to_vec(), fused::JAC_X_ROW.to_vec()),
        (fused::JAC_U_COLIND.to_vec(), fused::JAC_U_ROW.to_vec()),
        (fused::JAC_W_COLIND.to_vec(), fused::JAC_W_ROW.to_vec()),
    ]
}

/// The structural nonzeros of df/dx, df/du, df/dw at each row, in the
/// order of `jacobian_patterns` (the fused generated function, one pass):
/// (N, nnz) each.
#[pyfunction]
fn jacobian_values<'py>(
    py: Python<'py>,
    t: f64,
    x: PyReadonlyArray2<'_, f64>,
    u: PyReadonlyArray2<'_, f64>,
    w: PyReadonlyArray2<'_, f64>,
    p: PyReadonlyArray1<'_, f64>,
) -> PyResult<[Bound<'py, PyArray2<f64>>; 3]> {
    let b = batch(py, t, &x, &u, &w, &p)?;
    let n = b.xs.len();
    fill3(py, n, |k, jx, ju, jw| {
        let mut xdot = [0.0; NX];
        fused::rhs_and_jacobians(t, &b.xs[k], b.u(k), b.w(k), &b.p, &mut xdot, jx, ju, jw);
    })
}

/// What a run gives back to Python: plain data, made without the GIL.
struct Run {
    history: History,
    /// What a flown controller's telemetry holds, where the run flew one.
    telemetry: Option<TelemetryLayout>,
    status: Status,
    /// `run.json`'s record, as JSON.
    metadata: String,
    /// The verdict ([`dfacs_run::Verdict::to_json`]), as JSON.
    verdict: String,
    summary: String,
    warnings: Vec<String>,
}

/// The door `run.json` records.
const DOOR: &str = "dfacs.simulate (Python)";

/// Reads, resolves, flies and judges a scenario, and writes its run folder
/// into `output` where given (created before the run): all without the
/// GIL, through the run library as `dfacs simulate`.
fn run_scenario(
    source: &Source<'_>,
    output: Option<&str>,
    stop: &AtomicBool,
) -> Result<Run, dfacs_run::Error> {
    let ready = Prepared::new(source)?;
    let folder = output
        .map(|dir| RunFolder::create(std::path::Path::new(dir)))
        .transpose()
        .map_err(|e| dfacs_run::Error::of(&e))?;
    let flown = ready.fly(FlyOptions {
        progress: &mut |_| {},
        stop,
        per_sample: false,
    });
    let verdict = flown.judge();
    if let Some(folder) = folder {
        // The run's own failure is the result's status, as without a folder.
        flown.write(&verdict, folder, DOOR, false)?;
    }
    let json = |e: serde_json::Error| dfacs_run::Error::failed(e.to_string());
    let metadata = serde_json::to_string(&flown.record(&verdict, DOOR)).map_err(json)?;
    let verdict_json = verdict.to_json(&flown).map_err(json)?.to_string();
    let summary = flown.summary(&verdict, output.map(std::path::Path::new));
    Ok(Run {
        status: verdict.status.clone(),
        warnings: verdict.warnings.clone(),
        verdict: verdict_json,
        summary,
        metadata,
        telemetry: flown.flown.map(|f| f.telemetry),
        history: flown.outcome.history,
    })
}

/// The rows of `rows` as an (N, M) array.
fn table<'py, const M: usize>(
    py: Python<'py>,
    rows: &[[f64; M]],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    numpy::ndarray::Array2::from_shape_vec((rows.len(), M), rows.concat())
        .map(|a| a.into_pyarray(py))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// `work(stop)` on a thread of its own, the GIL released, while this
/// thread asks for signals every 50 ms and sets `stop` on an exception
/// (Ctrl-C's KeyboardInterrupt): CPython runs signal handlers on its main
/// thread alone, so a long computation here would hear none. `None` where
/// `work` panicked.
fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> T + Send) -> Option<T> {
    let stop = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let (stop, caller) = (&stop, std::thread::current());
        let running = scope.spawn(move || {
            let done = work(stop);
            caller.unpark();
            done
        });
        while !running.is_finished() {
            py.detach(|| std::thread::park_timeout(Duration::from_millis(50)));
            if py.check_signals().is_err() {
                stop.store(true, Ordering::SeqCst);
            }
        }
        running.join().ok()
    })
}

/// Runs a scenario: TOML text (`source` "toml"), the JSON of a dict
/// ("json") or the TOML file at path `text` ("path"); `origin` names it in
/// errors; with `output`, writes its run folder there as `dfacs simulate`
/// does. Returns a dict: `t` (N,), `x` (N, NX), `u` (N, NU), `w` (N, NW)
/// at the output rows; where the scenario flies a `[controller]`, its `y`,
/// `u_command`, `xc` and `saturated` (N, k) with `NAME_names`, as
/// `history.npz`; `status` ("complete", or "failed: why"), the `warnings`,
/// the `metadata` JSON (`run.json`'s record), the `verdict` JSON and the
/// `summary`. The GIL is released while it runs; a signal handler's
/// exception (Ctrl-C's KeyboardInterrupt) stops it after its step and
/// raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (text, origin, source, output=None))]
fn simulate<'py>(
    py: Python<'py>,
    text: &str,
    origin: &str,
    source: &str,
    output: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let here = std::path::Path::new("");
    let scenario = match source {
        "toml" | "json" => Source::Text {
            text,
            format: if source == "toml" {
                Format::Toml
            } else {
                Format::Json
            },
            origin,
            folder: here,
        },
        "path" => Source::File(std::path::Path::new(text)),
        other => {
            return Err(value_error(format!(
                "source: expected toml, json or path, got `{}`",
                dfacs_core::error::Echo(other)
            )));
        }
    };
    let run = interruptible(py, |stop| run_scenario(&scenario, output, stop))
        .unwrap_or_else(|| Err(dfacs_run::Error::failed("the run ended without a result")));
    let run = match run {
        Ok(run) => run,
        Err(e) => {
            return Err(match e.kind {
                Kind::Interrupted => PyKeyboardInterrupt::new_err(e.message),
                Kind::Input => value_error(e.message),
                Kind::Failure => PyRuntimeError::new_err(e.message),
            });
        }
    };
    if let Status::Interrupted(why) = &run.status {
        return Err(PyKeyboardInterrupt::new_err(format!("the run was {why}")));
    }
    let dict = PyDict::new(py);
    let h = &run.history;
    dict.set_item("t", h.t.clone().into_pyarray(py))?;
    dict.set_item("x", table(py, &h.x)?)?;
    dict.set_item("u", table(py, &h.u)?)?;
    dict.set_item("w", table(py, &h.w)?)?;
    // A flown controller's signals, as history.npz holds them.
    if let Some(layout) = &run.telemetry {
        let rows = h.t.len();
        for (key, signals, values) in Table::new(h, Some(layout)).arrays() {
            if ["x", "u", "w"].contains(&key) {
                continue;
            }
            let cols = signals.len();
            let array = numpy::ndarray::Array2::from_shape_vec((rows, cols), values)
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            dict.set_item(key, array.into_pyarray(py))?;
            let names: Vec<String> = signals.into_iter().map(|s| s.name).collect();
            dict.set_item(format!("{key}_names"), names)?;
        }
    }
    let status = match &run.status {
        Status::Complete => "complete".to_owned(),
        Status::Failed(why) | Status::Interrupted(why) => format!("failed: {why}"),
    };
    dict.set_item("status", status)?;
    dict.set_item("warnings", run.warnings)?;
    dict.set_item("metadata", run.metadata)?;
    dict.set_item("verdict", run.verdict)?;
    dict.set_item("summary", run.summary)?;
    Ok(dict)
}

/// The linear model at the nominal operating point at time `t0` with its
/// zero-order-hold form at `ts` (docs/linear-models.md): of the scenario
/// `scenario` (TOML text, `source` "toml", or a file, "path"; its
/// `[design.params]` with `design`), with its sensors as `C` and their
/// delays, or of parameters `p`. Returns what `linear.npz` holds, under
/// its names, and the eigenvalues.
#[pyfunction]
#[pyo3(signature = (p, t0, ts, scenario=None, source="toml", design=false))]
fn linearize<'py>(
    py: Python<'py>,
    p: PyReadonlyArray1<'_, f64>,
    t0: f64,
    ts: f64,
    scenario: Option<&str>,
    source: &str,
    design: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let flat = row::<NP>("params", p.as_slice()?)?;
    let params = Params::from_flat(&flat);
    let model = match (scenario, source) {
        (None, _) => LinearModel::of_params(&params, t0, ts),
        (Some(path), "path") => {
            LinearModel::of_scenario(&Source::File(std::path::Path::new(path)), design, t0, ts)
        }
        (Some(text), "toml") => {
            let source = Source::Text {
                text,
                format: Format::Toml,
                origin: "scenario",
                folder: std::path::Path::new(""),
            };
            LinearModel::of_scenario(&source, design, t0, ts)
        }
        (Some(_), other) => {
            return Err(value_error(format!(
                "source: expected toml or path, got `{}`",
                dfacs_core::error::Echo(other)
            )));
        }
    }
    .map_err(|e| match e.kind {
        Kind::Input => value_error(e.message),
        _ => PyRuntimeError::new_err(e.message),
    })?;
    let contents = npz_contents(&model.linearization, &model.discrete, &model.sensing);
    let d = PyDict::new(py);
    for (name, shape, data) in contents.arrays {
        let shape: Vec<usize> = shape.iter().map(|&n| n as usize).collect();
        let array = numpy::ndarray::ArrayD::from_shape_vec(shape, data)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        d.set_item(name, array.into_pyarray(py))?;
    }
    for (name, values) in contents.names {
        d.set_item(name, values)?;
    }
    for (name, value) in contents.provenance {
        d.set_item(name, value)?;
    }
    let eig: Vec<numpy::Complex64> = model
        .modes
        .iter()
        .map(|m| numpy::Complex64::new(m.eigenvalue.re, m.eigenvalue.im))
        .collect();
    d.set_item("eigenvalues", eig.into_pyarray(py))?;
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
    check_states(py, t, std::slice::from_ref(&x))?;
    let mut xdot = [0.0; NX];
    dfacs_generated::rhs(t, &x, &u, &w, &p, &mut xdot);
    Ok(PyArray1::from_slice(py, &xdot))
}

/// A campaign's run `index`, flown here (the GIL released), as the JSON
/// text of its record (what `dfacs campaign run` writes to
/// `runs/NNNNNN.json`); the campaign file at `path` is read and checked
/// first. Ctrl-C stops the run after its step and raises
/// KeyboardInterrupt.
#[pyfunction]
fn campaign_run(py: Python<'_>, path: &str, index: u64) -> PyResult<String> {
    let campaign = Campaign::load(std::path::Path::new(path)).map_err(value_error)?;
    if index >= campaign.runs {
        return Err(value_error(format!(
            "index {index}: the campaign has runs 0 to {}",
            campaign.runs - 1
        )));
    }
    let run = interruptible(py, |stop| campaign.fly(index, stop))
        .ok_or_else(|| PyRuntimeError::new_err("the run ended without a result"))?
        .ok_or_else(|| PyKeyboardInterrupt::new_err(format!("run {index} was interrupted")))?;
    serde_json::to_string(&run).map_err(value_error)
}

/// Takes the campaign folder `output` for the campaign at `path` (new or
/// empty, or with `resume` one it started) and returns the indices of
/// its runs not yet finished.
#[pyfunction]
fn campaign_pending(path: &str, output: &str, resume: bool) -> PyResult<Vec<u64>> {
    let campaign = Campaign::load(std::path::Path::new(path)).map_err(value_error)?;
    let folder = CampaignFolder::open(
        std::path::Path::new(output),
        Identity::of(&campaign, None, None),
        resume,
    )
    .map_err(value_error)?;
    Ok(folder.pending())
}

/// Writes one run's record (`campaign_run`'s text) into the campaign
/// folder `output` (`campaign_pending` took it).
#[pyfunction]
fn campaign_record(output: &str, record: &str) -> PyResult<()> {
    let run: CampaignRun = serde_json::from_str(record).map_err(value_error)?;
    CampaignFolder::reopen(std::path::Path::new(output))
        .and_then(|folder| folder.record(&run))
        .map_err(value_error)
}

/// Writes `output`'s summary (every run being in); returns its lines.
#[pyfunction]
fn campaign_summarise(output: &str) -> PyResult<String> {
    let folder = CampaignFolder::reopen(std::path::Path::new(output)).map_err(value_error)?;
    if let Some(i) = folder.pending().first() {
        return Err(value_error(format!("run {i} of {output} is not finished")));
    }
    folder.summarise().map_err(value_error)
}

#[pymodule]
fn _dfacs(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("QuaternionWarning", m.py().get_type::<QuaternionWarning>())?;
    m.add_function(wrap_pyfunction!(sizes, m)?)?;
    m.add_function(wrap_pyfunction!(signal_names, m)?)?;
    m.add_function(wrap_pyfunction!(signal_name, m)?)?;
    m.add_function(wrap_pyfunction!(params_flat, m)?)?;
    m.add_function(wrap_pyfunction!(params_json, m)?)?;
    m.add_function(wrap_pyfunction!(nominal_state, m)?)?;
    m.add_function(wrap_pyfunction!(rhs, m)?)?;
    m.add_function(wrap_pyfunction!(jacobians, m)?)?;
    m.add_function(wrap_pyfunction!(jacobian_patterns, m)?)?;
    m.add_function(wrap_pyfunction!(jacobian_values, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(linearize, m)?)?;
    m.add_function(wrap_pyfunction!(rhs1, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_run, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_pending, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_record, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_summarise, m)?)?;
    Ok(())
}
