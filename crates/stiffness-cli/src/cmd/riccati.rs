//! `stiffness riccati` (CONTRACT.md).

use std::path::PathBuf;

use clap::Args;

use crate::{CliError, Context};

/// Arguments of `stiffness riccati`.
#[derive(Debug, Args)]
pub struct RiccatiArgs {
    /// Problem file (JSON): kind care|dare|finite-discrete|finite-continuous and its matrices.
    #[arg(long, value_name = "P.json")]
    pub problem: PathBuf,
    /// Solution file (JSON).
    #[arg(long, value_name = "S.json")]
    pub out: PathBuf,
}

/// Runs `riccati`.
pub fn run(_args: &RiccatiArgs, _ctx: &Context) -> Result<(), CliError> {
    Err(CliError::other("riccati is not implemented yet"))
}
