//! The one error of a run, at every door: its kind (refused input, a
//! failure while running or writing, an interrupt) and its message.

use core::fmt;

use dfacs_core::{Classified, Kind};

/// Why a run did not give its result: the kind decides the exit status
/// (2, 1, 128 + the signal) and the Python exception, the message is the
/// one line a user reads.
#[derive(Clone, Debug, PartialEq)]
pub struct Error {
    /// Input, failure or interrupted.
    pub kind: Kind,
    /// The one line a user reads.
    pub message: String,
}

impl Error {
    /// An error of `kind` saying `message`.
    pub fn new(kind: Kind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
        }
    }

    /// Refused input.
    pub fn input(message: impl Into<String>) -> Self {
        Self::new(Kind::Input, message)
    }

    /// A run, its analysis or its files failed.
    pub fn failed(message: impl Into<String>) -> Self {
        Self::new(Kind::Failure, message)
    }

    /// Any classified error, its kind kept, with its own message.
    pub fn of(error: &(impl Classified + fmt::Display)) -> Self {
        Self::new(error.kind(), error.to_string())
    }

    /// The same error, its message prefixed with `context: `.
    #[must_use]
    pub fn prefixed(self, context: &str) -> Self {
        Self {
            message: format!("{context}: {}", self.message),
            ..self
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

impl Classified for Error {
    fn kind(&self) -> Kind {
        self.kind
    }
}
