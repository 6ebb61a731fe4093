#![doc = include_str!("../README.md")]
//!
//! ## API
//!
//! * [`GaussianMixture`]: a validated model (private parameters, cached
//!   Cholesky factors and log normalisers); [`log_density`](GaussianMixture::log_density),
//!   [`log_density_batch`](GaussianMixture::log_density_batch),
//!   [`avg_log_likelihood`](GaussianMixture::avg_log_likelihood),
//!   [`responsibilities`](GaussianMixture::responsibilities),
//!   [`bic`](GaussianMixture::bic), [`sample`](GaussianMixture::sample),
//!   [`marginal`](GaussianMixture::marginal).
//! * [`fit`] (or [`fit_cancellable`], stoppable from another thread) with an [`EmConfig`] ([`Init::KMeans`], [`Init::Time`],
//!   [`Init::Given`]) returns a [`FitResult`]; [`Stepper`] runs EM one
//!   iteration at a time; [`bic`] and [`n_parameters`] from a likelihood.
//! * With the `serde` feature: `to_json` / `from_json` / `to_cbor` /
//!   `from_cbor` and `ModelFile`, the model file schema of docs/cli.md,
//!   validated on read.
//! * Every failure is a [`GmmError`] that says what and where.

#![deny(missing_docs)]

mod density;
mod em;
mod error;
pub mod fastexp;
mod init;
#[cfg(feature = "serde")]
mod io;
mod kernel;
mod model;
mod sample;
mod select;
pub mod simd;

pub use density::{bic, n_parameters};
pub use em::{EmConfig, FitResult, Init, Stepper, fit, fit_cancellable};
pub use error::GmmError;
#[cfg(feature = "serde")]
pub use io::{FORMAT_NAME, FORMAT_VERSION, ModelFile, from_cbor, from_json, to_cbor, to_json};
pub use model::{GaussianMixture, SYMMETRY_RTOL, WEIGHT_SUM_TOL};
pub use select::{Criterion, Selection, SelectionResult, WarmStart, aic, select_components};
