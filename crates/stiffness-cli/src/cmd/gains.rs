//! `stiffness gains --model M --out DIR` (docs/cli.md, docs/outputs.md): the
//! full stiffness and damping matrices of both dynamical systems at every
//! grid point, in the physical units of the joint variables, as NPY arrays
//! (`t.npy`, `s.npy`, `kp_t.npy`, `kv_t.npy`, `kp_s.npy`, `kv_s.npy`) and a
//! long CSV table (`gains.csv`), written as one folder with a manifest (the
//! formats are stiffness-io's [`stiffness_io::gains`]).
//!
//! Also the reader of learned model files shared with `reproduce`
//! ([`read_model`]): CBOR or JSON, told apart by content.

use std::path::{Path, PathBuf};

use clap::Args;
use serde_json::json;
use stiffness_learn::{JOINT_NAMES, Model, ModelFormat};

use crate::CliError;
use crate::outdir::{self, OutDir};
use crate::output::print_summary;

/// Arguments of `stiffness gains`.
#[derive(Debug, Args)]
pub struct GainsArgs {
    /// Learned model (model.cbor or model.json written by learn; the
    /// encoding is read from the content, not the name).
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Output folder (created if missing; written whole or not at all).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Reads and validates a learned model file (CBOR or JSON by content) and
/// says which encoding it was. A missing, malformed or inconsistent file is
/// bad input naming the file: `PATH: not a stiffness model file: ...`.
pub fn read_model(path: &Path) -> Result<(Model, ModelFormat), CliError> {
    use crate::memory::{MODEL_FACTOR, check_input_file, input_limit};
    check_input_file("--model", path, MODEL_FACTOR)?;
    let file = stiffness_io::model::read_path(path, input_limit(MODEL_FACTOR))?;
    Ok((file.model, file.format))
}

/// Runs `gains`.
pub fn run(args: &GainsArgs) -> Result<(), CliError> {
    let (model, format) = read_model(&args.model)?;
    let files = stiffness_io::gains::export(&model)?;
    let (nt, ns) = (model.grid_t().len(), model.grid_s().len());
    let lqr = &model.settings().lqr;
    let mut summary = json!({
        "grid_t": nt,
        "grid_s": ns,
        "terminal": lqr.terminal.name(),
        "horizon": lqr.horizon.name(),
        "links": model.links(),
        "duration_s": model.duration_s(),
        "order": JOINT_NAMES,
        "model_format": format.name(),
    });
    let mut dir = OutDir::begin(&args.out, &outdir::GAINS)?;
    if let Some(w) = dir.foreign_warning() {
        eprintln!("warning: {w}");
    }
    for (name, bytes) in &files {
        dir.write(name, bytes)?;
    }
    dir.commit(&mut summary)?;
    print_summary(&summary)
}
