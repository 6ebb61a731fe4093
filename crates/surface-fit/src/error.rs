//! The crate's error type: what went wrong and where.

/// Everything that can go wrong while fitting or evaluating a surface.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SurfaceError {
    /// A coordinate or a value is NaN or infinite.
    #[error("{what} at row {row} is {value}, where a finite number is needed")]
    NonFinite {
        /// Which input (`"t"`, `"s"`, `"value column 2"`, ...).
        what: String,
        /// Zero-based row (point) index.
        row: usize,
        /// The offending value.
        value: f64,
    },
    /// Inputs whose lengths or shapes do not fit together.
    #[error("shape mismatch: {0}")]
    Shape(String),
    /// No data point at all.
    #[error("no data points to fit")]
    Empty,
    /// No value column to fit.
    #[error("no value column to fit")]
    NoValues,
    /// A smoother option outside its allowed range.
    #[error("invalid option {name}: {reason}")]
    InvalidOption {
        /// The option's name (`"degree"`, `"ridge"`, `"segments_t"`, ...).
        name: &'static str,
        /// Why it is not allowed.
        reason: String,
    },
    /// Fewer distinct (t, s) points than unknowns in the penalty-free part of the fit.
    #[error(
        "under-determined fit: {distinct} distinct (t, s) point(s) for {terms} terms; \
         use more points or a lower degree"
    )]
    Underdetermined {
        /// Number of distinct points seen (counting stops at `terms`).
        distinct: usize,
        /// Number of terms (unknowns) that must be determined.
        terms: usize,
    },
    /// Enough points, but placed so that the terms cannot be told apart
    /// (e.g. all on a line); a ridge > 0 makes the fit well defined.
    #[error(
        "rank-deficient sampling: the {terms} terms cannot be determined from these points \
         ({detail}); give a ridge > 0 or a lower degree"
    )]
    RankDeficient {
        /// Number of terms.
        terms: usize,
        /// What was measured (condition or pivot ratio).
        detail: String,
    },
    /// An output buffer of the wrong length.
    #[error("output slice '{what}' has length {got}, expected {expected}")]
    OutputLength {
        /// Which buffer.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The length needed (the number of value columns).
        expected: usize,
    },
    /// An evaluation point with a NaN or infinite coordinate.
    #[error("evaluation point (t = {t}, s = {s}) is not finite")]
    NonFinitePoint {
        /// The t coordinate.
        t: f64,
        /// The s coordinate.
        s: f64,
    },
    /// A stored surface whose parts do not fit together.
    #[error("invalid stored surface: {0}")]
    InvalidModel(String),
    /// A linear-algebra kernel failed where it should not have.
    #[error("numerical failure: {0}")]
    Numerical(String),
}
