//! A `learn` (or `demo`) output folder read back (docs/outputs.md): its
//! `summary.json`, its model file (`model.cbor` or `model.json`) and its
//! `stiffness.csv`, each through this crate's reader, checked against the
//! folder's manifest and against each other.
//!
//! Every error is an [`Error::Input`] naming the folder or the file: a
//! missing folder, a folder without `summary.json` (not a learn output), a
//! summary that is not a JSON object, no model file, a file that does not
//! match the manifest (changed or damaged since `learn` wrote it), a model
//! or table the readers refuse, a `stiffness.csv` without the columns of the
//! stiffness maps or on another grid than the model's.

use std::path::{Path, PathBuf};

use serde_json::{Map, Value};
use stiffness_learn::Grid;

use crate::model::{self, ModelFile};
use crate::outdir::{SUMMARY, sha256_hex};
use crate::table::{self, Table};
use crate::{Error, read_file};

/// Name of the stiffness table in a learn folder.
pub const STIFFNESS_CSV: &str = "stiffness.csv";
/// The model file names a learn folder may hold, in the order looked for.
pub const MODEL_FILES: [&str; 2] = ["model.cbor", "model.json"];

/// The largest file of each kind [`read_run`] reads, in bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunLimits {
    /// `summary.json`.
    pub summary_bytes: u64,
    /// The model file.
    pub model_bytes: u64,
    /// `stiffness.csv`.
    pub csv_bytes: u64,
}

/// A learn output folder, read and checked.
#[derive(Debug, Clone)]
pub struct LearnRun {
    /// The folder as given.
    pub dir: PathBuf,
    /// Its `summary.json`.
    pub summary: Map<String, Value>,
    /// The model file's name in the folder (`model.cbor` or `model.json`).
    pub model_file: String,
    /// The model.
    pub model: ModelFile,
    /// Its `stiffness.csv`, rows t-major over the model's grid.
    pub stiffness: Table,
}

impl LearnRun {
    /// Column `name` of `stiffness.csv` as a grid over the model's (t, s)
    /// grid; an error naming the file when there is no such column.
    pub fn map(&self, name: &str) -> Result<Grid<f64>, Error> {
        let j = self.stiffness.column_index(name)?;
        let (nt, ns) = (
            self.model.model.grid_t().len(),
            self.model.model.grid_s().len(),
        );
        Grid::new(nt, ns, self.stiffness.column(j))
            .map_err(|e| Error::input(format!("{}: column '{name}': {e}", self.stiffness.source)))
    }
}

/// The columns of `stiffness.csv` a run must have (besides `t` and `s`).
pub fn map_columns() -> Vec<String> {
    let mut cols = vec!["kp_t_norm".to_string(), "kp_s_norm".to_string()];
    for sys in ["kp_t", "kp_s"] {
        cols.extend(
            stiffness_learn::JOINT_NAMES
                .iter()
                .map(|n| format!("{sys}_{n}")),
        );
    }
    cols
}

fn not_a_run(dir: &Path, why: &str) -> Error {
    Error::input(format!(
        "{}: {why}: not a learn output folder (learn writes summary.json, stiffness.csv and \
         model.cbor or model.json)",
        dir.display()
    ))
}

/// The manifest's `(bytes, sha256)` of `file`, if the summary lists it.
fn manifest_entry<'a>(summary: &'a Map<String, Value>, file: &str) -> Option<(u64, &'a str)> {
    summary
        .get("manifest")?
        .as_array()?
        .iter()
        .find(|e| e.get("file").and_then(Value::as_str) == Some(file))
        .and_then(|e| Some((e.get("bytes")?.as_u64()?, e.get("sha256")?.as_str()?)))
}

/// Reads `file` of the folder and checks it against the manifest (when the
/// manifest lists it).
fn read_checked(
    dir: &Path,
    summary: &Map<String, Value>,
    file: &str,
    max_bytes: u64,
) -> Result<Vec<u8>, Error> {
    let path = dir.join(file);
    let bytes = read_file(&path, max_bytes)?;
    if let Some((size, sha)) = manifest_entry(summary, file)
        && (size != bytes.len() as u64 || sha256_hex(&bytes) != sha)
    {
        return Err(Error::input(format!(
            "{}: does not match the folder's manifest in summary.json ({} bytes, {size} listed): \
             changed or damaged since learn wrote it",
            path.display(),
            bytes.len()
        )));
    }
    Ok(bytes)
}

/// Reads the learn output folder `dir` (see the module docs for what is
/// checked).
pub fn read_run(dir: &Path, limits: &RunLimits) -> Result<LearnRun, Error> {
    if !dir.exists() {
        return Err(Error::input(format!("{}: no such folder", dir.display())));
    }
    if !dir.is_dir() {
        return Err(Error::input(format!(
            "{}: not a folder (give a folder that learn wrote)",
            dir.display()
        )));
    }
    let summary_path = dir.join(SUMMARY);
    if !summary_path.is_file() {
        return Err(not_a_run(dir, "no summary.json"));
    }
    let text = read_file(&summary_path, limits.summary_bytes)?;
    let summary = match serde_json::from_slice::<Value>(&text) {
        Ok(Value::Object(map)) => map,
        Ok(_) => {
            return Err(Error::input(format!(
                "{}: not a JSON object",
                summary_path.display()
            )));
        }
        Err(e) => {
            return Err(Error::input(format!(
                "{}: not valid JSON: {e}",
                summary_path.display()
            )));
        }
    };
    let named = summary
        .get("model_file")
        .and_then(Value::as_str)
        .filter(|f| MODEL_FILES.contains(f));
    let model_file = match named {
        Some(f) => f.to_string(),
        None => MODEL_FILES
            .iter()
            .find(|f| dir.join(f).is_file())
            .map(|f| (*f).to_string())
            .ok_or_else(|| not_a_run(dir, "no model.cbor or model.json"))?,
    };
    if !dir.join(&model_file).is_file() {
        return Err(not_a_run(
            dir,
            &format!("summary.json names {model_file}, which is missing"),
        ));
    }
    let bytes = read_checked(dir, &summary, &model_file, limits.model_bytes)?;
    let model = model::read_bytes(&bytes, &dir.join(&model_file).display().to_string())?;
    if !dir.join(STIFFNESS_CSV).is_file() {
        return Err(not_a_run(dir, "no stiffness.csv"));
    }
    let bytes = read_checked(dir, &summary, STIFFNESS_CSV, limits.csv_bytes)?;
    let csv_path = dir.join(STIFFNESS_CSV).display().to_string();
    let stiffness = table::parse_table(&bytes, &csv_path)?;
    check_grid(&stiffness, &model, &dir.join(&model_file))?;
    let run = LearnRun {
        dir: dir.to_path_buf(),
        summary,
        model_file,
        model,
        stiffness,
    };
    for c in map_columns() {
        run.stiffness.column_index(&c)?;
    }
    Ok(run)
}

/// `stiffness.csv`'s `t` and `s` columns are the model's grid, t-major.
fn check_grid(table: &Table, model: &ModelFile, model_path: &Path) -> Result<(), Error> {
    let (gt, gs) = (model.model.grid_t(), model.model.grid_s());
    let (it, is) = (table.column_index("t")?, table.column_index("s")?);
    let mismatch = |what: String| {
        Error::input(format!(
            "{}: {what}, but {} has a {} x {} grid: the files come from different runs",
            table.source,
            model_path.display(),
            gt.len(),
            gs.len()
        ))
    };
    if table.rows != gt.len() * gs.len() {
        return Err(mismatch(format!("{} data rows", table.rows)));
    }
    let (t, s) = (table.column(it), table.column(is));
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1.0);
    for (k, (tv, sv)) in t.iter().zip(&s).enumerate() {
        let (i, j) = (k / gs.len(), k % gs.len());
        if !close(*tv, gt[i]) || !close(*sv, gs[j]) {
            return Err(mismatch(format!(
                "line {}: (t, s) = ({tv}, {sv}) where the grid has ({}, {})",
                table.lines.get(k).copied().unwrap_or(0),
                gt[i],
                gs[j]
            )));
        }
    }
    Ok(())
}
