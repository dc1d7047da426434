//! The `.json` controller-file reader: any bytes give a controller or a
//! refusal naming the variable, never a panic; a controller it gives is
//! resolved by a scenario that flies it, to a run or a refusal.
#![no_main]
#![forbid(unsafe_code)]

mod controller;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| controller::check(bytes, "json"));
