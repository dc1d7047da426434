//! A user's input read within a size limit: `/dev/zero`, a runaway pipe
//! or a file of millions of tables is refused after `limit` bytes rather
//! than read until memory runs out.

use std::fmt;
use std::io::Read;

use dfacs_core::{Classified, Kind};

/// Why an input was not read.
#[derive(Debug)]
pub enum InputError {
    /// More than `limit` bytes.
    TooLarge {
        /// What was read, for the message.
        what: String,
        /// The bound [bytes].
        limit: u64,
    },
    /// Not text.
    NotUtf8 {
        /// What was read, for the message.
        what: String,
    },
    /// The read itself failed.
    Read {
        /// What was read, for the message.
        what: String,
        /// Why.
        error: std::io::Error,
    },
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InputError::TooLarge { what, limit } => write!(
                f,
                "{what}: larger than the {} MiB an input may hold",
                limit >> 20
            ),
            InputError::NotUtf8 { what } => write!(f, "{what}: not UTF-8 text"),
            InputError::Read { what, error } => write!(f, "cannot read {what}: {error}"),
        }
    }
}

impl std::error::Error for InputError {}

impl Classified for InputError {
    fn kind(&self) -> Kind {
        Kind::Input
    }
}

/// All of `reader` as text, refused beyond `limit` bytes; `what` names the
/// input in errors (a path, `stdin`).
pub fn read_text(reader: impl Read, limit: u64, what: &str) -> Result<String, InputError> {
    let mut bytes = Vec::new();
    reader
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|error| InputError::Read {
            what: what.to_owned(),
            error,
        })?;
    if bytes.len() as u64 > limit {
        return Err(InputError::TooLarge {
            what: what.to_owned(),
            limit,
        });
    }
    String::from_utf8(bytes).map_err(|_| InputError::NotUtf8 {
        what: what.to_owned(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_up_to_the_limit_and_refuses_beyond() {
        assert_eq!(read_text(&b"abc"[..], 3, "x").ok().as_deref(), Some("abc"));
        let err = read_text(std::io::repeat(0).take(1 << 21), 1 << 20, "stdin");
        assert!(matches!(err, Err(InputError::TooLarge { .. })), "{err:?}");
    }
}
