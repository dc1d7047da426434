//! The one mapping from an error to the program's exit status and message.

use std::fmt;

use dfacs_core::{Classified, Kind};

/// Exit status of refused input.
pub const BAD_INPUT: u8 = 2;
/// Exit status of a run stopped by SIGINT, as a shell reports it.
pub const INTERRUPTED: u8 = 130;

/// Why a command failed: the kind decides the exit status, the message is
/// the one line on stderr.
#[derive(Debug)]
pub struct Failure {
    pub kind: Kind,
    pub message: String,
}

impl Failure {
    pub fn new(kind: Kind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
        }
    }

    /// Refused input (exit status 2).
    pub fn input(message: impl Into<String>) -> Self {
        Self::new(Kind::Input, message)
    }

    /// A run or its files failed (exit status 1).
    pub fn failed(message: impl Into<String>) -> Self {
        Self::new(Kind::Failure, message)
    }

    /// Any classified error, with its own message.
    pub fn of(error: &(impl Classified + fmt::Display)) -> Self {
        Self::new(error.kind(), error.to_string())
    }

    /// The same failure, its message prefixed with `context: `.
    #[must_use]
    pub fn prefixed(self, context: &str) -> Self {
        Self {
            message: format!("{context}: {}", self.message),
            ..self
        }
    }

    /// The process exit status.
    pub fn exit_code(&self) -> u8 {
        match self.kind {
            Kind::Input => BAD_INPUT,
            Kind::Failure => 1,
            Kind::Interrupted => INTERRUPTED,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}
