//! `stiffness import` (docs/cli.md, docs/inputs.md): motion-capture trials
//! (C3D, wide CSV) to one DEMOS.csv, one demo per file in the order given,
//! markers ordered as `--markers` lists them (base first).
//!
//! The written file is checked as `learn` checks DEMOS.csv before it is
//! written, so a trial `learn` would refuse is refused here too, with the
//! same words; gaps are rows left out, as an occluded marker in DEMOS.csv.

use std::path::PathBuf;

use clap::Args;
use serde_json::json;

use super::recordings::{MocapOptions, read_source};
use crate::CliError;
use crate::output::{check_out_file, format_csv, print_summary, write_atomic};

/// Arguments of `stiffness import`.
#[derive(Debug, Args)]
pub struct ImportArgs {
    /// Output: the long DEMOS.csv (demo, time, marker, x, y, z in metres).
    #[arg(long, value_name = "DEMOS.csv")]
    pub out: PathBuf,
    /// Which markers, in which unit.
    #[command(flatten)]
    pub mocap: MocapOptions,
    /// Motion-capture trials, one demonstration per file (C3D, wide CSV).
    #[arg(value_name = "FILES", required = true, num_args = 1..)]
    pub files: Vec<PathBuf>,
}

/// Runs `import`.
pub fn run(args: &ImportArgs) -> Result<(), CliError> {
    check_out_file("--out", &args.out)?;
    let source = read_source("FILES", &args.files, &args.mocap)?;
    if source.trials.is_empty() {
        return Err(CliError::input(format!(
            "{}: already a DEMOS.csv; import reads motion-capture files (C3D, wide CSV)",
            args.files[0].display()
        )));
    }
    let table = &source.table;
    let file = stiffness_io::demos::from_table(table)?;
    let (rec, reader_warnings) = (file.recordings, file.warnings);
    let text = format_csv(
        &args.out.display().to_string(),
        &table.header,
        table.iter_rows(),
    )?;
    for w in source.warnings.iter().chain(&reader_warnings) {
        eprintln!("warning: {w}");
    }
    write_atomic(&args.out, text.as_bytes())?;
    let trials = &source.trials;
    print_summary(&json!({
        "demos": rec.demos.len(),
        "markers": rec.n_markers,
        "labels": trials[0].labels,
        "frames": trials.iter().map(|t| t.n_frames()).sum::<usize>(),
        "gaps": trials.iter().map(|t| t.n_gaps()).sum::<usize>(),
        "rows": table.rows,
        "files": trials.iter().map(file_summary).collect::<Vec<_>>(),
        "out": args.out.display().to_string(),
    }))
}

/// One file's entry in the summary: its name, frames and (C3D) frame rate.
fn file_summary(trial: &mocap_import::Trial) -> serde_json::Value {
    let mut entry = json!({"file": trial.source_name, "frames": trial.n_frames()});
    if let Some(rate) = trial.frame_rate {
        entry["frame_rate_hz"] = json!(rate);
    }
    entry
}
