//! Gaussian mixture regression (GMR): condition a Gaussian mixture on some of
//! its dimensions (the inputs) and predict the others (the outputs).
//!
//! A mixture `Σ_i π_i N(μ_i, Σ_i)` over `ξ = [ξ^I; ξ^O]`, with each mean and
//! covariance split into input and output blocks, gives at a query `ξ^I` the
//! conditional distribution of PAPER.md eq. (1)-(3):
//!
//! * eq. (1): `P(ξ^O | ξ^I) = Σ_i h_i(ξ^I) N(μ̂_i^O(ξ^I), Σ̂_i^O)`,
//! * eq. (2): `μ̂_i^O(ξ^I) = μ_i^O + Σ_i^OI (Σ_i^I)⁻¹ (ξ^I − μ_i^I)` and
//!   `Σ̂_i^O = Σ_i^O − Σ_i^OI (Σ_i^I)⁻¹ Σ_i^IO`,
//! * eq. (3): `h_i(ξ^I) = π_i N(ξ^I | μ_i^I, Σ_i^I) / Σ_k π_k N(ξ^I | μ_k^I, Σ_k^I)`,
//!   computed here by log-sum-exp, so that queries thousands of standard
//!   deviations from every component still give the nearest component's
//!   answer instead of 0/0.
//!
//! and its moment-matched single Gaussian (eq. 4, corrected: the printed eq. 4
//! uses the unconditioned `Σ_i^O`, `μ_i^O`; the exact moments of eq. 1 use the
//! conditional ones):
//! `μ̂ = Σ_i h_i μ̂_i`, `Σ̂ = Σ_i h_i Σ̂_i^O + Σ_i h_i (μ̂_i − μ̂)(μ̂_i − μ̂)ᵀ`
//! (the centred form: the uncentred `Σ h_i μ̂_i μ̂_iᵀ − μ̂ μ̂ᵀ` cancels badly far
//! from the data).
//!
//! Everything that does not depend on the query is computed once in
//! [`Conditioner::new`]; a query then costs `O(K (I² + I O + O²))` flops in
//! plain loops and allocates nothing through [`Conditioner::predict_into`].
//!
//! ```
//! use faer::mat;
//! use gmm_em::GaussianMixture;
//! use gmr::Conditioner;
//!
//! // One 2-D Gaussian with correlation 0.5: E[y | x] = 0.5 x, Var = 0.75.
//! let gmm = GaussianMixture::new(
//!     vec![1.0],
//!     vec![vec![0.0, 0.0]],
//!     vec![mat![[1.0, 0.5], [0.5, 1.0]]],
//! )?;
//! let cond = Conditioner::new(&gmm, &[0])?;
//! let p = cond.predict(&[2.0])?;
//! assert!((p.mean[0] - 1.0).abs() < 1e-12);
//! assert!((p.cov[0] - 0.75).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod batch;
mod conditioner;
mod error;
mod kernel;
mod moments;

pub use batch::BatchPrediction;
pub use conditioner::{ConditionalMixture, Conditioner, Prediction, Workspace};
pub use error::GmrError;
