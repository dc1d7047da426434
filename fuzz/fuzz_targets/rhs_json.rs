//! `dfacs rhs` request reader and evaluation: any text gives a response or
//! an error, never a panic.
#![no_main]
#![forbid(unsafe_code)]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let _ = dfacs_files::evaluate_rhs(text);
});
