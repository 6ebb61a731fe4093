//! The readers of stiffness-io under the run's memory limit: each input
//! file is checked against the limit before it is read (docs/limits.md),
//! and the reader is given the largest size the limit allows.

use std::path::Path;

use continuum_kinematics::Recordings;
use gmm_em::GaussianMixture;
use stiffness_io::table::Table;

use crate::CliError;
use crate::memory::{CSV_FACTOR, MODEL_FACTOR, check_input_file, input_limit};

/// A numeric CSV table (the caller has checked its size for its option).
pub fn read_table(path: &Path) -> Result<Table, CliError> {
    Ok(stiffness_io::table::read_path(
        path,
        input_limit(CSV_FACTOR),
    )?)
}

/// DEMOS.csv as recordings; prints a `warning:` line per demo that had
/// incomplete samples, once the whole file is validated.
pub fn read_demos(path: &Path) -> Result<Recordings, CliError> {
    let file = stiffness_io::demos::read_path(path, input_limit(CSV_FACTOR))?;
    for w in file.warnings {
        eprintln!("warning: {w}");
    }
    Ok(file.recordings)
}

/// A Gaussian mixture model file, size-checked, and its column names.
pub fn read_gmm(path: &Path) -> Result<(GaussianMixture, Option<Vec<String>>), CliError> {
    check_input_file("model file", path, MODEL_FACTOR)?;
    let file = stiffness_io::gmm::read_path(path, input_limit(MODEL_FACTOR))?;
    Ok((file.model, file.columns))
}

/// Writes a Gaussian mixture model file (JSON or CBOR by its extension).
pub fn write_gmm(
    path: &Path,
    model: &GaussianMixture,
    columns: Option<&[String]>,
) -> Result<(), CliError> {
    Ok(stiffness_io::gmm::write_path(path, model, columns)?)
}
