//! `dfacs linearize` end to end: the summary, the three files read back by
//! numpy and scipy (Python) and compared bit for bit with the model computed
//! here, a scenario's parameters, and one test per class of bad input.

use crate::common;

use std::path::Path;
use std::process::Command;

use common::assert_refusal;

use dfacs_analysis::linear::NR;
use dfacs_analysis::linear::discrete::zoh;
use dfacs_analysis::linear::reduction::reduced_blocks;
use dfacs_analysis::linear::{OperatingPoint, linearize};
use dfacs_core::layout::index;
use dfacs_core::params::Params;
use nalgebra::DMatrix;
use serde_json::Value;

/// Runs `dfacs linearize ARGS`; returns (exit code, stdout, stderr).
fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_dfacs"))
        .arg("linearize")
        .args(args)
        .output()
        .expect("dfacs runs");
    common::outcome(out)
}

fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary folder")
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("rows of numbers");
    let cols = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j])
}

fn vector(v: &Value) -> Vec<f64> {
    serde_json::from_value(v.clone()).expect("a list of numbers")
}

/// The default run: summary on stdout, the JSON holding exactly the model
/// the library computes here.
#[test]
fn writes_the_taiji_model_and_reports_it() {
    let dir = temp_dir();
    let out = dir.path().to_str().expect("utf-8 path");
    let (code, stdout, stderr) = run(&["--output", out]);
    assert_eq!(code, 0, "{stderr}");
    for needle in [
        "d(v_s_1)/dt = +1.032664e-6 m/s^2",
        "d(w_s_2)/dt",
        "S translation 100%",
        "S attitude 100%",
        "TM1 translation",
        "OA1 angle",
        "linear.json",
        "linear.npz",
        "linear.mat",
    ] {
        assert!(stdout.contains(needle), "{needle:?} in\n{stdout}");
    }
    let text = std::fs::read_to_string(dir.path().join("linear.json")).expect("json written");
    let json: Value = serde_json::from_str(&text).expect("valid json");
    let p = Params::taiji();
    let lin = linearize(&p, &OperatingPoint::nominal(&p, 0.0)).expect("linearises");
    let d = zoh(&lin.reduced, 0.1).expect("discretises");
    assert_eq!(matrix(&json["A"]), lin.reduced.a);
    assert_eq!(matrix(&json["B"]), lin.reduced.b);
    assert_eq!(matrix(&json["E"]), lin.reduced.e);
    assert_eq!(vector(&json["c"]), lin.reduced.c.as_slice());
    assert_eq!(matrix(&json["discrete"]["Ad"]), d.a);
    assert_eq!(matrix(&json["discrete"]["Bd"]), d.b);
    assert_eq!(matrix(&json["full"]["A"]), lin.full.a);
    assert_eq!(matrix(&json["full"]["T_pinv"]), lin.reduction.t_pinv);
    assert_eq!(vector(&json["operating_point"]["x"]), lin.point.x);
    let dth_s = lin
        .reduced
        .states
        .iter()
        .position(|s| s.name == "dth_s_1")
        .expect("dth_s");
    assert_eq!(json["states"][dth_s]["name"], "dth_s_1");
    assert_eq!(json["states"][dth_s]["unit"], "rad");
    let tau_1 = dfacs_core::layout::index::u::TAU_1;
    assert_eq!(json["inputs"][tau_1]["name"], "tau_1");
    assert_eq!(json["inputs"][tau_1]["unit"], "N m");
    assert_eq!(json["params"]["m_S"], 422.7);
    assert_eq!(json["modes"].as_array().map(Vec::len), Some(NR));
}

/// Python reads `.npz` with numpy and `.mat` with scipy.io.loadmat; every
/// matrix must equal the JSON's bit for bit (JSON numbers are printed so
/// that they read back to the same double); the names are the JSON's
/// (signal names, no '.'), as numpy text and as MATLAB cell arrays; all
/// three files carry the program version and the model's hash.
const READ_BACK: &str = r#"
import json, sys
import numpy as np, scipy.io as sio
d = sys.argv[1]
j = json.load(open(d + "/linear.json"))
z = np.load(d + "/linear.npz", allow_pickle=False)
m = sio.loadmat(d + "/linear.mat")
want = {
    "A": j["A"], "B": j["B"], "E": j["E"], "c": j["c"], "C": j["C"], "D": j["D"],
    "Ad": j["discrete"]["Ad"], "Bd": j["discrete"]["Bd"], "Ed": j["discrete"]["Ed"],
    "cd": j["discrete"]["cd"], "Ts": j["discrete"]["Ts"], "t0": j["operating_point"]["t"],
    "x0": j["operating_point"]["x"], "u0": j["operating_point"]["u"],
    "w0": j["operating_point"]["w"], "A_full": j["full"]["A"], "B_full": j["full"]["B"],
    "E_full": j["full"]["E"], "c_full": j["full"]["c"], "T": j["full"]["T"],
    "T_pinv": j["full"]["T_pinv"],
}
for k, v in want.items():
    w = np.array(v, dtype=np.float64)
    assert z[k].dtype == np.float64 and z[k].shape == w.shape, (k, z[k].shape, w.shape)
    assert np.array_equal(z[k], w), k
    mk = m[k]
    assert mk.dtype == np.float64, (k, mk.dtype)
    shape = w.shape if w.ndim == 2 else (w.size, 1)
    assert mk.shape == shape, (k, mk.shape, shape)
    assert np.array_equal(mk, w.reshape(shape)), k
assert np.array_equal(z["C"], np.eye(len(j["states"]))) and not z["D"].any()
cell = lambda key: [str(e[0]) if e.size else "" for e in m[key].ravel()]
for key, entries in [("state", j["states"]), ("output", j["outputs"]),
                     ("input", j["inputs"]), ("disturbance", j["disturbances"]),
                     ("full_state", j["full"]["states"])]:
    names = [e["name"] for e in entries]
    assert all("." not in n for n in names), key
    units = [e["unit"] for e in entries]
    assert list(z[key + "_names"]) == names, key
    assert list(z[key + "_units"]) == units, key
    assert cell(key + "_names") == names, key
    assert cell(key + "_units") == units, key
groups = list(z["input_group_names"])
assert cell("input_group_names") == groups
of = z["input_group_of"]
assert np.array_equal(m["input_group_of"].ravel(), of)
inputs = list(z["input_names"]) + list(z["disturbance_names"])
for g, name in enumerate(groups):
    members = [n for n, k in zip(inputs, of) if k == g + 1]
    assert members and all(n.startswith(name + "_") or n == name for n in members), name
model = j["generated_model"]
for key, value in [("program", "dfacs"), ("program_version", j["program_version"]),
                   ("model_derive_sha256", model["derive_sha256"]),
                   ("model_ir_sha256", model["ir_sha256"])]:
    assert str(z[key]) == value and str(m[key][0]) == value, (key, z[key], m[key])
assert j["program"] == "dfacs" and len(model["derive_sha256"]) == 64
print("ok", len(want), "arrays")
"#;

#[test]
fn numpy_and_scipy_read_the_files_back_exactly() {
    let have = Command::new("python3")
        .args(["-c", "import numpy, scipy.io"])
        .output();
    assert!(
        have.as_ref().is_ok_and(|o| o.status.success()),
        "this test needs python3 with numpy and scipy: \
         python3 -m pip install -r tests/requirements.txt ({:?})",
        have.map(|o| String::from_utf8_lossy(&o.stderr).into_owned())
    );
    let dir = temp_dir();
    let out = dir.path().to_str().expect("utf-8 path");
    let (code, _, stderr) = run(&["--output", out, "--t0", "86400", "--ts", "0.25"]);
    assert_eq!(code, 0, "{stderr}");
    let py = Command::new("python3")
        .args(["-c", READ_BACK, out])
        .output()
        .expect("python3 runs");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&py.stdout),
        String::from_utf8_lossy(&py.stderr),
    );
    assert!(py.status.success(), "python: {stdout}\n{stderr}");
    assert!(stdout.starts_with("ok 21 arrays"), "{stdout}");
    // And the JSON is the model at that t0 and Ts.
    let json: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("linear.json")).expect("json"),
    )
    .expect("valid json");
    let p = Params::taiji();
    let lin = linearize(&p, &OperatingPoint::nominal(&p, 86400.0)).expect("linearises");
    assert_eq!(matrix(&json["A"]), lin.reduced.a);
    assert_eq!(json["discrete"]["Ts"], 0.25);
    assert_eq!(
        matrix(&json["discrete"]["Bd"]),
        zoh(&lin.reduced, 0.25).expect("discretises").b
    );
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("scenario written");
    path.to_str().expect("utf-8 path").to_owned()
}

const SCENARIO_HEAD: &str = "name = \"test\"\nspan = 10.0\noutput_interval = 1.0\n";

#[test]
fn takes_the_parameters_of_a_scenario() {
    let dir = temp_dir();
    let scenario = write(
        dir.path(),
        "heavy.toml",
        &format!("{SCENARIO_HEAD}[params]\nm_S = 500.0\nassemblies = [{{}}, {{ k_p = 0.02 }}]\n"),
    );
    let out = dir.path().join("out");
    let (code, _, stderr) = run(&[&scenario, "--output", out.to_str().expect("utf-8")]);
    assert_eq!(code, 0, "{stderr}");
    let json: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("linear.json")).expect("json in the new folder"),
    )
    .expect("valid json");
    assert_eq!(json["params"]["m_S"], 500.0);
    assert_eq!(json["params"]["assemblies"][1]["k_p"], 0.02);
    // Thrust accelerates the spacecraft by F / m_S (SRF to FRF: S1 = -C1).
    let b = matrix(&json["B"]);
    let v_s = reduced_blocks()
        .into_iter()
        .find(|r| r.name == "v_s")
        .expect("v_s is a reduced block");
    assert_eq!(b[(v_s.range.start, index::u::F_T)], -1.0 / 500.0);
}

/// Asserts a refusal: the exit status, no output, one stderr line containing `needle`.
fn assert_refused(args: &[&str], status: i32, needle: &str) {
    assert_refusal(run(args), status, needle, &format!("{args:?}"));
}

#[test]
fn refuses_bad_input_with_a_clear_message() {
    let dir = temp_dir();
    let out = dir.path().to_str().expect("utf-8 path");
    let unknown = write(
        dir.path(),
        "unknown.toml",
        &format!("{SCENARIO_HEAD}[params]\nm_s = 1.0\n"),
    );
    assert_refused(&[&unknown, "--output", out], 2, "m_s");
    let negative = write(
        dir.path(),
        "negative.toml",
        &format!("{SCENARIO_HEAD}[params]\nm_M = -2.0\n"),
    );
    assert_refused(&[&negative, "--output", out], 2, "m_M");
    let singular = write(
        dir.path(),
        "singular.toml",
        &format!("{SCENARIO_HEAD}[params]\nJ_S = [[1.0, 0, 0], [0, 0, 0], [0, 0, 1.0]]\n"),
    );
    assert_refused(&[&singular, "--output", out], 2, "J_S");
    assert_refused(&["missing.toml", "--output", out], 2, "missing.toml");
    assert_refused(&["--ts", "0", "--output", out], 2, "--ts");
    assert_refused(&["--ts", "inf", "--output", out], 2, "--ts");
    assert_refused(&["--t0", "NaN", "--output", out], 2, "--t0");
    // A file where the folder should be: refused before the work (status 2).
    let file = write(dir.path(), "occupied", "");
    assert_refused(&["--output", &file], 2, "occupied");
    assert!(
        std::fs::read_dir(dir.path()).expect("listable").all(|e| !e
            .expect("entry")
            .file_name()
            .to_string_lossy()
            .contains("linear")),
        "nothing written for refused input"
    );
}
