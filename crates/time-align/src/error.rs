//! Errors of the `time-align` crate.

use thiserror::Error;

/// Everything that can go wrong when building series, aligning them or
/// building warps. Each variant says what was wrong and where.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AlignError {
    /// A series has no samples, or its dimension is zero.
    #[error(
        "{what}: a series needs at least one sample of dimension >= 1 (got {len} values, dimension {dim})"
    )]
    Empty {
        /// Which series.
        what: String,
        /// Number of values given.
        len: usize,
        /// Dimension given.
        dim: usize,
    },
    /// The number of values is not a multiple of the dimension.
    #[error("{what}: {len} values is not a whole number of rows of dimension {dim}")]
    Shape {
        /// Which series.
        what: String,
        /// Number of values given.
        len: usize,
        /// Dimension given.
        dim: usize,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("non-finite value {value} in {what} at row {row}, column {col}")]
    NonFinite {
        /// Which input.
        what: String,
        /// Row (sample) index.
        row: usize,
        /// Column index.
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// Two inputs that must agree in dimension do not.
    #[error("dimension mismatch in {what}: {a} vs {b}")]
    DimensionMismatch {
        /// Which inputs.
        what: String,
        /// First dimension.
        a: usize,
        /// Second dimension.
        b: usize,
    },
    /// The Sakoe-Chiba band is outside (0, 1].
    #[error("invalid Sakoe-Chiba band {0}: it must be a fraction of the length in (0, 1]")]
    InvalidBand(f64),
    /// The band admits no monotone path between series of these lengths.
    #[error(
        "Sakoe-Chiba band {band} ({width} samples) is too narrow for series of lengths {n} and {m}: \
         a monotone path from (0, 0) to ({n}-1, {m}-1) needs a band of at least |n - m| = {need} samples \
         (band >= {min_band:.4})"
    )]
    BandTooNarrow {
        /// Band as given (fraction of the longer length).
        band: f64,
        /// Band half-width in samples.
        width: usize,
        /// Length of the first series.
        n: usize,
        /// Length of the second series.
        m: usize,
        /// Half-width needed.
        need: usize,
        /// Smallest band fraction that works.
        min_band: f64,
    },
    /// Knots of a warp are not a monotone map of [0, 1] onto [0, 1].
    #[error("invalid warp: {0}")]
    InvalidWarp(String),
    /// A parameter is out of its documented range.
    #[error("invalid parameter {name} = {value}: {expected}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// What is allowed.
        expected: &'static str,
    },
    /// Not enough series for the request.
    #[error("{what} needs at least {need} series, got {got}")]
    TooFewSeries {
        /// Which operation.
        what: &'static str,
        /// Minimum number.
        need: usize,
        /// Number given.
        got: usize,
    },
    /// A landmark could not be found in a series.
    #[error("no {what} found in {series}: {why}")]
    NoLandmark {
        /// Which landmark.
        what: &'static str,
        /// Which series.
        series: String,
        /// Why not.
        why: String,
    },
}
