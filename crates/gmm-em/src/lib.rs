//! Gaussian mixture models with full covariances, fitted by expectation-maximisation.
//!
//! This crate implements PAPER.md section 2.1: the mixture density
//!
//! > P(ξ) = Σ_k π_k N(ξ | μ_k, Σ_k), with
//! > N(ξ | μ, Σ) = (2π)^(-D/2) |Σ|^(-1/2) exp(-½ (ξ-μ)ᵀ Σ⁻¹ (ξ-μ)),
//!
//! and the EM iteration that fits it: the E-step h_{n,i} = π_i N(ξ_n | i) /
//! Σ_k π_k N(ξ_n | k), and the M-step π_i = Σ_n h_{n,i} / N,
//! μ_i = Σ_n h_{n,i} ξ_n / Σ_n h_{n,i},
//! Σ_i = Σ_n h_{n,i} (ξ_n - μ_i)(ξ_n - μ_i)ᵀ / Σ_n h_{n,i} (+ reg · I).
//!
//! * [`GaussianMixture`]: a validated model (caches Cholesky factors and log
//!   normalisers); [`log_density`](GaussianMixture::log_density),
//!   [`log_density_batch`](GaussianMixture::log_density_batch),
//!   [`avg_log_likelihood`](GaussianMixture::avg_log_likelihood),
//!   [`responsibilities`](GaussianMixture::responsibilities),
//!   [`bic`](GaussianMixture::bic), [`sample`](GaussianMixture::sample),
//!   [`marginal`](GaussianMixture::marginal).
//! * [`fit`] with an [`EmConfig`] ([`Init::KMeans`], [`Init::Time`],
//!   [`Init::Given`]) returns a [`FitResult`]; [`Stepper`] runs EM one
//!   iteration at a time.
//! * [`to_json`] / [`from_json`] / [`to_cbor`] / [`from_cbor`]: the model
//!   file schema of CONTRACT.md, validated on read.
//!
//! Everything is computed in log space through the Cholesky factors
//! (Σ⁻¹ is never formed), with log-sum-exp, so far points and tiny variances
//! give finite answers. The iteration semantics are scikit-learn's (see
//! [`fit`]); results are bit-identical for a given seed, whatever the number
//! of threads. docs/gmm-em.md has the details and the benchmark numbers.
//!
//! ```
//! use gmm_em::{EmConfig, GaussianMixture, Init, fit};
//! use faer::mat;
//!
//! let truth = GaussianMixture::new(
//!     vec![0.4, 0.6],
//!     vec![vec![-3.0, 0.0], vec![3.0, 1.0]],
//!     vec![mat![[1.0, 0.2], [0.2, 0.5]], mat![[0.7, 0.0], [0.0, 1.2]]],
//! )?;
//! let x = truth.sample_seeded(2000, 1);
//! let cfg = EmConfig { components: 2, init: Init::KMeans, n_init: 2, ..EmConfig::default() };
//! let res = fit(x.as_ref(), &cfg)?;
//! assert!(res.avg_log_likelihood > truth.avg_log_likelihood(x.as_ref())? - 0.01);
//! let text = gmm_em::to_json(&res.model, None)?;
//! assert_eq!(gmm_em::from_json(&text)?.model.means(), res.model.means());
//! # Ok::<(), gmm_em::GmmError>(())
//! ```

mod density;
mod em;
mod error;
pub mod fastexp;
mod init;
mod io;
mod kernel;
mod model;
mod sample;
pub mod simd;

pub use density::{bic, n_parameters};
pub use em::{EmConfig, FitResult, Init, Stepper, fit};
pub use error::GmmError;
pub use init::{KMEANS_MAX_ITER, KMEANS_TOL};
pub use io::{FORMAT_NAME, FORMAT_VERSION, ModelFile, from_cbor, from_json, to_cbor, to_json};
pub use model::{GaussianMixture, SYMMETRY_RTOL, WEIGHT_SUM_TOL, cholesky_lower};
