//! What kind of failure an error is, so that a program above the library
//! maps every error of every crate to an outcome in one place.

/// The kind of an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// The input is refused: a bad file, value or setting, named.
    Input,
    /// A valid input failed while running (a non-finite state, a collapsed
    /// step, a file that cannot be written).
    Failure,
    /// The run was asked to stop (a stop flag, a signal).
    Interrupted,
}

/// An error that says which [`Kind`] it is.
pub trait Classified {
    /// Which kind of failure this error is.
    fn kind(&self) -> Kind;
}

/// A number in a message, in shortest round-trip form: plain decimals for
/// magnitudes from 1e-4 to below 1e15 (`0.3`, `-12`), scientific beyond
/// (`-1e-12`, `1e300`), never hundreds of zeros.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl core::fmt::Display for Num {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let v = self.0;
        if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// Most characters of a user's text echoed in a message.
pub const ECHO_CHARS: usize = 100;

/// A user's text in a message: at most [`ECHO_CHARS`] characters, control
/// characters (terminal escapes, newlines) written as escapes, so that a
/// message stays one short line whatever the input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Echo<'a>(pub &'a str);

impl core::fmt::Display for Echo<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let mut chars = self.0.chars();
        for c in chars.by_ref().take(ECHO_CHARS) {
            if c.is_control() {
                write!(f, "{}", c.escape_default())?;
            } else {
                write!(f, "{c}")?;
            }
        }
        let rest = chars.count();
        if rest > 0 {
            write!(f, "... ({rest} more characters)")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        for (v, text) in [
            (0.3, "0.3"),
            (-1e-12, "-1e-12"),
            (1e-300, "1e-300"),
            (1e300, "1e300"),
            (12.0, "12"),
            (0.0, "0"),
        ] {
            assert_eq!(Num(v).to_string(), text);
        }
    }

    #[test]
    fn echoes_are_short_and_escaped() {
        assert_eq!(Echo("a\u{1b}[31m\nb").to_string(), "a\\u{1b}[31m\\nb");
        let long = "x".repeat(150);
        assert_eq!(
            Echo(&long).to_string(),
            format!("{}... (50 more characters)", "x".repeat(100))
        );
    }
}
