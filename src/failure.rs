//! The one mapping from an error to the program's exit status and message,
//! and the one writer of messages to stderr.

use std::fmt;
use std::io::Write;

use dfacs_core::{Classified, Kind};

/// Exit status of refused input.
pub const BAD_INPUT: u8 = 2;
/// Exit status of a complete run that breaks its requirement, with
/// `--fail-on-violation`.
pub const VIOLATION: u8 = 3;
/// Exit status of a run stopped by a signal without a number on record
/// (SIGINT's, as a shell reports it).
pub const INTERRUPTED: u8 = 130;

/// Why a command failed: the kind decides the exit status, the message is
/// the one line on stderr.
#[derive(Debug)]
pub struct Failure {
    pub kind: Kind,
    pub message: String,
    /// A complete run that broke its requirement ([`VIOLATION`]).
    pub violation: bool,
}

impl Failure {
    pub fn new(kind: Kind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
            violation: false,
        }
    }

    /// A complete run that breaks its requirement (exit status 3).
    pub fn violation(message: impl Into<String>) -> Self {
        Self {
            violation: true,
            ..Self::failed(message)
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

    /// The process exit status: 128 + the signal's number for a run a
    /// signal stopped.
    pub fn exit_code(&self) -> u8 {
        if self.violation {
            return VIOLATION;
        }
        match self.kind {
            Kind::Input => BAD_INPUT,
            Kind::Failure => 1,
            Kind::Interrupted => crate::stop_flags::received()
                .and_then(|s| u8::try_from(128 + s).ok())
                .unwrap_or(INTERRUPTED),
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Writes `dfacs: LEVEL: MESSAGE` to stderr as one line: control
/// characters escaped and each backquoted echo of the input cut to about
/// 100 characters. A closed stderr is no reason to fail (or to panic): the
/// exit status still says what happened.
pub fn report(level: &str, message: &str) {
    let line = format!("dfacs: {level}: {}\n", one_line(message));
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
}

/// `message` with control characters escaped and every `quoted` span cut to
/// [`dfacs_core::error::ECHO_CHARS`] characters.
fn one_line(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(4096));
    for (i, part) in message.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        if i % 2 == 1 {
            out += &dfacs_core::error::Echo(part).to_string();
        } else {
            for c in part.chars() {
                if c.is_control() {
                    out.extend(c.escape_default());
                } else {
                    out.push(c);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::one_line;

    #[test]
    fn messages_are_one_short_line() {
        let long = "m".repeat(500);
        let line = one_line(&format!(
            "unknown variant `{long}`, expected `a`\n\u{1b}[0m"
        ));
        assert!(line.len() < 200, "{line}");
        assert!(!line.contains('\n') && !line.contains('\u{1b}'), "{line:?}");
        assert!(line.ends_with("expected `a`\\n\\u{1b}[0m"), "{line}");
    }
}
