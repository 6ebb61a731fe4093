//! `stiffness surface fit` (CONTRACT.md).

use std::path::PathBuf;

use clap::Args;

use crate::{CliError, Context};

/// Arguments of `stiffness surface fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// Data table: columns t, s, then one or more value columns.
    #[arg(long, value_name = "D.csv")]
    pub data: PathBuf,
    /// Polynomial degree (1..=20).
    #[arg(long, value_name = "DEGREE")]
    pub degree: usize,
    /// total: i + j <= degree; tensor: i, j <= degree.
    #[arg(long, default_value = "total", value_name = "total|tensor")]
    pub basis: String,
    /// Evaluation points: columns t, s.
    #[arg(long, value_name = "E.csv")]
    pub eval: PathBuf,
    /// Output: the fitted surfaces at the evaluation points.
    #[arg(long, value_name = "V.csv")]
    pub out: PathBuf,
}

/// Runs `surface fit`.
pub fn fit(_args: &FitArgs, _ctx: &Context) -> Result<(), CliError> {
    Err(CliError::other("surface fit is not implemented yet"))
}
