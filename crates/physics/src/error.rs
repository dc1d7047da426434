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
    fn kind(&self) -> Kind;
}
