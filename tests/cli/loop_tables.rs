//! Every bad value of the closed-loop tables (`[[sensor]]`, `[controller]`,
//! `[design]`, `[requirement]`) is refused by `dfacs scenario --check` with
//! exit status 2 and the field named, before any run.

use std::path::Path;
use std::process::Command;

use crate::common;

use common::closed_loop_with;

const DFACS: &str = env!("CARGO_BIN_EXE_dfacs");
const SHIPPED: &str = include_str!("../../scenarios/taiji-closed-loop.toml");

/// (what the shipped text has, what it is replaced by, the field named).
const CASES: &[(&str, &str, &str)] = &[
    (
        "reads = [\"r_M1_1\"]",
        "reads = [\"r_M9_1\"]",
        "sensor[0].reads[0]",
    ),
    (
        "reads = [\"r_M1_1\"]",
        "reads = [\"v_M1_1\"]",
        "sensor[0].reads",
    ),
    (
        "reads = [\"r_M1_1\"]",
        "reads = [\"r_M1_2\"]",
        "sensor[1].reads",
    ),
    ("reads = [\"r_M1_1\"]", "reads = []", "sensor[0].reads"),
    ("asd = 1e-11", "asd = -1e-11", "sensor[0].asd"),
    ("asd = 1e-11", "asd = [1e-11, 1e-11]", "sensor[0].asd"),
    (
        "asd = 1e-11",
        "asd_table = [[1e-3, 1e-11], [1e-4, 1e-12]]",
        "sensor[0].asd_table",
    ),
    (
        "asd = 1e-11",
        "asd_table = [[1e-3, 1e-11], [6.0, 1e-12]]",
        "sensor[0].asd_table",
    ),
    (
        "asd = 1e-11",
        "asd = 1e-11\nasd_table = [[1e-3, 1e-11]]",
        "sensor[0].asd",
    ),
    (
        "asd = 1e-11",
        "asd = 1e-11\nsample_period = 0.15",
        "sensor[0].sample_period",
    ),
    (
        "asd = 1e-11",
        "asd = 1e-11\ndelay = 1000",
        "sensor[0].delay",
    ),
    ("asd = 1e-11", "asd = 1e-11\nspam = 1", "sensor[0]"),
    (
        "computation_delay = 1",
        "computation_delay = 1000",
        "controller.computation_delay",
    ),
    ("type = \"lqg\"", "type = \"pid\"", "controller.type"),
    (
        "type = \"lqg\"",
        "type = \"lqg\"\nfile = \"c.npz\"",
        "controller.file",
    ),
    (
        "estimator_ratio = 3.0",
        "estimator_ratio = -3.0",
        "controller.estimator_ratio",
    ),
    (
        "type = \"lqg\"",
        "type = \"state-space\"",
        "controller.sample_period",
    ),
    (
        "band = [1e-4, 3e-2]",
        "band = [3e-2, 1e-4]",
        "requirement.band",
    ),
    ("level = 3e-15", "level = 0.0", "requirement.level"),
    ("alpha = 0.05", "alpha = 1.5", "requirement.alpha"),
    (
        "test_masses = [1]",
        "test_masses = [3]",
        "requirement.test_masses[0]",
    ),
    ("axes = [\"x\"]", "axes = [\"w\"]", "requirement.axes[0]"),
    (
        "axes = [\"x\"]",
        "axes = [\"x\", \"x\"]",
        "requirement.axes",
    ),
    (
        "[requirement]",
        "[design.params]\nm_s = -1.0\n\n[requirement]",
        "design.params",
    ),
];

/// `dfacs scenario --check` on `path`: refused with exit status 2; its
/// stderr. `case` says which in a failure.
fn refused(path: &Path, case: &str) -> String {
    let out = Command::new(DFACS)
        .args(["scenario", "--check"])
        .arg(path)
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{case}: {stderr}");
    stderr
}

/// The closed-loop tables without a `[controller]` are refused, named.
#[test]
fn loop_tables_without_a_controller_are_refused() {
    let default = include_str!("../../scenarios/taiji-default.toml");
    let dir = tempfile::tempdir().expect("a temporary folder");
    for (k, (table, field)) in [
        ("[[sensor]]\nname = \"s\"\nreads = [\"r_M1_1\"]\n", "sensor"),
        ("[design.params]\nm_S = 400.0\n", "design"),
        ("[requirement]\nband = [1e-4, 3e-2]\nlevel = 3e-15\ntest_masses = [1]\naxes = [\"x\"]\n", "requirement"),
    ]
    .iter()
    .enumerate()
    {
        let path = dir.path().join(format!("s{k}.toml"));
        std::fs::write(&path, format!("{default}\n{table}")).expect("writes");
        let stderr = refused(&path, field);
        assert!(stderr.contains(&format!(": {field}: ")), "{field}: {stderr}");
    }
}

#[test]
fn every_bad_value_is_refused_with_its_field() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    for (k, (from, to, field)) in CASES.iter().enumerate() {
        assert!(
            SHIPPED.contains(from),
            "case {k}: the shipped text has {from}"
        );
        let path = dir.path().join(format!("case{k}.toml"));
        std::fs::write(&path, SHIPPED.replacen(from, to, 1)).expect("writes");
        let stderr = refused(&path, &format!("case {k} ({to})"));
        assert!(
            stderr.contains(field),
            "case {k} ({to}) names {field}: {stderr}"
        );
    }
}

/// A state-space controller file that does not fit is refused, its
/// variable named.
#[test]
fn a_bad_controller_file_is_refused_with_its_variable() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let controller = r#"{"Ac": [[0.5]], "Bc": [[1.0, 2.0]], "Cc": [[1.0]], "Dc": [[0.0]],
        "Ts": 0.1, "input_names": ["r_M1_1"], "output_names": ["F_T_1"]}"#;
    std::fs::write(dir.path().join("c.json"), controller).expect("writes");
    let text = closed_loop_with(
        "[controller]\ntype = \"state-space\"\nfile = \"c.json\"",
        86400.0,
    );
    let path = dir.path().join("s.toml");
    std::fs::write(&path, text).expect("writes");
    let stderr = refused(&path, "controller.file");
    assert!(stderr.contains("controller.file: Bc"), "{stderr}");
}

/// `--per-sample` beyond `limits.per_sample_bytes` is refused before the
/// run folder is made; within it, `samples.npz` holds every control sample,
/// and its telemetry at an output time is the history's there.
#[test]
fn the_per_sample_log_is_bounded_and_agrees_with_the_history() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let day = dir.path().join("day.toml");
    std::fs::write(&day, SHIPPED).expect("writes");
    let refused = Command::new(DFACS)
        .args(["simulate", "--per-sample", "-q", "-o"])
        .arg(dir.path().join("day"))
        .arg(&day)
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("limits.per_sample_bytes"), "{stderr}");
    assert!(
        !dir.path().join("day").exists(),
        "no folder for a refused run"
    );

    let short = dir.path().join("short.toml");
    std::fs::write(&short, SHIPPED.replace("span = 86400.0", "span = 30.0")).expect("writes");
    let out = dir.path().join("short");
    let run = Command::new(DFACS)
        .args(["simulate", "--per-sample", "-q", "-o"])
        .arg(&out)
        .arg(&short)
        .output()
        .expect("runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let read = |file: &str, name: &str| -> (Vec<u64>, Vec<f64>) {
        let archive = std::fs::File::open(out.join(file)).expect("opens");
        let mut zip = zip::ZipArchive::new(archive).expect("a zip");
        let entry = zip.by_name(&format!("{name}.npy")).expect("the array");
        let npy = npyz::NpyFile::new(entry).expect("an npy");
        (npy.shape().to_vec(), npy.into_vec::<f64>().expect("f64"))
    };
    let (t_shape, t) = read("samples.npz", "t");
    assert_eq!(t_shape, [300], "30 s at 10 Hz");
    let (y_shape, y) = read("samples.npz", "y");
    let (row_t_shape, row_t) = read("history.npz", "t");
    let (_, row_y) = read("history.npz", "y");
    let m = y_shape[1] as usize;
    // Output rows every 10 s: samples 0, 100, 200 (the span's end starts none).
    for (row, time) in row_t.iter().enumerate().take(row_t_shape[0] as usize - 1) {
        let k = t.iter().position(|s| s == time).expect("a sample there");
        assert_eq!(
            row_y[row * m..(row + 1) * m],
            y[k * m..(k + 1) * m],
            "t = {time}"
        );
    }
}

/// `--fail-on-violation`: a complete run that breaks its requirement exits
/// with status 3 and still writes compliance.json.
#[test]
fn a_violation_exits_with_status_3() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    // A star tracker's attitude noise through the spacecraft-attitude loop
    // fails TM1 x by about ten times.
    let text = SHIPPED
        .replace(
            "asd = 1e-8                    # [rad/sqrt(Hz)]\n\n[[sensor]]\nname = \"OA",
            "asd = 5e-6\n\n[[sensor]]\nname = \"OA",
        )
        .replace("span = 86400.0", "span = 3000.0");
    assert!(
        text.contains("asd = 5e-6"),
        "the DWS sensor became a star tracker"
    );
    let path = dir.path().join("s.toml");
    std::fs::write(&path, text).expect("writes");
    let out = dir.path().join("run");
    let run = Command::new(DFACS)
        .args(["simulate", "--fail-on-violation", "-q", "-o"])
        .arg(&out)
        .arg(&path)
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(3), "{stderr}");
    let compliance: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("compliance.json")).expect("compliance.json"),
    )
    .expect("JSON");
    assert_eq!(compliance["pass"], false);
    assert!(
        compliance["axes"][0]["worst_ratio"]
            .as_f64()
            .expect("a ratio")
            > 3.0
    );
}
