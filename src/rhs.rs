//! `dfacs rhs`: one JSON request on stdin, one JSON response on stdout.

use std::io::{self, Read};

use crate::failure::Failure;

pub fn run() -> Result<(), Failure> {
    let mut request = String::new();
    io::stdin()
        .read_to_string(&mut request)
        .map_err(|e| Failure::input(format!("cannot read stdin: {e}")))?;
    let response = dfacs_io::rhs_json::evaluate(&request).map_err(|e| Failure::of(&e))?;
    crate::print(&format!("{response}\n"))
}
