//! Errors of the `gmr` crate.

use thiserror::Error;

/// Everything that can go wrong when building a [`crate::Conditioner`] or
/// asking it a query. Each variant says what was wrong and where.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GmrError {
    /// No input dimension was given.
    #[error("no input dimensions given: at least one is needed")]
    NoInputs,
    /// An input dimension appears twice.
    #[error("input dimension {index} is listed twice")]
    RepeatedInput {
        /// The repeated dimension.
        index: usize,
    },
    /// An input dimension is not a dimension of the model.
    #[error("input dimension {index} is out of range: the model has {dim} dimensions (0..={max})", max = dim - 1)]
    InputOutOfRange {
        /// The offending dimension.
        index: usize,
        /// The model's dimension D.
        dim: usize,
    },
    /// Every dimension is an input: there is nothing left to predict.
    #[error("all {dim} dimensions of the model are inputs: no output dimension is left")]
    NoOutputs {
        /// The model's dimension D.
        dim: usize,
    },
    /// The input block of a component's covariance is not positive definite.
    #[error("the input block of the covariance of component {component} is not positive definite")]
    InputBlockNotPositiveDefinite {
        /// Component index.
        component: usize,
    },
    /// A slice handed to a query has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    LengthMismatch {
        /// Which argument.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A query value is NaN or infinite.
    #[error("query {query}, input {input}: value {value} is not finite")]
    NonFiniteQuery {
        /// Query (row) index, 0 for a single query.
        query: usize,
        /// Position within the query (0..I).
        input: usize,
        /// The offending value.
        value: f64,
    },
    /// The query is so far from every component (squared Mahalanobis
    /// distance beyond the range of `f64`, about 1e154 standard deviations)
    /// that the answer is not representable.
    #[error(
        "query {query} is too far from every component: the prediction is not representable in f64"
    )]
    NotRepresentable {
        /// Query (row) index, 0 for a single query.
        query: usize,
    },
}
