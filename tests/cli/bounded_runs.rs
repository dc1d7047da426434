//! Issue 28, the run library's share, end to end: no discretisation or
//! post-run analysis without a bound (rule 1), a static-gain controller
//! flies and is analysed (rule 2), and nothing in a run folder is silently
//! partial or unjudged (rule 3). Each reproducer runs under a deadline, so
//! that a hang is a failed test rather than a hung CI.

use std::fs;
use std::path::Path;
use std::process::Output;
use std::time::Duration;

use crate::common::{self, closed_loop_with, path, python};
use crate::hostile::{finish, spawn, wait_for_folder};

/// `dfacs ARGS` given `seconds`: its output, or a failure naming the hang
/// (the child is killed first).
fn dfacs_within(args: &[&str], seconds: u64) -> Output {
    finish(
        spawn(args),
        Duration::from_secs(seconds),
        &format!("dfacs {args:?}"),
    )
}

/// A refusal: exit 2 within the deadline, one line naming `needles`.
fn assert_refused_naming(out: Output, needles: &[&str], what: &str) {
    let (code, _, stderr) = common::outcome(out);
    assert_eq!(code, 2, "{what}: {stderr}");
    assert!(!stderr.contains("panicked"), "{what}: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "{what}: {stderr:?} should name {n:?}");
    }
}

/// The shipped closed-loop scenario (its LQG), over `span` seconds.
fn shipped_closed_loop(span: f64) -> String {
    include_str!("../../scenarios/taiji-closed-loop.toml")
        .replace("span = 86400.0", &format!("span = {span:?}"))
}

/// A scenario file `name` in `dir` holding `text`.
fn scenario(dir: &Path, name: &str, text: &str) -> String {
    let file = dir.join(name);
    fs::write(&file, text).expect("written");
    path(&file).to_owned()
}

/// Rule 1: `dfacs linearize --ts 1e40` hung in the matrix exponential
/// (its squaring count overflowed); the sample time is refused before any
/// work, naming `--ts` and the bound.
#[test]
fn a_sample_time_past_the_exponential_bound_is_refused_at_linearize() {
    let out = dfacs_within(&["linearize", "--ts", "1e40", "-o", "/nonexistent/x"], 30);
    assert_refused_naming(out, &["--ts", "1e40 s", "bound 1e9"], "--ts 1e40");
}

/// Rule 1: a flexure damping of 1e50 in `[params]` made every door that
/// discretises hang (linearize, the LQG's design, a campaign's runs):
/// refused before any work, naming the sample time, the model's rate, and
/// the state whose column sets it.
#[test]
fn a_parameter_past_the_exponential_bound_is_refused_at_every_door() {
    let dir = tempfile::tempdir().expect("temp dir");
    let params = "\n[params]\nassemblies = [{ c_p = 1e50 }, {}]\n";
    let open = scenario(
        dir.path(),
        "open.toml",
        &format!("name = \"p\"\nspan = 10.0\noutput_interval = 1.0\n{params}"),
    );
    let out = dfacs_within(&["linearize", &open, "-o", path(&dir.path().join("l"))], 30);
    assert_refused_naming(
        out,
        &["--ts", "bound 1e9", "params.assemblies[0].c_p = 1e50"],
        "linearize c_p",
    );
    let lqg = scenario(
        dir.path(),
        "lqg.toml",
        &format!("{}{params}", shipped_closed_loop(20.0)),
    );
    for args in [
        vec!["scenario", "--check", &lqg],
        vec!["simulate", "-q", "-o", path(&dir.path().join("run")), &lqg],
    ] {
        let out = dfacs_within(&args, 30);
        assert_refused_naming(
            out,
            &[
                "controller.sample_period",
                "bound 1e9",
                "params.assemblies[0].c_p",
            ],
            "LQG c_p",
        );
    }
    assert!(
        !dir.path().join("run").exists(),
        "refused before the folder"
    );
}

/// Writes the controller file `name` (an `.npz`) into `dir` from the
/// Python expression `variables` (a dict of numpy arrays).
fn controller_file(dir: &Path, name: &str, variables: &str) {
    let script = format!(
        "import sys, numpy as np\nd = sys.stdin.read().strip()\n\
         np.savez(d + '/{name}', **{variables})\n"
    );
    python(&script, path(dir));
}

/// Rule 1: `Ts = 1e40` in a controller file hung the sampled plant's
/// exponential before the run; refused naming `controller.Ts`.
#[test]
fn a_controller_files_sample_time_past_the_bound_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    controller_file(
        dir.path(),
        "slow.npz",
        "dict(Ac=np.zeros((0, 0)), Bc=np.zeros((0, 1)), Cc=np.zeros((1, 0)), \
         Dc=np.zeros((1, 1)), Ts=1e40, input_names=np.array(['r_M1_1']), \
         output_names=np.array(['F_T_1']))",
    );
    let file = scenario(
        dir.path(),
        "slow.toml",
        &closed_loop_with(
            "[controller]\ntype = \"state-space\"\nfile = \"slow.npz\"\n",
            20.0,
        ),
    );
    let out = dfacs_within(&["scenario", "--check", &file], 30);
    assert_refused_naming(out, &["controller.Ts", "bound 1e9"], "Ts = 1e40");
}

/// A static gain from `r_M1_1` to `F_T_1` (no states: `Ac` 0 x 0),
/// written as `gain.npz` into `dir`.
fn static_gain(dir: &Path) {
    controller_file(
        dir,
        "gain.npz",
        "dict(Ac=np.zeros((0, 0)), Bc=np.zeros((0, 1)), Cc=np.zeros((1, 0)), \
         Dc=np.array([[-1e-6]]), Ts=0.1, input_names=np.array(['r_M1_1']), \
         output_names=np.array(['F_T_1']))",
    );
}

/// The scenario flying `gain.npz` over `span` seconds, with `extra` TOML
/// appended.
fn static_gain_scenario(dir: &Path, span: f64, extra: &str) -> String {
    let text = closed_loop_with(
        "[controller]\ntype = \"state-space\"\nfile = \"gain.npz\"\n",
        span,
    );
    scenario(dir, "gain.toml", &format!("{text}\n{extra}"))
}

/// Rule 2: a controller with no states (a static gain, legitimate)
/// panicked in the loop analysis after its run and left the folder
/// INCOMPLETE; it flies and is analysed: its closed-loop poles (the
/// plant's with the gain) and its loop's margins are in controller.json.
#[test]
fn a_static_gain_flies_and_is_analysed() {
    let dir = tempfile::tempdir().expect("temp dir");
    static_gain(dir.path());
    let file = static_gain_scenario(dir.path(), 20.0, "");
    let run = dir.path().join("run");
    let out = dfacs_within(&["simulate", "-q", "-o", path(&run), &file], 120);
    let (code, _, stderr) = common::outcome(out);
    assert_eq!(code, 0, "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!run.join("INCOMPLETE").exists(), "{stderr}");
    let record: serde_json::Value = serde_json::from_str(
        &fs::read_to_string(run.join("controller.json")).expect("controller.json"),
    )
    .expect("JSON");
    let flown = &record["flown"];
    let poles = flown["closed_loop_poles"].as_array().expect("poles");
    assert!(!poles.is_empty(), "{flown}");
    let margins = flown["margins"].as_array().expect("margins");
    assert_eq!(margins.len(), 1, "{flown}");
    assert_eq!(margins[0]["input"], "F_T_1", "{flown}");
    assert!(run.join("loops.npz").exists());
    let run_json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(run.join("run.json")).expect("run.json"))
            .expect("JSON");
    assert!(
        run_json["loop"]["verdict"].is_string(),
        "{}",
        run_json["loop"]
    );
    assert_ne!(
        run_json["loop"]["verdict"], "not-analysed",
        "{}",
        run_json["loop"]
    );
}

/// Rule 3: a requirement band the run cannot resolve (the shipped
/// 0.1-30 mHz band, a 20 s run resolving from about 1.5 Hz) was silently
/// not judged: no warning, and `--fail-on-violation` exited 0. It is said
/// (a warning naming the band and what the run resolves, also in
/// run.json), and `--fail-on-violation` fails on it.
#[test]
fn a_band_the_run_cannot_resolve_is_said_and_fails_on_violation() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = scenario(dir.path(), "short.toml", &shipped_closed_loop(20.0));
    let run = dir.path().join("run");
    let out = dfacs_within(
        &[
            "simulate",
            "-q",
            "--fail-on-violation",
            "-o",
            path(&run),
            &file,
        ],
        120,
    );
    let (code, _, stderr) = common::outcome(out);
    assert_eq!(code, 3, "{stderr}");
    for needle in [
        "the requirement is not judged",
        "0.0001 to 0.03 Hz",
        "the run resolves",
    ] {
        assert!(stderr.contains(needle), "{stderr:?} should say {needle:?}");
    }
    let record: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(run.join("run.json")).expect("run.json"))
            .expect("JSON");
    let warnings = record["warnings"].to_string();
    assert!(warnings.contains("not judged"), "{warnings}");
}

/// Rule 1: the loop analysis after a run grows as the cube of the loop's
/// states: a sensor delay of 100 samples took 307 s after a 300 s
/// flight. The loop's size is bounded in `[limits]`, checked before the
/// run, the message saying the cost.
#[test]
fn a_loop_past_its_limits_is_refused_before_the_run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let delayed = shipped_closed_loop(20.0).replacen(
        "reads = [\"r_M1_1\"]\n",
        "reads = [\"r_M1_1\"]\ndelay = 100\n",
        1,
    );
    let file = scenario(dir.path(), "delayed.toml", &delayed);
    let run = dir.path().join("run");
    let out = dfacs_within(&["simulate", "-q", "-o", path(&run), &file], 60);
    assert_refused_naming(
        out,
        &["limits.delay_stages", "operations", "frequencies"],
        "delay 100",
    );
    assert!(!run.exists(), "refused before the folder");
    static_gain(dir.path());
    let states = "dict(Ac=0.5 * np.eye(400), Bc=np.ones((400, 1)), Cc=np.ones((1, 400)), \
                  Dc=np.zeros((1, 1)), Ts=0.1, input_names=np.array(['r_M1_1']), \
                  output_names=np.array(['F_T_1']))";
    controller_file(dir.path(), "big.npz", states);
    let big = scenario(
        dir.path(),
        "big.toml",
        &closed_loop_with(
            "[controller]\ntype = \"state-space\"\nfile = \"big.npz\"\n",
            20.0,
        ),
    );
    let out = dfacs_within(&["scenario", "--check", &big], 60);
    assert_refused_naming(out, &["limits.controller_states", "400"], "400 states");
}

/// Rule 3: an interrupted `--per-sample` run wrote a truncated
/// `samples.npz` under the whole run's name; it is named as the history
/// is, `samples.incomplete.npz`.
#[test]
fn an_interrupted_per_sample_run_names_its_samples_incomplete() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = scenario(dir.path(), "long.toml", &shipped_closed_loop(20000.0));
    let run = dir.path().join("run");
    let child = spawn(&["simulate", "-q", "--per-sample", "-o", path(&run), &file]);
    wait_for_folder(&run);
    std::thread::sleep(Duration::from_millis(1500));
    common::send_signal(child.id(), "TERM");
    let out = child.wait_with_output().expect("dfacs ends");
    let (code, _, stderr) = common::outcome(out);
    assert_eq!(code, 143, "{stderr}");
    assert!(
        !run.join("samples.npz").exists(),
        "a partial log under the whole name"
    );
    let arrays = common::npz_arrays(&run.join("samples.incomplete.npz"));
    assert!(
        arrays.iter().any(|(name, _)| name == "t.npy"),
        "{:?}",
        arrays.len()
    );
}

/// Rule 1: the loop analysis did not poll the stop flag: a SIGTERM during
/// it was ignored until it ended (minutes for a large loop). It ends the
/// analysis promptly, exit 143, the whole history kept and the folder
/// marked INCOMPLETE with why.
#[test]
fn a_signal_during_the_loop_analysis_ends_it_promptly() {
    let dir = tempfile::tempdir().expect("temp dir");
    static_gain(dir.path());
    // A short flight, a long analysis (400 delay stages, the limit raised:
    // a 434-state loop, minutes of analysis).
    let file = static_gain_scenario(dir.path(), 20.0, "[limits]\ndelay_stages = 1000\n");
    let text = fs::read_to_string(&file)
        .expect("read")
        .replacen(
            "reads = [\"r_M1_1\"]\n",
            "reads = [\"r_M1_1\"]\ndelay = 100\n",
            1,
        )
        .replacen(
            "reads = [\"dth_s\"]\n",
            "reads = [\"dth_s\"]\ndelay = 100\n",
            1,
        );
    fs::write(&file, text).expect("written");
    let run = dir.path().join("run");
    let child = spawn(&["simulate", "-q", "-o", path(&run), &file]);
    wait_for_folder(&run);
    std::thread::sleep(Duration::from_secs(ANALYSIS_AFTER_S));
    common::send_signal(child.id(), "TERM");
    let out = finish(child, Duration::from_secs(20), "the analysis after SIGTERM");
    let (code, _, stderr) = common::outcome(out);
    assert_eq!(code, 143, "{stderr}");
    let marker = fs::read_to_string(run.join("INCOMPLETE")).expect("marker kept");
    assert!(marker.contains("analysis was interrupted"), "{marker}");
    assert!(run.join("history.csv").exists(), "the flight was whole");
    assert!(!run.join("controller.json").exists(), "no loop figures");
}

/// Seconds from the folder's creation to a point inside the analysis (the
/// 20 s flight takes well under this).
const ANALYSIS_AFTER_S: u64 = 8;
