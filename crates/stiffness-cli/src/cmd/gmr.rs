//! `stiffness gmr` (CONTRACT.md).

use std::path::PathBuf;

use clap::Args;

use crate::{CliError, Context};

/// Arguments of `stiffness gmr`.
#[derive(Debug, Args)]
pub struct GmrArgs {
    /// Model file (.json or .cbor).
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Zero-based input dimensions, comma separated (e.g. 0,1).
    #[arg(long, value_name = "I")]
    pub inputs: String,
    /// Query table, one column per input in the order of --inputs.
    #[arg(long, value_name = "Q.csv")]
    pub query: PathBuf,
    /// Output table: means then row-major covariances.
    #[arg(long, value_name = "P.csv")]
    pub out: PathBuf,
}

/// Runs `gmr`.
pub fn run(_args: &GmrArgs, _ctx: &Context) -> Result<(), CliError> {
    Err(CliError::other("gmr is not implemented yet"))
}
