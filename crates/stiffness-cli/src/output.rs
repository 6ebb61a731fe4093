//! The command's one JSON summary on standard output; files are written by
//! stiffness-io's [`stiffness_io::output`] (re-exported here).

use serde_json::Value;

pub use stiffness_io::output::{
    check_json_finite, check_out_file, format_csv, write_atomic, write_csv,
};

use crate::CliError;

/// Prints the command's summary: exactly one JSON object on standard output,
/// after checking that it holds only finite numbers.
pub fn print_summary(summary: &Value) -> Result<(), CliError> {
    Ok(stiffness_io::output::print_summary(summary)?)
}
