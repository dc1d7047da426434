//! Scenario reader: any text parses and resolves to a run or an error, never
//! a panic.
#![no_main]
#![forbid(unsafe_code)]

use dfacs_scenario::Scenario;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    if let Ok(scenario) = Scenario::parse(text, "fuzz input") {
        let _ = scenario.resolve(
            "fuzz input",
            std::path::Path::new(""),
            &dfacs_files::read_controller,
        );
    }
});
