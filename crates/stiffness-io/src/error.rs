//! The error of every reader and writer: a message, and whether the input is
//! at fault.

use std::fmt;

/// An error of a reader or writer of this crate, printed as one line that
/// says what went wrong and where (file, line, column or field).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Error {
    /// The input is at fault: a missing, unreadable, malformed or
    /// inconsistent file, or one larger than the input limit passed in.
    #[error("{0}")]
    Input(String),
    /// Anything else: a file that cannot be written, an internal error (a
    /// NaN or infinity about to be written).
    #[error("{0}")]
    Other(String),
}

impl Error {
    /// Bad input.
    pub fn input(msg: impl fmt::Display) -> Self {
        Self::Input(msg.to_string())
    }

    /// Any other failure.
    pub fn other(msg: impl fmt::Display) -> Self {
        Self::Other(msg.to_string())
    }

    /// Bad input, prefixed with where it was found (a file name, a field).
    pub fn input_at(place: impl fmt::Display, msg: impl fmt::Display) -> Self {
        Self::Input(format!("{place}: {msg}"))
    }

    /// Whether the input is at fault (a command line maps this to exit
    /// status 2, anything else to 1).
    pub fn is_input(&self) -> bool {
        matches!(self, Self::Input(_))
    }

    /// The message.
    pub fn message(&self) -> &str {
        match self {
            Self::Input(m) | Self::Other(m) => m,
        }
    }
}

/// The result of this crate's readers and writers.
pub type Result<T, E = Error> = std::result::Result<T, E>;
