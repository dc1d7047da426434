//! `dfacs rhs`: one JSON request on stdin (read within
//! [`MAX_REQUEST_BYTES`]), one JSON response on stdout, warnings on stderr.

use dfacs_files::{MAX_REQUEST_BYTES, evaluate_rhs};
use dfacs_scenario::read_text;

use crate::failure::{Failure, report};

pub fn run() -> Result<(), Failure> {
    let request = read_text(std::io::stdin().lock(), MAX_REQUEST_BYTES, "stdin")
        .map_err(|e| Failure::of(&e))?;
    let evaluation = evaluate_rhs(&request).map_err(|e| Failure::of(&e))?;
    for w in &evaluation.warnings {
        report("warning", w);
    }
    crate::stdout::print(&format!("{}\n", evaluation.json))
}
