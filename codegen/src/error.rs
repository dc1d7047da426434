//! The one error type: a complete one-line message, shown as is by the binary.

use std::fmt;

/// What went wrong, already prefixed with the file it concerns.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Error(String);

impl Error {
    /// An error with the complete message `message`.
    pub fn new(message: impl Into<String>) -> Self {
        Error(message.into())
    }

    /// The same error, prefixed with `context: `.
    #[must_use]
    pub fn context(self, context: impl fmt::Display) -> Self {
        Error(format!("{context}: {}", self.0))
    }

    /// The message, as the binary shows it.
    pub fn message(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Error {}

/// Builds an [`Error`] from format arguments and returns it.
macro_rules! bail {
    ($($arg:tt)*) => {
        return Err($crate::error::Error::new(format!($($arg)*)))
    };
}
pub(crate) use bail;
