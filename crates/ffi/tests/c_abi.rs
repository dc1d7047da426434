//! The C ABI from C: `examples/c/` compiled with the system's C compiler
//! against `crates/ffi/include/dfacs.h` and the static library, run on the
//! 50-digit vectors of `tests/data` (read here at run time and passed as
//! numbers on stdin, none written in the C). The values agree with the
//! vectors to the usual block-scaled 1e-12 and equal the in-process Rust
//! bit for bit. Under `CI=true` a missing C compiler fails the test.
#![allow(
    clippy::expect_used,
    clippy::panic,
    reason = "a test fails by panicking, with what broke"
)]

use dfacs_test_support as common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use common::{load_vectors, max_block_scaled_error};
use dfacs_core::blocks::signal_name;
use dfacs_core::layout::names;
use dfacs_core::params::Params;
use dfacs_core::state::{NX, nominal};
use dfacs_generated::{jac_u, jac_w, jac_x, rhs, rhs_and_jacobians};

/// The static library cargo built for this test run.
fn static_library() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let deps = exe.parent().expect("deps folder");
    // deps/ first: the uplifted copy beside it may be an older build's
    // (cargo test does not refresh it).
    [deps.join("libdfacs_ffi.a"), deps.join("../libdfacs_ffi.a")]
        .into_iter()
        .find(|p| p.exists())
        .unwrap_or_else(|| panic!("libdfacs_ffi.a not found beside {}", deps.display()))
}

/// Compiles `examples/c/NAME.c` into `dir`; `None` without a C compiler
/// (a failure under CI=true).
fn compile(name: &str, dir: &Path) -> Option<PathBuf> {
    compile_source(&format!("examples/c/{name}.c"), dir)
}

/// Compiles the C file at `source` (from the repository's root) into
/// `dir`, as [`compile`].
fn compile_source(source: &str, dir: &Path) -> Option<PathBuf> {
    let name = Path::new(source)
        .file_stem()
        .and_then(|s| s.to_str())
        .expect("a C file's name");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    if Command::new(&cc).arg("--version").output().is_err() {
        let ci = std::env::var("CI").is_ok_and(|v| v == "true");
        assert!(!ci, "CI=true: a C compiler ({cc}) is required");
        eprintln!("skipped: no C compiler ({cc})");
        return None;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let exe = dir.join(name);
    let out = Command::new(&cc)
        .arg("-std=c11")
        .args(["-Wall", "-Wextra", "-Werror", "-O2"])
        .arg("-I")
        .arg(root.join("crates/ffi/include"))
        .arg(root.join(source))
        .arg(static_library())
        // What a Rust static library needs of the system (rustc --print native-static-libs).
        .args([
            "-lgcc_s",
            "-lutil",
            "-lrt",
            "-lpthread",
            "-lm",
            "-ldl",
            "-lc",
        ])
        .arg("-o")
        .arg(&exe)
        .output()
        .expect("the C compiler runs");
    assert!(
        out.status.success(),
        "{name}.c: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(exe)
}

#[test]
fn c_evaluates_the_vectors_as_rust_does() {
    let dir = tempfile::tempdir().expect("temp dir");
    let Some(exe) = compile("rhs_vectors", dir.path()) else {
        return;
    };
    let vectors = load_vectors();
    let mut input = format!("{}\n", vectors.len());
    for v in &vectors {
        let p = v.params.to_flat();
        let numbers = std::iter::once(v.t)
            .chain(v.x)
            .chain(v.u)
            .chain(v.w)
            .chain(p);
        input += &numbers
            .map(|n| format!("{n:e}"))
            .collect::<Vec<_>>()
            .join(" ");
        input.push('\n');
    }
    let mut child = Command::new(&exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("the C example runs");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input.as_bytes())
        .expect("points written");
    let out = child.wait_with_output().expect("it ends");
    assert!(out.status.success(), "exit {:?}", out.status);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let mut lines = stdout.lines();
    for v in &vectors {
        let got: Vec<f64> = lines
            .next()
            .expect("an xdot line")
            .split(' ')
            .map(|s| s.parse().expect("a number"))
            .collect();
        let got: [f64; NX] = got.try_into().expect("NX entries");
        let (e, block, i) = max_block_scaled_error(&got, &v.xdot);
        assert!(
            e <= 1e-12,
            "{}: {block}[{i}] off by {e:e} of its block",
            v.label
        );
        // The same code as in process, so the same bits.
        let p = v.params.to_flat();
        let mut want = [0.0; NX];
        rhs(v.t, &v.x, &v.u, &v.w, &p, &mut want);
        assert_eq!(got, want, "{}", v.label);
        let mut fused = [0.0; NX];
        let (mut jx, mut ju, mut jw) = (
            [0.0; jac_x::JAC_X_NNZ],
            [0.0; jac_u::JAC_U_NNZ],
            [0.0; jac_w::JAC_W_NNZ],
        );
        rhs_and_jacobians(
            v.t, &v.x, &v.u, &v.w, &p, &mut fused, &mut jx, &mut ju, &mut jw,
        );
        let largest = fused
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // %.17g reads back to the same double.
        let line = lines.next().expect("a fused line");
        let printed: f64 = line
            .strip_prefix("fused ")
            .and_then(|n| n.parse().ok())
            .expect("fused NUMBER");
        assert_eq!(printed, largest, "{}", v.label);
    }
}

#[test]
fn the_readme_example_prints_f_at_the_operating_point() {
    let dir = tempfile::tempdir().expect("temp dir");
    let Some(exe) = compile("taiji", dir.path()) else {
        return;
    };
    let out = Command::new(&exe).output().expect("runs");
    assert!(out.status.success());
    let p = Params::taiji();
    let x = nominal(&p).to_flat();
    let mut want = [0.0; NX];
    rhs(
        0.0,
        &x,
        &[0.0; dfacs_core::state::NU],
        &[0.0; dfacs_core::state::NW],
        &p.to_flat(),
        &mut want,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), NX);
    for ((line, name), value) in lines.iter().zip(names::X).zip(want) {
        let (head, number) = line.split_once(" = ").expect("name = value");
        // The C ABI names entries by their signal names.
        assert_eq!(head, format!("d{}/dt", signal_name(name)));
        assert_eq!(number.parse::<f64>().expect("a number"), value, "{name}");
    }
}

/// Rule 2, no crash from any input: a C caller may pass any integer as the
/// vector selector (4, -1, INT_MAX, INT_MIN); `dfacs_name`,
/// `dfacs_jacobian_nnz` and `dfacs_jacobian_pattern` answer
/// DFACS_STATUS_OUT_OF_RANGE and write nothing, as the header promises,
/// where they segfaulted or returned OK with a garbage pointer when the
/// selector was a Rust enum. The four named selectors still work.
#[test]
fn c_selectors_outside_the_vectors_are_out_of_range() {
    let dir = tempfile::tempdir().expect("temp dir");
    let Some(exe) = compile_source("crates/ffi/tests/c/selectors.c", dir.path()) else {
        return;
    };
    let selectors = ["4", "-1", "2147483647", "-2147483648", "0", "1", "2", "3"];
    let out = Command::new(&exe).args(selectors).output().expect("runs");
    assert!(out.status.success(), "exit {:?}", out.status);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    let refused = "name 2 kept nnz 2 kept pattern 2 kept";
    let want = [
        refused,
        refused,
        refused,
        refused,
        "name 0 written nnz 0 written pattern 0 written",
        "name 0 written nnz 0 written pattern 0 written",
        "name 0 written nnz 0 written pattern 0 written",
        // P has names, no Jacobian.
        "name 0 written nnz 2 kept pattern 2 kept",
    ];
    assert_eq!(lines.len(), selectors.len(), "{stdout}");
    for ((line, selector), want) in lines.iter().zip(selectors).zip(want) {
        assert_eq!(*line, format!("{selector} {want}"), "selector {selector}");
    }
}
