//! The instruction-count probe: every case of `entry_points`, once to
//! initialise, then on each of N random admissible inputs through
//! `instruction_count_probe`, which calls the case and nothing else.
//! `checks/instructions.py` runs it under valgrind's callgrind, one dump
//! per call, and reports each case's count and its spread; run alone (as
//! `cargo test` does) it checks that every case works on every input.
//!
//!     python3 checks/instructions.py [--std]
#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    reason = "a test fails by panicking, with what broke"
)]

mod entry_points;

use entry_points::{CASES, Case, Input, Output, inputs};

/// The one function callgrind collects and dumps after (by this name).
#[inline(never)]
fn instruction_count_probe(case: &Case, input: &Input, out: &mut Output) -> bool {
    (case.run)(input, out)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let count = match args.first().map(String::as_str) {
        Some("count") => args[1].parse().expect("a number of inputs"),
        _ => 1000,
    };
    let inputs = inputs(28, count);
    let mut out = Output::new();
    for case in CASES {
        assert!(
            case.works(&inputs[0], &mut out),
            "{}: first call",
            case.name
        );
        println!("case {} {}", case.name, inputs.len());
        for (k, input) in inputs.iter().enumerate() {
            let ran = instruction_count_probe(case, input, &mut out);
            assert!(ran && (case.finite)(&out), "{} on input {k}", case.name);
        }
    }
}
