//! Helpers shared by the binary's integration tests: the `dfacs` program
//! run and its output judged; the helpers of every crate's tests are
//! dfacs-test-support's, re-exported here.
#![allow(
    dead_code,
    unused_imports,
    reason = "each test binary uses its own part of the helpers"
)]

pub use dfacs_test_support::*;

/// Asserts that a run of the program was refused: exit status `status`, no
/// output, and one stderr line that contains `needle` and is no panic.
/// `output` is (exit status, stdout, stderr); `what` names the run.
pub fn assert_refusal(output: (i32, String, String), status: i32, needle: &str, what: &str) {
    let (code, stdout, stderr) = output;
    assert_eq!(code, status, "exit status for {what}: stderr {stderr}");
    assert!(stdout.is_empty(), "no output on error, got {stdout}");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    assert!(
        stderr.contains(needle),
        "stderr {stderr:?} should name {needle:?}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// Runs the `dfacs` program with `args` and collects its output.
pub fn dfacs(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_dfacs"))
        .args(args)
        .output()
        .expect("dfacs runs")
}

/// A finished program's (exit status, stdout, stderr), as
/// [`assert_refusal`] takes them; -1 for a run ended by a signal.
pub fn outcome(out: std::process::Output) -> (i32, String, String) {
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs the `dfacs` program with `args`, which must succeed; its stdout.
pub fn dfacs_ok(args: &[&str]) -> String {
    let out = dfacs(args);
    assert!(
        out.status.success(),
        "dfacs {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Sends `signal` (`INT`, `TERM`, ...) to process `pid`.
pub fn send_signal(pid: u32, signal: &str) {
    let sent = std::process::Command::new("kill")
        .args([format!("-{signal}"), pid.to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success(), "kill -{signal} {pid}");
}

/// Runs the `dfacs` program with `args` and `input` on its stdin.
pub fn dfacs_with_stdin(args: &[&str], input: &str) -> std::process::Output {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_dfacs"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("dfacs starts");
    child
        .stdin
        .take()
        .expect("stdin is piped")
        .write_all(input.as_bytes())
        .expect("input written");
    child.wait_with_output().expect("dfacs finishes")
}

/// `cmd` with its child started at the default dispositions of the signals
/// the tests send (INT, QUIT, HUP, TERM), whatever this test inherited: a
/// script that starts CI with `&` ignores INT and QUIT, `nohup` ignores
/// HUP, and `dfacs` rightly keeps a signal it inherits as ignored, so a
/// test that sends one must not pass the ignoring on.
#[allow(unsafe_code, reason = "pre_exec runs in the forked child")]
pub fn with_default_signals(cmd: &mut std::process::Command) -> &mut std::process::Command {
    use std::os::unix::process::CommandExt;
    // SAFETY: the closure runs in the child between fork and exec and calls
    // only signal(2), which is async-signal-safe, and allocates nothing.
    unsafe {
        cmd.pre_exec(|| {
            for signal in [libc::SIGINT, libc::SIGQUIT, libc::SIGHUP, libc::SIGTERM] {
                libc::signal(signal, libc::SIG_DFL);
            }
            Ok(())
        })
    }
}

/// The shipped closed-loop scenario (`scenarios/taiji-closed-loop.toml`)
/// with `table` in place of its `[controller]` table and `span` seconds.
pub fn closed_loop_with(table: &str, span: f64) -> String {
    let shipped = include_str!("../../scenarios/taiji-closed-loop.toml");
    let start = shipped.find("[controller]").expect("a [controller]");
    let end = shipped
        .find("# What the controller measures")
        .expect("the sensors after it");
    format!("{}{table}\n\n{}", &shipped[..start], &shipped[end..])
        .replace("span = 86400.0", &format!("span = {span:?}"))
}

/// The arrays of an `.npz` file, as raw `.npy` bytes by name.
pub fn npz_arrays(path: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let file = std::fs::File::open(path).expect("opens");
    let mut zip = zip::ZipArchive::new(file).expect("a zip");
    (0..zip.len())
        .map(|i| {
            let mut entry = zip.by_index(i).expect("an entry");
            let name = entry.name().expect("a name").into_owned();
            let mut bytes = Vec::new();
            std::io::Read::read_to_end(&mut entry, &mut bytes).expect("reads");
            (name, bytes)
        })
        .collect()
}

/// `dfacs simulate -q -o OUT SCENARIO`, which must succeed.
pub fn simulate_into(scenario: &std::path::Path, out: &std::path::Path) {
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_dfacs"))
        .args(["simulate", "-q", "-o"])
        .arg(out)
        .arg(scenario)
        .output()
        .expect("dfacs runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}
