//! The command line's error: a message and whether it is the user's input at fault.

use std::fmt;

/// An error that ends a command: printed as one `error:` line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CliError {
    /// Bad usage or bad input data (exit status 2).
    Input(String),
    /// Any other failure (exit status 1).
    Other(String),
}

impl CliError {
    /// Bad usage or input: exit status 2.
    pub fn input(msg: impl fmt::Display) -> Self {
        Self::Input(msg.to_string())
    }

    /// Any other failure: exit status 1.
    pub fn other(msg: impl fmt::Display) -> Self {
        Self::Other(msg.to_string())
    }

    /// Bad input, prefixed with where it was found (a file name, a field).
    pub fn input_at(place: impl fmt::Display, msg: impl fmt::Display) -> Self {
        Self::Input(format!("{place}: {msg}"))
    }

    /// The process exit status for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Input(_) => 2,
            Self::Other(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Input(m) | Self::Other(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for CliError {}

impl From<stiffness_io::Error> for CliError {
    fn from(e: stiffness_io::Error) -> Self {
        match e {
            stiffness_io::Error::Input(m) => Self::Input(m),
            stiffness_io::Error::Other(m) => Self::Other(m),
        }
    }
}
