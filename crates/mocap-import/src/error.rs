//! The one error type of the crate: what went wrong, in which file.

/// Why a trial could not be read. Every variant names the file (its path as
/// given, or the name passed with the bytes).
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The file could not be read from disk.
    #[error("cannot read {source_name}: {error}")]
    Io {
        /// The file.
        source_name: String,
        /// The operating system's reason.
        #[source]
        error: std::io::Error,
    },
    /// The file is larger than the caller's limit.
    #[error("{source_name}: {bytes} bytes is more than the input limit of {limit} bytes")]
    TooLarge {
        /// The file.
        source_name: String,
        /// Its size.
        bytes: u64,
        /// The limit passed in [`ImportSettings::max_bytes`](crate::ImportSettings::max_bytes).
        limit: u64,
    },
    /// The bytes are neither a C3D file nor a wide CSV export.
    #[error(
        "{source_name}: not a C3D file or a wide CSV export (expected a C3D header, or a CSV header with a time column and <marker>_x/_y/_z columns)"
    )]
    UnknownFormat {
        /// The file.
        source_name: String,
    },
    /// The content is malformed: a corrupt or truncated C3D, a CSV row that
    /// is not numbers, a missing parameter.
    #[error("{source_name}: {message}")]
    Malformed {
        /// The file.
        source_name: String,
        /// What is wrong, and where in the file.
        message: String,
    },
    /// A requested marker label is not in the file.
    #[error("{source_name}: no marker labelled '{label}' (the file has: {available})")]
    NoSuchMarker {
        /// The file.
        source_name: String,
        /// The label asked for.
        label: String,
        /// The labels the file has, comma-separated.
        available: String,
    },
    /// The trials of one task hold different markers.
    #[error("{source_name}: its markers ({these}) differ from those of {first_name} ({first})")]
    DifferentMarkers {
        /// The file that differs.
        source_name: String,
        /// Its markers.
        these: String,
        /// The first file.
        first_name: String,
        /// The first file's markers.
        first: String,
    },
    /// A setting is out of its range (an empty or repeated marker label).
    #[error("{0}")]
    Settings(String),
}

impl ImportError {
    pub(crate) fn malformed(source_name: &str, message: impl Into<String>) -> ImportError {
        ImportError::Malformed {
            source_name: source_name.to_string(),
            message: message.into(),
        }
    }
}
