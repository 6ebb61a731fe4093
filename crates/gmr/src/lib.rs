#![doc = include_str!("../README.md")]
//!
//! ## API
//!
//! * [`Conditioner::new`] prepares a [`gmm_em::GaussianMixture`] for
//!   regression from a list of input dimensions onto all the others (in
//!   increasing order).
//! * [`Conditioner::predict`] returns the moment-matched [`Prediction`] of one
//!   query; [`Conditioner::predict_into`] writes it into caller buffers with a
//!   reusable [`Workspace`] (no allocation); [`Conditioner::predict_batch`]
//!   answers many queries at once as a [`BatchPrediction`].
//! * [`Conditioner::conditional_mixture`] returns the full
//!   [`ConditionalMixture`] of eq. (1), whose
//!   [`moments`](ConditionalMixture::moments) are the prediction.
//! * Every failure is a [`GmrError`] that says what and where (query index,
//!   input position, component).

#![deny(missing_docs)]

mod batch;
mod conditioner;
mod error;
mod kernel;
mod moments;

pub use batch::BatchPrediction;
pub use conditioner::{ConditionalMixture, Conditioner, Prediction, Workspace};
pub use error::GmrError;
