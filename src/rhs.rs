//! `dfacs rhs`: one JSON request on stdin (read within
//! [`MAX_REQUEST_BYTES`]), one JSON response on stdout, warnings on stderr.

use dfacs_io::input::read_text;
use dfacs_io::rhs_json::{MAX_REQUEST_BYTES, evaluate};

use crate::failure::{Failure, report};

pub fn run() -> Result<(), Failure> {
    let request = read_text(std::io::stdin().lock(), MAX_REQUEST_BYTES, "stdin")
        .map_err(|e| Failure::of(&e))?;
    let evaluation = evaluate(&request).map_err(|e| Failure::of(&e))?;
    for w in &evaluation.warnings {
        report("warning", w);
    }
    crate::stdout::print(&format!("{}\n", evaluation.json))
}
