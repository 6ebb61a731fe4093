//! `stiffness gmm fit` and `stiffness gmm loglik` (CONTRACT.md).

use std::path::PathBuf;

use clap::Args;

use crate::{CliError, Context};

/// Arguments of `stiffness gmm fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// Data table; every column is a dimension of the model.
    #[arg(long, value_name = "X.csv")]
    pub data: PathBuf,
    /// Number of components K.
    #[arg(long, value_name = "K")]
    pub components: usize,
    /// Output model (.json or .cbor).
    #[arg(long, value_name = "MODEL")]
    pub out: PathBuf,
    /// kmeans (k-means++ then k-means), time (equal-count bins along the first
    /// column), or a model file to start from.
    #[arg(long, default_value = "kmeans", value_name = "kmeans|time|MODEL_FILE")]
    pub init: String,
    /// Random seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Number of seeded starts; the best final likelihood is kept.
    #[arg(long, default_value_t = 1, value_name = "M")]
    pub n_init: usize,
    /// Maximum number of EM iterations.
    #[arg(long, default_value_t = 100, value_name = "N")]
    pub max_iter: usize,
    /// Stop when the average log-likelihood changes by less than this.
    #[arg(long, default_value_t = 1e-3, value_name = "T")]
    pub tol: f64,
    /// Added to every covariance diagonal in each M-step.
    #[arg(long, default_value_t = 1e-6, value_name = "R")]
    pub reg: f64,
}

/// Arguments of `stiffness gmm loglik`.
#[derive(Debug, Args)]
pub struct LoglikArgs {
    /// Model file (.json or .cbor).
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Data table with one column per model dimension.
    #[arg(long, value_name = "X.csv")]
    pub data: PathBuf,
}

/// Runs `gmm fit`.
pub fn fit(_args: &FitArgs, _ctx: &Context) -> Result<(), CliError> {
    Err(CliError::other("gmm fit is not implemented yet"))
}

/// Runs `gmm loglik`.
pub fn loglik(_args: &LoglikArgs, _ctx: &Context) -> Result<(), CliError> {
    Err(CliError::other("gmm loglik is not implemented yet"))
}
