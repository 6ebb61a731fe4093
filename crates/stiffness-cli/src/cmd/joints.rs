//! `stiffness joints` (CONTRACT.md).

use std::path::PathBuf;

use clap::Args;

use crate::{CliError, Context};

/// Arguments of `stiffness joints`.
#[derive(Debug, Args)]
pub struct JointsArgs {
    /// Recorded markers: columns demo, time, marker, x, y, z.
    #[arg(long, value_name = "DEMOS.csv")]
    pub demos: PathBuf,
    /// Number of links of the chain.
    #[arg(long, value_name = "N")]
    pub links: usize,
    /// Output: one row per (demo, sample, link).
    #[arg(long, value_name = "JOINTS.csv")]
    pub out: PathBuf,
}

/// Runs `joints`.
pub fn run(_args: &JointsArgs, _ctx: &Context) -> Result<(), CliError> {
    Err(CliError::other("joints is not implemented yet"))
}
