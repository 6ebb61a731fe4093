//! The one error type of the crate.

/// Why a report could not be rendered.
///
/// Every variant names the input field (as a path such as `joints[2].mean[3, 7]`)
/// or the figure concerned, so the caller can tell the user what to fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReportError {
    /// A field of the [`ReportInput`](crate::ReportInput) is missing, mis-sized or out of range.
    #[error("invalid report input: {field}: {reason}")]
    Invalid {
        /// Path of the offending field, e.g. `kp_t_norm` or `demos[3].markers[10]`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Drawing a figure failed inside the plotting library (not expected for valid input).
    #[error("could not draw figure `{figure}`: {message}")]
    Draw {
        /// File stem of the figure, e.g. `stiffness_maps`.
        figure: String,
        /// The plotting library's message.
        message: String,
    },
}

impl ReportError {
    /// Shorthand for [`ReportError::Invalid`].
    pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Invalid {
            field: field.into(),
            reason: reason.into(),
        }
    }
}
