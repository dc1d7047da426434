//! No heap allocation on the embedded code's call path after each entry
//! point's first call: a counting global allocator sees none on this thread
//! while each case of `entry_points` (every C ABI entry point, each selector
//! of those that take one, the generated functions and an RK4 step) runs on
//! 200 random admissible inputs, after one call that may initialise (the
//! element names are made once).
#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    reason = "a test fails by panicking, with what broke"
)]

#[global_allocator]
static GLOBAL: dfacs_test_support::allocations::Counting =
    dfacs_test_support::allocations::Counting;

mod entry_points;

use dfacs_test_support::allocations::allocations_during;
use entry_points::{CASES, Output, inputs};

#[test]
fn no_entry_point_allocates_after_its_first_call() {
    // The counter itself works: a Vec allocates.
    assert!(allocations_during(|| drop(std::hint::black_box(vec![1.0; 8]))) > 0);
    let inputs = inputs(28, 200);
    let mut out = Output::new();
    let mut allocating = Vec::new();
    for case in CASES {
        assert!(
            case.works(&inputs[0], &mut out),
            "{}: first call",
            case.name
        );
        let mut worked = true;
        let n = allocations_during(|| {
            for input in &inputs {
                worked &= case.works(input, &mut out);
            }
        });
        assert!(worked, "{} did not do its work", case.name);
        if n > 0 {
            allocating.push((case.name, n));
        }
    }
    assert!(
        allocating.is_empty(),
        "allocations after the first call, over {} calls: {allocating:?}",
        inputs.len()
    );
}
