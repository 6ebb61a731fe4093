//! Where `learn` and `import` get their demonstrations: one DEMOS.csv, or
//! motion-capture trials (C3D, wide CSV; one demonstration per file) read by
//! `mocap-import` (docs/inputs.md), through stiffness-io's `source` (shared
//! with the Python package).

use std::path::PathBuf;

use clap::Args;
use mocap_import::Units;
use stiffness_io::naming::Naming;
use stiffness_io::source::MocapChoice;
pub use stiffness_io::source::Source;

use crate::{CliError, memory};

/// The recordings options shared by `learn` and `import`.
#[derive(Debug, Args)]
pub struct MocapOptions {
    /// Motion-capture markers to keep, by label, base first (C3D and wide
    /// CSV; default: every labelled marker in the file's order, with a
    /// warning that lists it).
    #[arg(long, value_name = "L1,L2,...", value_delimiter = ',')]
    pub markers: Option<Vec<String>>,
    /// Unit of motion-capture coordinates: mm, cm or m (C3D: default its
    /// POINT:UNITS; wide CSV: default m).
    #[arg(long, value_name = "UNIT")]
    pub units: Option<Units>,
}

/// Reads `--demos FILES...`: one DEMOS.csv, or one or more motion-capture
/// files; anything else (two DEMOS.csv files, a mix) is bad input.
pub fn read_source(
    option: &str,
    paths: &[PathBuf],
    mocap: &MocapOptions,
) -> Result<Source, CliError> {
    let choice = MocapChoice {
        markers: mocap.markers.clone(),
        units: mocap.units,
    };
    Ok(stiffness_io::source::read_source(
        option,
        paths,
        &choice,
        &memory::limit(),
        Naming::Cli,
    )?)
}
