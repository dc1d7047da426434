//! `dfacs` under a hostile but realistic user: every requested output row
//! is written, a run folder holds one run, signals and closed pipes end a
//! run with its history kept, input, work and memory are bounded before a
//! run starts, and messages are short, escaped and blame the right entry.
//! Each test states a rule; the reproductions of the issue "Nothing lost,
//! nothing unbounded" are instances of it.

use crate::common;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::thread::sleep;
use std::time::{Duration, Instant};

use common::{dfacs_with_stdin, path};
use dfacs_core::inputs::LinearFeedback;
use dfacs_core::inputs::{ControlLaw, Disturbances, ZeroOrderHold};
use dfacs_core::integrate::{Adaptive, IntegrationError, Method, OdeSystem, integrate_adaptive};
use dfacs_core::params::Params;
use dfacs_core::simulate::{ControlInput, Integrator, Simulation, simulate};
use dfacs_core::state::{NU, NX, nominal};
use serde_json::Value;

const DFACS: &str = env!("CARGO_BIN_EXE_dfacs");

/// Longest a refused or bounded command may take before the test calls it
/// unbounded (a liveness guard, not a performance figure).
const GUARD: Duration = Duration::from_secs(60);

/// Waits for `child` at most `limit`; kills it and fails the test beyond.
pub(crate) fn finish(mut child: Child, limit: Duration, what: &str) -> Output {
    let start = Instant::now();
    loop {
        match child.try_wait().expect("child status") {
            Some(_) => return child.wait_with_output().expect("output"),
            None if start.elapsed() > limit => {
                let _ = child.kill();
                let out = child.wait_with_output().expect("output");
                panic!(
                    "{what}: still running after {limit:?}; stderr {}",
                    String::from_utf8_lossy(&out.stderr)
                );
            }
            None => sleep(Duration::from_millis(20)),
        }
    }
}

pub(crate) fn spawn(args: &[&str]) -> Child {
    common::with_default_signals(&mut Command::new(DFACS))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("dfacs starts")
}

/// Runs `dfacs args` under the guard.
fn run(args: &[&str]) -> Output {
    finish(spawn(args), GUARD, &args.join(" "))
}

/// `bash -c script` under the guard.
fn bash(script: &str) -> Output {
    let child = Command::new("bash")
        .args(["-c", script])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("bash starts");
    finish(child, GUARD, script)
}

/// `text` written to `dir/name`.
fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).expect("written");
    p
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn record(dir: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(dir.join("run.json")).expect("run.json"))
        .expect("run.json is JSON")
}

/// The times of a CSV history.
fn csv_times(file: &Path) -> Vec<f64> {
    let mut reader = csv::Reader::from_path(file).expect("CSV opens");
    let width = reader.headers().expect("header").len();
    reader
        .records()
        .map(|r| {
            let r = r.expect("a row");
            assert_eq!(r.len(), width, "a row of the header's width");
            r[0].parse::<f64>().expect("a number")
        })
        .collect()
}

/// The names in a folder.
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .expect("folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A folder that holds one complete run, and nothing of another.
fn assert_complete(dir: &Path) {
    let names = entries(dir);
    assert!(!names.iter().any(|n| n == "INCOMPLETE"), "{names:?}");
    assert!(!names.iter().any(|n| n.contains("partial")), "{names:?}");
    assert!(!names.iter().any(|n| n.contains("incomplete")), "{names:?}");
    let record = record(dir);
    assert_eq!(record["status"], "complete", "{}", record["status"]);
    let rows = csv_times(&dir.join("history.csv")).len();
    assert_eq!(Some(rows as u64), record["work"]["rows"].as_u64());
}

/// The embedded default with a longer span: several seconds of work.
fn long_default(span: f64) -> String {
    let text = dfacs_scenario::TAIJI_DEFAULT_TOML;
    assert!(text.contains("span = 7200.0"));
    text.replace("span = 7200.0", &format!("span = {span:?}"))
}

/// A free-flight scenario (no control law): one integrator segment.
fn free_flight(span: f64, max_step: f64) -> String {
    format!(
        "name = \"free\"\nspan = {span:?}\noutput_interval = 10.0\n\
         [integrator]\nmethod = \"dopri5\"\nmax_step = {max_step:?}\n"
    )
}

/// Waits, under the guard, until the run has made its folder (the marker
/// is written just before the run starts).
pub(crate) fn wait_for_folder(dir: &Path) {
    let start = Instant::now();
    while !dir.join("INCOMPLETE").exists() {
        assert!(start.elapsed() < GUARD, "the run never started");
        sleep(Duration::from_millis(10));
    }
}

/// Waits until the run has made its folder and started integrating.
fn wait_started(dir: &Path) {
    wait_for_folder(dir);
    sleep(Duration::from_millis(700));
}

fn kill(child: &Child, signal: &str) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
}

// --- every requested output row is written --------------------------------

/// The rows a run must write: `k * interval` below the span (an instant
/// within 1e-9 of an interval of the span is the span), then the span.
fn requested(span: f64, interval: f64) -> Vec<f64> {
    let mut times = Vec::new();
    let mut k = 0u32;
    loop {
        let t = f64::from(k) * interval;
        if t >= span - 1e-9 * interval {
            break;
        }
        times.push(t);
        k += 1;
    }
    times.push(span);
    times
}

/// A law that commands nothing, sampled every `period`.
fn held_zero(period: f64) -> ControlInput {
    let law = LinearFeedback {
        u0: [0.0; NU],
        x_ref: [0.0; NX],
        terms: Vec::new(),
    };
    ControlInput::Sampled(ZeroOrderHold::new(
        Box::new(law) as Box<dyn ControlLaw>,
        period,
    ))
}

#[test]
fn every_requested_row_is_written_at_its_time_for_every_integrator() {
    let params = Params::taiji();
    let x0 = nominal(&params).to_flat();
    let free = Disturbances::default();
    let atol = common::default_atols();
    let span = 30.0;
    let mut failures = Vec::new();
    for interval in [0.1, 0.3, 0.7, 1.0, 0.30000000000000004, 10.0001] {
        for period in [
            None,
            Some(0.1),
            Some(0.10000000000001),
            Some(0.3),
            Some(0.7),
        ] {
            let integrators = [
                ("rk4 0.05", Integrator::Rk4 { step: 0.05 }),
                ("rk4 0.07", Integrator::Rk4 { step: 0.07 }),
                (
                    "dopri5",
                    Integrator::Adaptive {
                        method: Method::DormandPrince5,
                        settings: Box::new(Adaptive::new(1e-8, atol)),
                    },
                ),
                (
                    "dop853",
                    Integrator::Adaptive {
                        method: Method::Dop853,
                        settings: Box::new(Adaptive::new(1e-8, atol)),
                    },
                ),
            ];
            for (name, integrator) in integrators {
                let sim = Simulation {
                    params: &params,
                    x0,
                    span,
                    output_interval: interval,
                    integrator,
                    control: period.map_or(ControlInput::None, held_zero),
                    disturbances: &free,
                    noise: None,
                    on_sample: None,
                    record_inputs: false,
                };
                let outcome = simulate(sim, &mut |_| {});
                assert!(outcome.error.is_none(), "{:?}", outcome.error);
                let want = requested(span, interval);
                if outcome.history.t != want {
                    failures.push(format!(
                        "{name}, interval {interval}, sample period {period:?}: {} rows of {}",
                        outcome.history.t.len(),
                        want.len()
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn rk4_with_a_sample_period_writes_every_row() {
    // The issue's reproduction: 426 rows of the 1001 asked.
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = file(
        dir.path(),
        "rk4.toml",
        "name = \"rk4\"\nspan = 300.0\noutput_interval = 0.3\n\
         [control]\nsample_period = 0.1\n\
         [integrator]\nmethod = \"rk4\"\nstep = 0.05\n",
    );
    let out_dir = dir.path().join("run");
    let out = run(&["simulate", path(&scenario), "-o", path(&out_dir), "-q"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(
        csv_times(&out_dir.join("history.csv")),
        requested(300.0, 0.3)
    );
}

// --- a run folder belongs to one run --------------------------------------

#[test]
fn two_runs_into_one_folder_never_mix() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = file(dir.path(), "long.toml", &long_default(21600.0));
    let out_dir = dir.path().join("shared");
    let args = ["simulate", path(&scenario), "-o", path(&out_dir), "-q"];
    let (a, b) = (spawn(&args), spawn(&args));
    let (a, b) = (finish(a, GUARD, "first"), finish(b, GUARD, "second"));
    let mut codes = [a.status.code(), b.status.code()];
    codes.sort();
    assert_eq!(
        codes,
        [Some(0), Some(2)],
        "one run, one refusal: {} / {}",
        stderr(&a),
        stderr(&b)
    );
    let refused = if a.status.code() == Some(2) { &a } else { &b };
    assert!(stderr(refused).contains("in use"), "{}", stderr(refused));
    assert_complete(&out_dir);
}

#[test]
fn a_new_run_replaces_an_old_one_whole() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("run");
    // A complete closed-loop run: controller and residual files beside the history.
    let closed = fs::read_to_string("scenarios/taiji-closed-loop.toml")
        .expect("closed-loop scenario")
        .replace("span = 86400.0", "span = 600.0");
    let closed = file(dir.path(), "closed.toml", &closed);
    let out = run(&["simulate", path(&closed), "-o", path(&out_dir), "-q"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(out_dir.join("controller.json").exists());

    // Interrupted into the same folder: nothing of the old run stays.
    let long = file(dir.path(), "long.toml", &long_default(72000.0));
    let child = spawn(&["simulate", path(&long), "-o", path(&out_dir), "-q"]);
    wait_started(&out_dir);
    kill(&child, "INT");
    let out = finish(child, GUARD, "interrupted run");
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    let names = entries(&out_dir);
    for old in [
        "controller.json",
        "residual.npz",
        "history.csv",
        "history.npz",
    ] {
        assert!(!names.iter().any(|n| n == old), "{old} stayed: {names:?}");
    }
    assert!(
        names.iter().any(|n| n == "history.incomplete.csv"),
        "{names:?}"
    );
    assert!(record(&out_dir)["status"]["interrupted"].is_string());

    // A later complete run keeps no incomplete history beside its own.
    let out = run(&["simulate", "-o", path(&out_dir), "-q"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_complete(&out_dir);
}

/// What a folder holds after a run that ended with `code`: the whole run,
/// or a marked, truthfully named partial one; never a mix.
fn assert_truthful(dir: &Path, code: i32) {
    if code == 0 {
        return assert_complete(dir);
    }
    let names = entries(dir);
    assert!(names.iter().any(|n| n == "INCOMPLETE"), "{code}: {names:?}");
    assert!(!names.iter().any(|n| n.contains("partial")), "{names:?}");
    assert!(
        !names
            .iter()
            .any(|n| n.starts_with("history.c") || n == "history.npz")
    );
    assert!(
        record(dir)["status"]["interrupted"].is_string(),
        "{names:?}"
    );
    let rows = csv_times(&dir.join("history.incomplete.csv")).len();
    assert_eq!(Some(rows as u64), record(dir)["work"]["rows"].as_u64());
}

#[test]
fn a_run_folder_stays_truthful_under_random_interrupts() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(20261217);
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = file(dir.path(), "long.toml", &long_default(14400.0));
    let out_dir = dir.path().join("run");
    for round in 0..6 {
        let child = spawn(&["simulate", path(&scenario), "-o", path(&out_dir), "-q"]);
        // From just after start-up to past the end of the run.
        sleep(Duration::from_millis(rng.random_range(100..2500)));
        let signal = ["INT", "TERM", "HUP"][rng.random_range(0..3)];
        let _ = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status();
        let out = finish(child, GUARD, "round");
        let code = out.status.code();
        let stopped = [0, 130, 143, 129].map(Some);
        assert!(
            stopped.contains(&code),
            "round {round}: {code:?} {}",
            stderr(&out)
        );
        assert_truthful(&out_dir, code.unwrap_or(-1));
    }
}

#[test]
fn a_folder_that_is_not_a_run_folder_is_refused_untouched() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("mine");
    fs::create_dir(&out_dir).expect("folder");
    file(&out_dir, "notes.txt", "my notes");
    let out = run(&["simulate", "-o", path(&out_dir), "-q"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("notes.txt"), "{}", stderr(&out));
    assert_eq!(entries(&out_dir), ["notes.txt"]);
}

#[test]
fn a_full_disk_leaves_a_folder_that_says_what_it_holds() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("run");
    let out = run(&["simulate", "-o", path(&out_dir), "-q"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    // Then a run whose history.csv (about 14 MB) cannot be written: a file
    // size limit of 2 MB, SIGXFSZ ignored so that the write fails (EFBIG).
    let dense = dfacs_scenario::TAIJI_DEFAULT_TOML
        .replace("output_interval = 2.0", "output_interval = 0.5");
    let dense = file(dir.path(), "dense.toml", &dense);
    let script = format!(
        "trap '' XFSZ; ulimit -f 2048; exec {DFACS} simulate {} -o {} -q",
        path(&dense),
        path(&out_dir)
    );
    let out = bash(&script);
    let message = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{message}");
    assert!(message.contains("history.csv"), "names the file: {message}");
    assert!(!message.contains("panicked"), "{message}");
    let names = entries(&out_dir);
    assert!(!names.iter().any(|n| n.contains("partial")), "{names:?}");
    // Nothing of the first run stays to pass for this one.
    assert!(!names.iter().any(|n| n == "history.npz"), "{names:?}");
    let marker = fs::read_to_string(out_dir.join("INCOMPLETE")).expect("marker");
    assert!(
        marker.contains("history.csv"),
        "the marker says why: {marker}"
    );
    if out_dir.join("run.json").exists() {
        assert_ne!(record(&out_dir)["status"], "complete");
    }
}

// --- signals keep the history ---------------------------------------------

#[test]
fn termination_signals_stop_the_run_and_keep_its_history() {
    for (signal, number) in [("TERM", 15), ("HUP", 1), ("QUIT", 3), ("INT", 2)] {
        let dir = tempfile::tempdir().expect("temp dir");
        let scenario = file(dir.path(), "free.toml", &free_flight(36000.0, 0.01));
        let out_dir = dir.path().join("run");
        let child = spawn(&["simulate", path(&scenario), "-o", path(&out_dir), "-q"]);
        wait_started(&out_dir);
        kill(&child, signal);
        let out = finish(child, GUARD, signal);
        assert_eq!(
            out.status.code(),
            Some(128 + number),
            "SIG{signal}: {}",
            stderr(&out)
        );
        let rows = csv_times(&out_dir.join("history.incomplete.csv"));
        assert!(rows.len() >= 2, "SIG{signal}: {} rows", rows.len());
        let record = record(&out_dir);
        assert!(record["status"]["interrupted"].is_string(), "{record}");
        // The work done up to the signal is reported, not zero.
        let steps = record["work"]["accepted_steps"].as_u64().unwrap_or(0);
        assert!(steps > 0, "SIG{signal}: {}", record["work"]);
        assert!(out_dir.join("INCOMPLETE").exists());
    }
}

#[test]
fn a_background_run_in_a_script_runs() {
    // A non-interactive shell starts `cmd &` with SIGINT ignored.
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("run");
    let script = format!("{DFACS} simulate -o {} -q & wait $!", path(&out_dir));
    let out = bash(&script);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_complete(&out_dir);
}

// --- closed pipes ---------------------------------------------------------

#[test]
fn a_closed_stdout_ends_quietly_with_the_run_written() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("run");
    let mut child = spawn(&["simulate", "-o", path(&out_dir)]);
    drop(child.stdout.take());
    let out = finish(child, GUARD, "closed stdout");
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
    assert_complete(&out_dir);
}

#[test]
fn closed_stdout_and_stderr_with_warnings_end_quietly_with_the_run_written() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("run");
    // integrator.step is not used by dopri5: a warning to print.
    let warned =
        dfacs_scenario::TAIJI_DEFAULT_TOML.replace("rtol = 1e-10 ", "step = 1.0\nrtol = 1e-10 ");
    let warned = file(dir.path(), "warned.toml", &warned);
    let script = format!(
        "{DFACS} simulate {} -o {} 2>&1 | true; exit ${{PIPESTATUS[0]}}",
        path(&warned),
        path(&out_dir)
    );
    let out = bash(&script);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_complete(&out_dir);
    assert_eq!(
        record(&out_dir)["warnings"].as_array().map(Vec::len),
        Some(1)
    );
}

#[test]
fn a_closed_stderr_keeps_the_exit_status_of_an_error() {
    // Bad input to rhs: exit 2, not a panic's 101.
    let mut child = Command::new(DFACS)
        .arg("rhs")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("dfacs starts");
    drop(child.stderr.take());
    let mut stdin = child.stdin.take().expect("stdin");
    stdin.write_all(b"{").expect("request written");
    drop(stdin);
    assert_eq!(finish(child, GUARD, "rhs").status.code(), Some(2));

    // A failing run: exit 1.
    let dir = tempfile::tempdir().expect("temp dir");
    let unstable = file(
        dir.path(),
        "unstable.toml",
        "name = \"unstable\"\nspan = 1e7\noutput_interval = 1e5\n\
         [initial]\nr_M1 = [1e-6, 0.0, 0.0]\n[integrator]\nmethod = \"rk4\"\nstep = 1e5\n",
    );
    let mut child = spawn(&[
        "simulate",
        path(&unstable),
        "-o",
        path(&dir.path().join("r")),
    ]);
    drop(child.stderr.take());
    let out = finish(child, GUARD, "failing run");
    assert_eq!(out.status.code(), Some(1));
}

// --- bounded input, work and memory ---------------------------------------

/// Asserts a refusal with exit 2 whose one line names every needle.
fn assert_refused(out: &Output, needles: &[&str], what: &str) {
    let message = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{what}: {message}");
    assert_eq!(message.lines().count(), 1, "{what}: one line: {message}");
    for needle in needles {
        assert!(message.contains(needle), "{what}: {needle:?} in {message}");
    }
    assert!(message.len() < 400, "{what}: a short message: {message}");
}

fn refused_scenario(text: &str, needles: &[&str]) {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = file(dir.path(), "s.toml", text);
    let out_dir = dir.path().join("run");
    let out = run(&["simulate", path(&scenario), "-o", path(&out_dir), "-q"]);
    assert_refused(&out, needles, text);
    assert!(!out_dir.exists(), "refused before any folder is made");
}

#[test]
fn history_size_is_bounded_before_the_run() {
    refused_scenario(
        "name = \"big\"\nspan = 1e8\noutput_interval = 10.0001\n",
        &["output_interval", "limits.output_rows", "GB"],
    );
    // Raised by the scenario's own limit, it is admitted by that check.
    let text = "name = \"big\"\nspan = 1e8\noutput_interval = 10.0001\n\
                [limits]\noutput_rows = 2e7\n";
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = file(dir.path(), "s.toml", text);
    let out = run(&["scenario", "--check", path(&scenario)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn steps_and_samples_are_bounded_before_the_run() {
    for period in ["1e-5", "1e-9", "1e-300"] {
        refused_scenario(
            &format!(
                "name = \"fast\"\nspan = 200.0\noutput_interval = 1.0\n\
                 [control]\nsample_period = {period}\n"
            ),
            &["control.sample_period", "limits.control_samples"],
        );
    }
    for step in ["1e-6", "1e-300"] {
        refused_scenario(
            &format!(
                "name = \"fine\"\nspan = 200.0\noutput_interval = 1.0\n\
                 [integrator]\nmethod = \"rk4\"\nstep = {step}\n"
            ),
            &["integrator.step", "limits.steps"],
        );
    }
    refused_scenario(
        "name = \"fine\"\nspan = 200.0\noutput_interval = 1.0\n\
         [integrator]\nmethod = \"dopri5\"\nmax_step = 1e-6\n",
        &["integrator.max_step", "limits.steps"],
    );
    // Below the step floor: refused by the order of the steps.
    refused_scenario(
        "name = \"fine\"\nspan = 200.0\noutput_interval = 1.0\n\
         [integrator]\nmethod = \"dopri5\"\nmax_step = 1e-300\n",
        &["integrator.max_step", "1e-9"],
    );
}

#[test]
fn tables_are_bounded() {
    let mut text = String::from("name = \"many\"\nspan = 10.0\noutput_interval = 1.0\n");
    for _ in 0..2000 {
        text += "[[disturbance]]\ntype = \"constant\"\nw = { F_DS = [0.0, 0.0, 0.0] }\n";
    }
    refused_scenario(&text, &["disturbance", "2000"]);
}

#[test]
fn inputs_are_read_within_a_limit() {
    let zero = || Stdio::from(fs::File::open("/dev/zero").expect("/dev/zero"));
    let child = Command::new(DFACS)
        .arg("rhs")
        .stdin(zero())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("dfacs");
    assert_refused(
        &finish(child, GUARD, "rhs < /dev/zero"),
        &["stdin", "MiB"],
        "rhs",
    );
    let out = run(&["simulate", "/dev/zero", "-o", "/nonexistent/never", "-q"]);
    assert_refused(&out, &["/dev/zero", "MiB"], "simulate /dev/zero");

    // A 50 MB scenario of disturbance tables.
    let dir = tempfile::tempdir().expect("temp dir");
    let table = "[[disturbance]]\ntype = \"constant\"\nw = { F_DS = [0.0, 0.0, 0.0] }\n";
    let text = format!(
        "name = \"huge\"\nspan = 10.0\noutput_interval = 1.0\n{}",
        table.repeat(50_000_000 / table.len())
    );
    let scenario = file(dir.path(), "huge.toml", &text);
    let out = run(&[
        "simulate",
        path(&scenario),
        "-o",
        path(&dir.path().join("r")),
        "-q",
    ]);
    assert_refused(&out, &["huge.toml", "MiB"], "a 50 MB scenario");
}

// --- every checkable setting is checked by the reader ---------------------

#[test]
fn settings_that_can_only_fail_are_refused_by_the_reader() {
    let base = "name = \"r\"\nspan = 100.0\noutput_interval = 1.0\n";
    refused_scenario(
        &format!("{base}[initial]\ndtheta_s = [1e300, 0.0, 0.0]\n"),
        &["initial.dtheta_s"],
    );
    refused_scenario(&format!("{base}[params]\nL = 1e300\n"), &["L"]);
    refused_scenario(
        &format!("{base}[initial]\nzeta1 = 1e300\n"),
        &["initial.zeta1", "pi"],
    );
    refused_scenario(
        &format!("{base}[params]\nassemblies = [{{ k_p = -1.0 }}, {{}}]\n"),
        &["k_p", "non-negative"],
    );
    refused_scenario(
        &format!("{base}[params]\nassemblies = [{{ c_p = -10.0 }}, {{}}]\n"),
        &["c_p", "non-negative"],
    );
}

/// Two quiet entries and one that grows at 1e30 per second: its error is
/// the largest in every attempt, from the first.
struct Runaway;

impl OdeSystem<f64, 3> for Runaway {
    fn derivative(&mut self, _t: f64, x: &[f64; 3]) -> [f64; 3] {
        [0.0, 0.0, 1e30 * x[2]]
    }
}

#[test]
fn a_step_collapse_blames_the_entry_with_the_largest_error() {
    // The first step estimate falls below the floor before any attempt:
    // the blame must still come from an attempt, not from entry 0.
    for method in [Method::DormandPrince5, Method::Dop853] {
        let settings = Adaptive::new(1e-10, [1e-12; 3]);
        let err = integrate_adaptive(
            &mut Runaway,
            method,
            &settings,
            0.0,
            [1.0, 1.0, 1.0],
            1.0,
            &[],
            |_, _| {},
        )
        .expect_err("cannot run away for a second");
        let blamed = match &err.error {
            IntegrationError::StepTooSmall { entry, .. }
            | IntegrationError::TooManyRejections { entry, .. }
            | IntegrationError::NonFinite { entry, .. } => entry.clone(),
            other => panic!("unexpected {other}"),
        };
        assert_eq!(blamed, "x[2]", "{method:?}: {err}");
    }
}

// --- messages --------------------------------------------------------------

#[test]
fn messages_echo_little_escape_control_characters_and_write_numbers_short() {
    let long = "m".repeat(20_000);
    let request = format!("{{\"t\": 0, \"x\": [], \"model\": \"{long}\"}}");
    assert_refused(
        &dfacs_with_stdin(&["rhs"], &request),
        &["model"],
        "a long model name",
    );
    let escaped = dfacs_with_stdin(
        &["rhs"],
        "{\"t\": 0, \"x\": [], \"\\u001b[31mred\\nline\": 1}",
    );
    let message = stderr(&escaped);
    assert_refused(&escaped, &["red"], "an escape in a name");
    assert!(!message.contains('\u{1b}'), "{message:?}");

    refused_scenario(
        "name = \"n\"\nspan = -0.000000000001\noutput_interval = 1.0\n",
        &["span", "-1e-12"],
    );
    refused_scenario(
        "name = \"n\"\nspan = 100.0\noutput_interval = 1.0\n[integrator]\nrtol = -1e-300\n",
        &["rtol", "-1e-300"],
    );
}

// --- smaller -----------------------------------------------------------------

#[test]
fn an_off_sphere_quaternion_is_evaluated_with_a_warning() {
    let params = Params::taiji();
    let x = nominal(&params).to_flat();
    let at = dfacs_core::layout::index::x::Q_S_1;
    let evaluate = |scale: f64, model: &str| {
        let mut x = x;
        for v in &mut x[at..at + 4] {
            *v *= scale;
        }
        let request = serde_json::json!({"t": 0.0, "x": x.to_vec(), "model": model});
        dfacs_with_stdin(&["rhs"], &request.to_string())
    };
    for model in ["generated", "reference"] {
        let out = evaluate(1.5, model);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        assert!(stderr(&out).contains("warning") && stderr(&out).contains("q_s"));
        let out = evaluate(1.0, model);
        assert_eq!(stderr(&out), "", "a unit quaternion needs no warning");
        // Beyond what the model can square: refused alike by both models.
        assert_refused(&evaluate(1e200, model), &["x.q_s"], model);
    }
}

#[test]
fn an_unwritable_output_is_refused_before_the_work() {
    let out = run(&[
        "validate",
        "--json",
        "/proc/x/figures.json",
        "-o",
        "/tmp",
        "-q",
    ]);
    assert_refused(&out, &["/proc/x/figures.json"], "validate --json /proc/x");
}
