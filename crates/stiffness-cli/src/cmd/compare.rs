//! `stiffness compare RUN_A RUN_B --out DIR` (docs/cli.md, docs/outputs.md):
//! two `learn` (or `demo`) output folders side by side. Each run is read back
//! with stiffness-io's readers ([`stiffness_io::learn_run`]: summary.json,
//! the model file, stiffness.csv, checked against the manifest and each
//! other); the page, the common grid and the differences are
//! stiffness-report's ([`stiffness_report::compare`]). Writes `compare.html`,
//! `figures/*.svg` and `summary.json` as one folder with a manifest.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use serde_json::{Map, Value, json};
use stiffness_io::learn_run::{LearnRun, RunLimits, read_run};
use stiffness_learn::JOINT_NAMES;
use stiffness_report::compare::{
    AxisSource, Cell, CommonGrid, CompareInput, CompareRow, CompareRun, Comparison, MapDifference,
    common_grid, render_compare,
};

use crate::CliError;
use crate::memory::{CSV_FACTOR, JSON_FACTOR, MODEL_FACTOR, input_limit};
use crate::outdir::{FolderKind, OutDir, SUMMARY};
use crate::output::print_summary;

/// Name of the page.
pub const PAGE: &str = "compare.html";

/// `compare`'s folder.
pub const COMPARE: FolderKind = FolderKind {
    command: "compare",
    owned: &[PAGE, "figures/*", SUMMARY],
};

/// Arguments of `stiffness compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Run A: a folder that `learn` or `demo` wrote (differences are B - A).
    #[arg(value_name = "RUN_A")]
    pub run_a: PathBuf,
    /// Run B: another such folder.
    #[arg(value_name = "RUN_B")]
    pub run_b: PathBuf,
    /// Output folder (created if missing; written whole or not at all); not
    /// one of the runs.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// No `compare: DIR/compare.html` line on standard error.
    #[arg(long)]
    pub quiet: bool,
}

/// Unit of kp_s_norm (as in the report).
const KP_S_UNIT: &str = "1/(unit arm index)²";

/// Reads one run, its errors naming the file.
fn read(dir: &Path) -> Result<LearnRun, CliError> {
    let limits = RunLimits {
        summary_bytes: input_limit(JSON_FACTOR),
        model_bytes: input_limit(MODEL_FACTOR),
        csv_bytes: input_limit(CSV_FACTOR),
    };
    Ok(read_run(dir, &limits)?)
}

/// The output folder may be neither run, nor inside a run's `figures/`, nor
/// another learn folder (its summary.json and figures would be replaced).
fn check_out(out: &Path, runs: [&Path; 2]) -> Result<(), CliError> {
    let Ok(target) = std::fs::canonicalize(out) else {
        return Ok(()); // not there yet: it is created
    };
    for run in runs {
        if std::fs::canonicalize(run).is_ok_and(|r| r == target) {
            return Err(CliError::input(format!(
                "--out {}: is the run folder {}; give a folder of its own for the comparison",
                out.display(),
                run.display()
            )));
        }
    }
    if let Some(f) = ["stiffness.csv", "model.cbor", "model.json"]
        .iter()
        .find(|f| target.join(f).exists())
    {
        return Err(CliError::input(format!(
            "--out {}: holds a learn run ({f}); give a folder of its own for the comparison",
            out.display()
        )));
    }
    Ok(())
}

/// One value of a flattened summary.
fn leaf(v: &Value) -> Cell {
    match v {
        Value::Number(n) => n
            .as_f64()
            .map_or_else(|| Cell::Text(n.to_string()), Cell::Number),
        Value::String(s) => Cell::Text(s.clone()),
        Value::Array(items) => Cell::Text(
            items
                .iter()
                .map(|x| x.as_str().map_or_else(|| x.to_string(), str::to_string))
                .collect::<Vec<_>>()
                .join("; "),
        ),
        other => Cell::Text(other.to_string()),
    }
}

/// Flattens JSON into `(name, value)` pairs: object keys joined by dots,
/// lists of objects by index (`em_starts[0].iterations`), lists of plain
/// values as one text; the `manifest` (hashes, always different) is left out.
fn flatten(prefix: &str, value: &Value, out: &mut Vec<(String, Cell)>) {
    match value {
        Value::Object(map) if !map.is_empty() => {
            for (k, v) in map {
                if prefix.is_empty() && k == "manifest" {
                    continue;
                }
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        }
        Value::Array(items) if !items.is_empty() && items.iter().all(Value::is_object) => {
            for (i, v) in items.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), v, out);
            }
        }
        v => out.push((prefix.to_string(), leaf(v))),
    }
}

/// Whether a summary key is a wall-clock time.
fn is_timing(name: &str) -> bool {
    name.ends_with("_seconds") || name.starts_with("stage_seconds.")
}

/// The rows of two flattened values: A's names in order, then B's others.
fn rows(a: &Value, b: &Value) -> Vec<CompareRow> {
    let (mut fa, mut fb) = (Vec::new(), Vec::new());
    flatten("", a, &mut fa);
    flatten("", b, &mut fb);
    let mut out: Vec<CompareRow> = fa
        .iter()
        .map(|(name, va)| {
            let vb = fb
                .iter()
                .find(|(n, _)| n == name)
                .map_or(Cell::Missing, |(_, v)| v.clone());
            CompareRow {
                timing: is_timing(name),
                ..CompareRow::new(name.clone(), va.clone(), vb)
            }
        })
        .collect();
    for (name, vb) in fb {
        if !fa.iter().any(|(n, _)| *n == name) {
            out.push(CompareRow {
                timing: is_timing(&name),
                ..CompareRow::new(name, Cell::Missing, vb)
            });
        }
    }
    out
}

/// A run's settings as stored in its model file, as JSON.
fn settings_json(run: &LearnRun) -> Result<Value, CliError> {
    serde_json::to_value(run.model.model.settings())
        .map_err(|e| CliError::other(format!("cannot list the settings of the model: {e}")))
}

/// A run's maps for the page.
fn compare_run(run: &LearnRun) -> Result<CompareRun, CliError> {
    let m = &run.model.model;
    let diag = |sys: &str| -> Result<Vec<_>, CliError> {
        JOINT_NAMES
            .iter()
            .map(|n| run.map(&format!("{sys}_{n}")).map_err(CliError::from))
            .collect()
    };
    Ok(CompareRun {
        name: run.dir.display().to_string(),
        grid_t: m.grid_t().to_vec(),
        grid_s: m.grid_s().to_vec(),
        explore_end: Some(m.settings().explore_end()),
        kp_t_norm: run.map("kp_t_norm")?,
        kp_s_norm: run.map("kp_s_norm")?,
        kp_t_diag: diag("kp_t")?,
        kp_s_diag: diag("kp_s")?,
    })
}

/// What the reader should know before the figures.
fn comparison_warnings(a: &LearnRun, b: &LearnRun) -> Vec<String> {
    let (ma, mb) = (&a.model.model, &b.model.model);
    let mut w = Vec::new();
    let same_dir = std::fs::canonicalize(&a.dir)
        .ok()
        .zip(std::fs::canonicalize(&b.dir).ok())
        .is_some_and(|(x, y)| x == y);
    if same_dir {
        w.push("RUN_A and RUN_B are the same folder: every difference is zero".to_string());
    }
    let (na, nb) = (ma.settings().norm, mb.settings().norm);
    if na != nb {
        w.push(format!(
            "the runs use different --norm ({na} in A, {nb} in B): their kp_t_norm and kp_s_norm \
             are different measures of the same stiffness matrices, so their difference mixes \
             the two; the diagonals (the last figure) compare directly"
        ));
    }
    let (da, db) = (ma.duration_s(), mb.duration_s());
    if (da - db).abs() > 0.01 * da.max(db) {
        w.push(format!(
            "the runs' tasks last {} s (A) and {} s (B): they are compared over normalised task \
             time t, and kp_t_norm (1/s²) depends on the time scale",
            stiffness_learn::show(da),
            stiffness_learn::show(db)
        ));
    }
    w
}

/// A resampling warning, once the common grid is known.
fn grid_warning(grid: &CommonGrid, a: &LearnRun, b: &LearnRun) -> Option<String> {
    let size = |r: &LearnRun| {
        let m = &r.model.model;
        format!("{} links x {} times", m.grid_s().len(), m.grid_t().len())
    };
    let which = match (grid.resamples_a(), grid.resamples_b()) {
        (false, false) => return None,
        (true, false) => "run A's maps were",
        (false, true) => "run B's maps were",
        (true, true) => "both runs' maps were",
    };
    Some(format!(
        "the runs were learned on different grids (A: {}, B: {}): {which} resampled bilinearly \
         onto a common grid of {} s values x {} t values; values between a run's own grid \
         points are interpolated",
        size(a),
        size(b),
        grid.s.len(),
        grid.t.len()
    ))
}

fn difference_json(d: &MapDifference) -> Value {
    json!({
        "max_abs_difference": d.max_abs,
        "mean_abs_difference": d.mean_abs,
        "max_at": {"t": d.max_at[0], "s": d.max_at[1]},
        "mean_a": d.mean_a,
        "mean_b": d.mean_b,
    })
}

fn cell_json(c: &Cell) -> Value {
    match c {
        Cell::Missing => Value::Null,
        Cell::Number(v) => json!(v),
        Cell::Text(t) => json!(t),
    }
}

/// summary.json of the comparison (docs/outputs.md).
fn summary_json(args: &CompareArgs, input: &CompareInput, c: &Comparison, seconds: f64) -> Value {
    let resampled: Vec<&str> = [("a", c.grid.resamples_a()), ("b", c.grid.resamples_b())]
        .into_iter()
        .filter_map(|(n, r)| r.then_some(n))
        .collect();
    let numeric: Map<String, Value> = input
        .summary
        .iter()
        .filter_map(|r| {
            let d = r.difference()?;
            let (Cell::Number(a), Cell::Number(b)) = (&r.a, &r.b) else {
                return None;
            };
            Some((r.name.clone(), json!({"a": a, "b": b, "difference": d})))
        })
        .collect();
    let differs: Vec<&str> = input
        .summary
        .iter()
        .filter(|r| !r.timing && r.differs())
        .map(|r| r.name.as_str())
        .collect();
    // A value missing in one run is left out of its side (JSON null is not
    // allowed in the output).
    let settings: Map<String, Value> = input
        .settings
        .iter()
        .filter(|r| r.differs())
        .map(|r| {
            let mut side = Map::new();
            for (k, v) in [("a", &r.a), ("b", &r.b)] {
                if !matches!(v, Cell::Missing) {
                    side.insert(k.into(), cell_json(v));
                }
            }
            (r.name.clone(), Value::Object(side))
        })
        .collect();
    json!({
        "run_a": args.run_a.display().to_string(),
        "run_b": args.run_b.display().to_string(),
        "page": PAGE,
        "grid": {
            "nt": c.grid.t.len(),
            "ns": c.grid.s.len(),
            "t_from": name(c.grid.t_from),
            "s_from": name(c.grid.s_from),
            "resampled": resampled,
        },
        "kp_t_norm": difference_json(&c.kp_t_norm),
        "kp_s_norm": difference_json(&c.kp_s_norm),
        "summary": numeric,
        "summary_differs": differs,
        "settings_differ": settings,
        "warnings": input.warnings,
        "compare_seconds": seconds,
    })
}

fn name(s: AxisSource) -> &'static str {
    s.name()
}

/// Runs `compare`.
pub fn run(args: &CompareArgs) -> Result<(), CliError> {
    let a = read(&args.run_a)?;
    let b = read(&args.run_b)?;
    check_out(&args.out, [&args.run_a, &args.run_b])?;
    let clock = Instant::now();
    let mut input = CompareInput {
        title: "Comparing two learning runs".into(),
        joint_names: JOINT_NAMES.iter().map(|n| (*n).to_string()).collect(),
        kp_s_unit: KP_S_UNIT.into(),
        a: compare_run(&a)?,
        b: compare_run(&b)?,
        summary: rows(
            &Value::Object(a.summary.clone()),
            &Value::Object(b.summary.clone()),
        ),
        settings: rows(&settings_json(&a)?, &settings_json(&b)?),
        warnings: comparison_warnings(&a, &b),
    };
    // The common grid first: a refusal is the user's input, and a
    // resampling is a warning on the page too.
    let grid = common_grid(
        (&input.a.grid_t, &input.a.grid_s),
        (&input.b.grid_t, &input.b.grid_s),
    )
    .map_err(|e| {
        CliError::input(format!(
            "cannot compare {} and {}: {e}",
            args.run_a.display(),
            args.run_b.display()
        ))
    })?;
    if let Some(w) = grid_warning(&grid, &a, &b) {
        input.warnings.push(w);
    }
    let page = render_compare(&input).map_err(|e| match e {
        stiffness_report::ReportError::Invalid { .. } => CliError::input(format!(
            "cannot compare {} and {}: {e}",
            args.run_a.display(),
            args.run_b.display()
        )),
        e => CliError::other(format!("compare page: {e}")),
    })?;
    let mut summary = summary_json(
        args,
        &input,
        &page.comparison,
        clock.elapsed().as_secs_f64(),
    );
    let mut dir = OutDir::begin(&args.out, &COMPARE)?;
    for w in input.warnings.iter().chain(dir.foreign_warning().as_ref()) {
        eprintln!("warning: {w}");
    }
    dir.write(PAGE, page.html.as_bytes())?;
    for (name, bytes) in &page.files {
        dir.write(name, bytes)?;
    }
    dir.commit(&mut summary)?;
    print_summary(&summary)?;
    if !args.quiet {
        eprintln!("compare: {}", args.out.join(PAGE).display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summaries_flatten_to_dotted_rows() {
        let a = json!({"x": 1.5, "o": {"k": "v", "n": 2}, "l": [{"i": 1}, {"i": 2}],
                       "w": ["one", "two"], "manifest": [{"file": "f"}], "learn_seconds": 3});
        let b = json!({"x": 2.5, "o": {"k": "v"}, "l": [{"i": 1}], "w": [], "y": true,
                       "learn_seconds": 4});
        let r = rows(&a, &b);
        let names: Vec<&str> = r.iter().map(|r| r.name.as_str()).collect();
        // serde_json's maps are sorted by key.
        assert_eq!(
            names,
            [
                "l[0].i",
                "l[1].i",
                "learn_seconds",
                "o.k",
                "o.n",
                "w",
                "x",
                "y"
            ]
        );
        assert_eq!(r[6].difference(), Some(1.0));
        assert!(!r[3].differs() && r[4].differs() && matches!(r[4].b, Cell::Missing));
        assert_eq!(r[5].a, Cell::Text("one; two".into()));
        assert!(r[2].timing && !r[6].timing);
        assert!(matches!(r[7].a, Cell::Missing));
    }
}
