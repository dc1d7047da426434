//! The one writer of a command's output to stdout.

use std::io::{self, Write};

use crate::failure::Failure;

/// Writes a command's output to stdout. A closed stdout (`| head`) ends
/// the output quietly, as in ripgrep: whatever the command wrote to files
/// is written, and the exit status is the command's own.
pub fn print(text: &str) -> Result<(), Failure> {
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != io::ErrorKind::BrokenPipe => {
            Err(Failure::failed(format!("cannot write stdout: {e}")))
        }
        _ => Ok(()),
    }
}
