//! Gaussian mixture models with full covariances, fitted by expectation-maximisation.
//!
//! (The crate-level documentation, the equations of PAPER.md section 2.1 and a
//! doc-test example are written with the EM implementation.)

mod error;
mod io;
mod model;

pub use error::GmmError;
pub use io::{FORMAT_NAME, FORMAT_VERSION, ModelFile, from_cbor, from_json, to_cbor, to_json};
pub use model::{GaussianMixture, SYMMETRY_RTOL, WEIGHT_SUM_TOL, cholesky_lower};
