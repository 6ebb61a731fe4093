//! The crate's error type: every failure says what was wrong and where.

use thiserror::Error;

/// Why a Riccati problem could not be solved.
///
/// Matrix names are the ones of docs/cli.md (`A`, `B`, `Q`, `R`, `terminal`,
/// `Q_seq[t]`, `sigmas[t]`), so a command line can pass the message on as is.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RiccatiError {
    /// A matrix does not have the shape the problem needs.
    #[error("{name} is {rows}x{cols}, expected {expected}")]
    Shape {
        /// The matrix at fault.
        name: String,
        /// Its number of rows.
        rows: usize,
        /// Its number of columns.
        cols: usize,
        /// What it should have been, e.g. `"3x3 (as A)"`.
        expected: String,
    },
    /// A matrix has no rows or no columns.
    #[error("{name} is empty")]
    Empty {
        /// The matrix or sequence at fault.
        name: String,
    },
    /// A NaN or an infinity where a finite number is needed.
    #[error("{name}[{row}][{col}] is not a finite number ({value})")]
    NonFinite {
        /// The matrix at fault.
        name: String,
        /// Zero-based row.
        row: usize,
        /// Zero-based column.
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// A weighting matrix that must be symmetric is not.
    #[error("{name} is not symmetric: entry [{row}][{col}] = {a} but [{col}][{row}] = {b}")]
    NotSymmetric {
        /// The matrix at fault.
        name: String,
        /// Zero-based row of the first mismatch.
        row: usize,
        /// Zero-based column of the first mismatch.
        col: usize,
        /// The entry at (row, col).
        a: f64,
        /// The entry at (col, row).
        b: f64,
    },
    /// A state weight that must be positive semi-definite has a negative eigenvalue.
    #[error("{name} is not positive semi-definite")]
    NotPositiveSemiDefinite {
        /// The matrix at fault.
        name: String,
    },
    /// A matrix that must be positive definite (R, a covariance) is not.
    #[error("{name} is not positive definite")]
    NotPositiveDefinite {
        /// The matrix at fault.
        name: String,
    },
    /// A scalar parameter is out of its range (dt <= 0, r <= 0, NaN, ...).
    #[error("{name} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// The parameter at fault.
        name: String,
        /// Its value.
        value: f64,
        /// What it should have been.
        reason: String,
    },
    /// (A, B) is not stabilisable: a mode of A that the controls cannot reach is
    /// unstable, so no feedback can stabilise the system.
    #[error(
        "(A, B) is not stabilisable: the mode of A with eigenvalue {re}{im:+}i is unstable and not controllable through B"
    )]
    NotStabilisable {
        /// Real part of the eigenvalue.
        re: f64,
        /// Imaginary part of the eigenvalue.
        im: f64,
    },
    /// (Q, A) is not detectable on the stability boundary: a mode of A on the
    /// imaginary axis (CARE) or unit circle (DARE) is invisible to Q, so the
    /// Hamiltonian (symplectic) spectrum touches the boundary and no stabilising
    /// solution exists.
    #[error(
        "(Q, A) is not detectable: the mode of A with eigenvalue {re}{im:+}i lies on the stability boundary and is not observable through Q, so no stabilising solution exists"
    )]
    NotDetectable {
        /// Real part of the eigenvalue.
        re: f64,
        /// Imaginary part of the eigenvalue.
        im: f64,
    },
    /// The iteration did not reach a stabilising solution.
    #[error("no stabilising solution found: {reason}")]
    NoSolution {
        /// What went wrong (method, iterations, residual).
        reason: String,
    },
}

impl RiccatiError {
    pub(crate) fn shape(name: &str, rows: usize, cols: usize, expected: String) -> Self {
        Self::Shape {
            name: name.to_string(),
            rows,
            cols,
            expected,
        }
    }

    pub(crate) fn invalid(name: &str, value: f64, reason: &str) -> Self {
        Self::InvalidParameter {
            name: name.to_string(),
            value,
            reason: reason.to_string(),
        }
    }

    pub(crate) fn no_solution(reason: impl Into<String>) -> Self {
        Self::NoSolution {
            reason: reason.into(),
        }
    }
}
