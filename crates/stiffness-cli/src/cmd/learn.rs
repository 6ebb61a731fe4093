//! `stiffness learn`, `stiffness demo` and `stiffness reproduce` (CONTRACT.md).

use std::path::PathBuf;

use clap::Args;

use crate::{CliError, Context};

/// Arguments of `stiffness learn`.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// Recorded markers: columns demo, time, marker, x, y, z.
    #[arg(long, value_name = "DEMOS.csv")]
    pub demos: PathBuf,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Arguments of `stiffness demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Random seed of the synthetic demonstrations.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Arguments of `stiffness reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Learned model (model.cbor written by learn).
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Output: one row per (time, marker).
    #[arg(long, value_name = "TRAJ.csv")]
    pub out: PathBuf,
}

/// Runs `learn`.
pub fn learn(_args: &LearnArgs, _ctx: &Context) -> Result<(), CliError> {
    Err(CliError::other("learn is not implemented yet"))
}

/// Runs `demo`.
pub fn demo(_args: &DemoArgs, _ctx: &Context) -> Result<(), CliError> {
    Err(CliError::other("demo is not implemented yet"))
}

/// Runs `reproduce`.
pub fn reproduce(_args: &ReproduceArgs, _ctx: &Context) -> Result<(), CliError> {
    Err(CliError::other("reproduce is not implemented yet"))
}
