//! Learned stiffness model files (docs/outputs.md, `model.cbor` and
//! `model.json`): CBOR or JSON, told apart by content, read into a validated
//! [`Model`], and `stiffness.csv`, the table of the stiffness maps.

use std::path::Path;

use stiffness_learn::{LearnError, Model, ModelFormat, NormKind};

use crate::Error;
use crate::output::format_csv;

/// A model read from a file, and the encoding its content had.
#[derive(Debug, Clone)]
pub struct ModelFile {
    /// The validated model.
    pub model: Model,
    /// CBOR or JSON.
    pub format: ModelFormat,
}

/// Reads and validates a learned model file of at most `max_bytes` bytes
/// (CBOR or JSON by content). A missing, too large, malformed or
/// inconsistent file is an [`Error::Input`] naming the file:
/// `PATH: not a stiffness model file: ...`.
pub fn read_path(path: &Path, max_bytes: u64) -> Result<ModelFile, Error> {
    let bytes = crate::read_file(path, max_bytes)?;
    read_bytes(&bytes, &path.display().to_string())
}

/// Reads and validates model bytes (CBOR or JSON by content); `source` names
/// them in messages.
pub fn read_bytes(bytes: &[u8], source: &str) -> Result<ModelFile, Error> {
    let model = Model::from_bytes(bytes).map_err(|e| match e {
        LearnError::ModelFile(m) => Error::input_at(source, m),
        other => Error::input_at(source, other),
    })?;
    // A model was read, so the content had one of the two encodings.
    Ok(ModelFile {
        model,
        format: ModelFormat::sniff(bytes).unwrap_or_default(),
    })
}

/// The bytes of a model file in `format`.
pub fn to_bytes(model: &Model, format: ModelFormat) -> Result<Vec<u8>, Error> {
    model.to_bytes(format).map_err(Error::other)
}

/// `stiffness.csv` of a model (the columns of
/// [`stiffness_learn::stiffness_table`]: one row per grid point, the four
/// norms by `norm`, the stiffness diagonals, the GMR mean and standard
/// deviation); numbers in their shortest round-trip form, never NaN or
/// infinity (an [`Error::Other`] naming the row and column instead).
pub fn stiffness_csv(model: &Model, norm: NormKind) -> Result<String, Error> {
    let (header, rows) = stiffness_learn::stiffness_table(model, norm);
    format_csv("stiffness.csv", &header, rows.iter().map(Vec::as_slice))
}
