//! Gaussian mixture models with full covariances, fitted by expectation-maximisation.
//!
//! (The crate-level documentation, the equations of PAPER.md section 2.1 and a
//! doc-test example are written with the EM implementation.)

mod density;
mod em;
mod error;
mod init;
mod io;
mod kernel;
mod model;
mod sample;

pub use density::{bic, n_parameters};
pub use em::{EmConfig, FitResult, Init, Stepper, fit};
pub use error::GmmError;
pub use init::{KMEANS_MAX_ITER, KMEANS_TOL};
pub use io::{FORMAT_NAME, FORMAT_VERSION, ModelFile, from_cbor, from_json, to_cbor, to_json};
pub use model::{GaussianMixture, SYMMETRY_RTOL, WEIGHT_SUM_TOL, cholesky_lower};
