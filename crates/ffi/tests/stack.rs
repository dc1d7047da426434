//! The worst-case stack of the embedded code, pinned: each case of
//! `entry_points` runs on a thread whose stack is the smallest measured
//! plus 25 % (`PINNED`), in a child process, since a stack overflow aborts
//! the whole process; the check fails when any case needs more. A case run
//! on far too small a stack must fail, or the check could not.
//!
//!     cargo test --release -p dfacs-ffi --test stack                  # the check
//!     cargo test --release -p dfacs-ffi --test stack -- measure       # the smallest stacks, by bisection
//!
//! each also with `--features dfacs-generated/std` (the platform's math,
//! its own column of `PINNED`). Release builds only: a debug build's
//! frames are others.
#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    clippy::panic,
    reason = "a test fails by panicking, with what broke"
)]

mod entry_points;

use std::os::unix::process::ExitStatusExt;
use std::process::{Command, ExitCode, ExitStatus, Stdio};

use entry_points::{CASES, Case, Output, inputs};

/// The inputs each case runs on (the deepest of them sets its stack).
const PROBE_INPUTS: usize = 16;
const SEED: u64 = 28;

/// Bytes of thread stack each case needs, default build (libm crate) and
/// `std` build (glibc's math): the smallest `std::thread::Builder::stack_size`
/// that runs the case on every probe input, less `PAD`, measured by
/// `cargo test --release -p dfacs-ffi --test stack -- measure` (and with
/// `--features dfacs-generated/std`) on x86_64 Linux, glibc 2.36, stable
/// Rust 1.95, to 256 bytes. The check runs each on this plus 25 %.
const PINNED: &[(&str, usize, usize)] = &[
    ("nothing (the thread's own use)", 5120, 5120),
    ("rhs", 7936, 7424),
    ("jac_x", 19712, 18176),
    ("jac_u", 10240, 9216),
    ("jac_w", 6400, 6656),
    ("rhs_and_jacobians", 30976, 22016),
    ("rk4_step", 15872, 15360),
    ("dfacs_nx", 5120, 5120),
    ("dfacs_name(X)", 6144, 6144),
    ("dfacs_name(U)", 6144, 6144),
    ("dfacs_name(W)", 6144, 6144),
    ("dfacs_name(P)", 6144, 6144),
    ("dfacs_taiji_params", 7936, 7936),
    ("dfacs_nominal_state", 6912, 6912),
    ("dfacs_rhs", 7936, 7424),
    // The dense Jacobians: the fused function and its nonzeros, scattered
    // into the caller's rows (crates/ffi/src/lib.rs).
    ("dfacs_jacobians", 41216, 120832),
    ("dfacs_rhs_and_jacobians", 30976, 22016),
    ("dfacs_jacobian_nnz(X)", 5120, 5120),
    ("dfacs_jacobian_nnz(U)", 5120, 5120),
    ("dfacs_jacobian_nnz(W)", 5120, 5120),
    ("dfacs_jacobian_pattern(X)", 5120, 5120),
    ("dfacs_jacobian_pattern(U)", 5120, 5120),
    ("dfacs_jacobian_pattern(W)", 5120, 5120),
];

/// The signals an overflow ends a child with (Linux's numbers).
const SIGABRT: i32 = 6;
const SIGSEGV: i32 = 11;

/// The bisection's resolution.
const RESOLUTION: usize = 256;

/// Bytes of stack every thread here takes first, below which the case
/// runs: without it `stack_size` gives at least the platform's minimum
/// (glibc: 16 KiB and the TLS), which would hide every case smaller than
/// that. A case's stack is the thread's less this.
const PAD: usize = 64 << 10;

/// Runs `f` below a frame of `PAD` bytes (touched, so the frame is real).
#[inline(never)]
fn below_padding<R>(f: impl FnOnce() -> R) -> R {
    let mut pad = [0u8; PAD];
    std::hint::black_box(&mut pad);
    let result = f();
    std::hint::black_box(&pad);
    result
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("probe") => probe(&args[1], args[2].parse().expect("a stack size")),
        Some("measure") => measure(),
        _ => check(),
    }
}

/// The empty case: what the thread uses before any case.
fn nothing(_: &entry_points::Input, _: &mut Output) -> bool {
    true
}

fn cases() -> impl Iterator<Item = Case> {
    std::iter::once(Case {
        name: "nothing (the thread's own use)",
        run: nothing,
        finite: |_| true,
    })
    .chain(CASES.iter().map(|c| Case {
        name: c.name,
        run: c.run,
        finite: c.finite,
    }))
}

/// In the child: runs case `name` on the probe inputs on a thread of
/// `PAD + stack` bytes, below `PAD`; exits 0 when every run did its work
/// (an overflow aborts).
fn probe(name: &str, stack: usize) -> ExitCode {
    let case = cases().find(|c| c.name == name).expect("a known case");
    let inputs = inputs(SEED, PROBE_INPUTS);
    let mut out = Output::new();
    let worked = std::thread::Builder::new()
        .stack_size(PAD + stack)
        .spawn(move || below_padding(|| inputs.iter().all(|input| case.works(input, &mut out))))
        .expect("a thread")
        .join()
        .expect("the case returns");
    if worked {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    }
}

/// How a child process running case `name` on `stack` bytes ended.
fn child(name: &str, stack: usize) -> ExitStatus {
    Command::new(std::env::current_exe().expect("this test's path"))
        .args(["probe", name, &stack.to_string()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("the child runs")
}

/// Whether case `name` runs on `stack` bytes, in a child process.
fn runs_within(name: &str, stack: usize) -> bool {
    child(name, stack).success()
}

/// The smallest stack (to `RESOLUTION`) that runs case `name`.
fn smallest_stack(name: &str) -> usize {
    let (mut fails, mut runs) = (0, 8 << 20);
    assert!(runs_within(name, runs), "{name} does not run on 8 MiB");
    while runs - fails > RESOLUTION {
        let mid = (fails + runs) / 2;
        if runs_within(name, mid) {
            runs = mid;
        } else {
            fails = mid;
        }
    }
    runs
}

fn measure() -> ExitCode {
    let build = if dfacs_generated::PLATFORM_MATH {
        "std"
    } else {
        "default"
    };
    println!("smallest thread stack per case, {build} build (bytes, to {RESOLUTION}):");
    for case in cases() {
        let bytes = smallest_stack(case.name);
        println!(
            "{}: {bytes} ({} with the 25 %)",
            case.name,
            bytes + bytes / 4
        );
    }
    ExitCode::SUCCESS
}

/// The stack measured for case `name` in this build.
fn measured(name: &str) -> usize {
    let &(_, default, std) = PINNED
        .iter()
        .find(|(case, ..)| *case == name)
        .unwrap_or_else(|| panic!("{name} has no pinned stack"));
    if dfacs_generated::PLATFORM_MATH {
        std
    } else {
        default
    }
}

fn check() -> ExitCode {
    if cfg!(debug_assertions) {
        println!("stack: pinned for release builds; run with --release");
        return ExitCode::SUCCESS;
    }
    // The check can fail: the deepest case on half its measured stack
    // overflows, and the child dies of it (SIGSEGV, or SIGABRT from Rust's
    // overflow handler), not of anything else.
    let deepest = CASES
        .iter()
        .max_by_key(|c| measured(c.name))
        .expect("cases");
    let half = measured(deepest.name) / 2;
    let status = child(deepest.name, half);
    assert!(
        matches!(status.signal(), Some(signal) if [SIGABRT, SIGSEGV].contains(&signal)),
        "{} on {half} bytes, half its measured stack, ended with {status}, not by an \
         overflow: the probe cannot see one",
        deepest.name
    );
    let mut failed = Vec::new();
    for case in CASES {
        let stack = measured(case.name) + measured(case.name) / 4;
        let ok = runs_within(case.name, stack);
        let verdict = if ok { "runs" } else { "FAILS" };
        println!("{}: {verdict} on {stack} bytes (and the pad)", case.name);
        if !ok {
            failed.push(case.name);
        }
    }
    assert!(
        failed.is_empty(),
        "these no longer run on their pinned stack plus 25 %: {failed:?}; measure again \
         (cargo test --release -p dfacs-ffi --test stack -- measure) and say why it grew"
    );
    ExitCode::SUCCESS
}
