//! Errors of the `gmm-em` crate.

use thiserror::Error;

/// Everything that can go wrong when building, reading or fitting a mixture.
///
/// Each variant says what was wrong and where (component, dimension, row).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GmmError {
    /// A mixture needs at least one component.
    #[error("a mixture needs at least one component (got K = 0)")]
    NoComponents,
    /// Dimensions that should agree do not.
    #[error("dimension mismatch in {what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// Which part of the input disagrees.
        what: String,
        /// The dimension implied by the rest of the model or data.
        expected: usize,
        /// The dimension found.
        got: usize,
    },
    /// A number that must be finite is NaN or infinite.
    #[error("non-finite value {value} in {what}")]
    NonFinite {
        /// Where the value sits.
        what: String,
        /// The offending value.
        value: f64,
    },
    /// A weight is negative, or the weights do not sum to one.
    #[error("invalid weights: {0}")]
    InvalidWeights(String),
    /// A covariance matrix is not symmetric.
    #[error("covariance of component {component} is not symmetric at [{row}][{col}]: {a} vs {b}")]
    NotSymmetric {
        /// Component index.
        component: usize,
        /// Row of the first offending entry.
        row: usize,
        /// Column of the first offending entry.
        col: usize,
        /// Entry at (row, col).
        a: f64,
        /// Entry at (col, row).
        b: f64,
    },
    /// A covariance matrix is not positive definite.
    #[error("covariance of component {component} is not positive definite")]
    NotPositiveDefinite {
        /// Component index.
        component: usize,
    },
    /// The data set is empty or too small for the request.
    #[error("invalid data: {0}")]
    InvalidData(String),
    /// A configuration value is out of range.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// An M-step produced a covariance that is not positive definite (only
    /// possible with `reg = 0`, or a regulariser too small for the data's scale).
    #[error(
        "component {component} collapsed in EM {stage}: its covariance is not positive definite; use a larger --reg (regulariser) or fewer components"
    )]
    SingularCovariance {
        /// Component index.
        component: usize,
        /// Where it happened ("initialisation" or "iteration N").
        stage: String,
    },
    /// The fit was stopped through the cancel flag of
    /// [`fit_cancellable`](crate::fit_cancellable).
    #[error("the fit was cancelled before EM iteration {iteration}")]
    Cancelled {
        /// The iteration that would have run next (0: before a start).
        iteration: usize,
    },
    /// A serialised model could not be read.
    #[error("invalid model file: {0}")]
    Format(String),
}
