//! Every warning of `learn` through the binary: the same sentence as a
//! `warning:` line on standard error, in summary.json's `warnings` and (where
//! a report is written) in report.html; the `report: PATH` line; and the tip
//! metrics of the summary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_stiffness")
}

fn planar() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/arm/planar/DEMOS.csv")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stiffness-warn-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A small, quick `learn` (8 links, 40 grid times) into `out` with `extra` options.
fn learn(demos: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(bin())
        .args(["--threads", "1", "learn", "--demos"])
        .arg(demos)
        .arg("--out")
        .arg(out)
        .args(["--links", "8", "--grid-t", "40"])
        .args(extra)
        .output()
        .expect("runs")
}

/// The summary of a successful run and its standard error.
fn ok(run: &Output) -> (Value, String) {
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    assert!(run.status.success(), "{stderr}");
    let summary = serde_json::from_slice(&run.stdout).expect("one JSON summary");
    (summary, stderr)
}

/// The one warning containing `needle`: in the summary, and the same text
/// on a `warning:` line of standard error. Returns it.
fn warned(summary: &Value, stderr: &str, needle: &str) -> String {
    let list: Vec<&str> = summary["warnings"]
        .as_array()
        .expect("a warnings list")
        .iter()
        .map(|w| w.as_str().expect("a string"))
        .collect();
    let found: Vec<&&str> = list.iter().filter(|w| w.contains(needle)).collect();
    assert_eq!(found.len(), 1, "'{needle}' in {list:?}");
    let text = found[0].to_string();
    assert!(
        stderr.lines().any(|l| l == format!("warning: {text}")),
        "'{text}' not on standard error:\n{stderr}"
    );
    text
}

/// The planar recordings with each line passed through `edit` (None drops it).
fn edited_planar(name: &str, edit: impl Fn(usize, &str) -> Option<String>) -> PathBuf {
    let text = std::fs::read_to_string(planar()).expect("fixture");
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        if let Some(l) = edit(i, line) {
            out.push_str(&l);
            out.push('\n');
        }
    }
    let path =
        std::env::temp_dir().join(format!("stiffness-warn-{name}-{}.csv", std::process::id()));
    std::fs::write(&path, out).expect("writes");
    path
}

/// Column index of `name` in the planar header.
fn column(name: &str) -> usize {
    let text = std::fs::read_to_string(planar()).expect("fixture");
    let header = text.lines().next().expect("header");
    header
        .split(',')
        .position(|c| c.trim() == name)
        .expect("column")
}

#[test]
fn capped_components_warn_in_summary_stderr_and_report() {
    let out = scratch("capped");
    let (s, err) = ok(&learn(&planar(), &out, &["--components", "200"]));
    assert_eq!(s["components_requested"], 200);
    let used = s["components"].as_u64().expect("K");
    assert!(used < 200);
    let w = warned(&s, &err, "GMM components");
    assert!(
        w.contains("200 requested") && w.contains(&format!("{used} used")),
        "{w}"
    );
    let html = std::fs::read_to_string(out.join("report.html")).expect("report");
    assert!(html.contains("Warnings of the run"), "no warnings box");
    assert!(html.contains("200 requested"), "warning not in the report");
    // stderr is not a terminal here: the report's path is still printed, last
    let report_line = format!("report: {}", out.join("report.html").display());
    assert_eq!(err.lines().last(), Some(report_line.as_str()), "{err}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn em_at_max_iter_warns_with_the_last_change_and_the_tolerance() {
    let out = scratch("em");
    let (s, err) = ok(&learn(
        &planar(),
        &out,
        &["--max-iter", "2", "--tol", "1e-9", "--no-report"],
    ));
    assert_eq!(s["gmm_converged"], false);
    let w = warned(&s, &err, "EM stopped");
    assert!(
        w.contains("--max-iter 2") && w.contains("changed by") && w.contains("1e-9"),
        "{w}"
    );
    // no report written: no report line
    assert!(!err.contains("report: "), "{err}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn quiet_runs_without_warnings_print_nothing_and_list_none() {
    let out = scratch("quiet");
    let (s, err) = ok(&learn(&planar(), &out, &["--components", "20", "--quiet"]));
    assert_eq!(s["warnings"], serde_json::json!([]));
    assert_eq!(err, "", "--quiet and no warning: standard error is empty");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn skipped_samples_name_the_demo_and_count_them() {
    // Drop two marker rows of one sample of the first demo.
    let (demo_col, time_col) = (column("demo"), column("time"));
    let text = std::fs::read_to_string(planar()).expect("fixture");
    let first: Vec<&str> = text.lines().nth(1).expect("a row").split(',').collect();
    let (demo, time) = (first[demo_col].to_string(), first[time_col].to_string());
    let marker_col = column("marker");
    let csv = edited_planar("skip", |i, l| {
        let f: Vec<&str> = l.split(',').collect();
        let drop =
            i > 0 && f[demo_col] == demo && f[time_col] == time && f[marker_col].trim() != "0";
        (!drop).then(|| l.to_string())
    });
    let out = scratch("skip");
    let (s, err) = ok(&learn(&csv, &out, &["--no-report", "--quiet"]));
    let w = warned(&s, &err, "skipped");
    assert!(
        w.contains(&format!("demo {demo}")) && w.contains("skipped 1 of "),
        "{w}"
    );
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_file(&csv);
}

#[test]
fn millimetre_recordings_warn_about_the_rest_length() {
    let cols = [column("x"), column("y"), column("z")];
    let csv = edited_planar("mm", |i, l| {
        if i == 0 {
            return Some(l.to_string());
        }
        let f: Vec<String> = l
            .split(',')
            .enumerate()
            .map(|(k, v)| {
                if cols.contains(&k) {
                    let x: f64 = v.trim().parse().expect("number");
                    (x * 1000.0).to_string()
                } else {
                    v.to_string()
                }
            })
            .collect();
        Some(f.join(","))
    });
    let out = scratch("mm");
    let (s, err) = ok(&learn(&csv, &out, &["--no-report", "--quiet"]));
    let rest = s["rest_length"].as_f64().expect("rest length");
    assert!(rest > 100.0, "rest length {rest}");
    let w = warned(&s, &err, "rest length");
    assert!(w.contains("millimetres") && w.contains("estimated"), "{w}");
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_file(&csv);
}

#[test]
fn foreign_files_in_the_folder_warn_and_stay() {
    let out = scratch("foreign");
    std::fs::create_dir_all(&out).expect("folder");
    std::fs::write(out.join("notes.txt"), "mine").expect("writes");
    let (s, err) = ok(&learn(&planar(), &out, &["--no-report", "--quiet"]));
    let w = warned(&s, &err, "notes.txt");
    assert!(w.contains("left alone"), "{w}");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).expect("kept"),
        "mine"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_constant_training_column_makes_degenerate_components() {
    // One training link: s is the same on every training row, so every
    // component's variance along s is the regulariser alone.
    let out = scratch("degenerate");
    let (s, err) = ok(&learn(
        &planar(),
        &out,
        &[
            "--train-s",
            "1",
            "--components",
            "3",
            "--no-report",
            "--quiet",
        ],
    ));
    let w = warned(&s, &err, "degenerate");
    assert!(
        w.starts_with("3 GMM components are degenerate") && w.contains("along s"),
        "{w}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn tip_metrics_are_in_the_summary_and_consistent() {
    let out = scratch("tip");
    let (s, _) = ok(&learn(&planar(), &out, &["--no-report", "--quiet"]));
    let get = |k: &str| s[k].as_f64().unwrap_or_else(|| panic!("{k} in {s}"));
    for k in [
        "tip_error_task",
        "tip_spread_task",
        "tip_error_final",
        "tip_spread_final",
        "tip_error_end",
        "tip_spread_end",
        "reproduction_rmse",
    ] {
        let v = get(k);
        assert!(v.is_finite() && v >= 0.0, "{k} = {v}");
    }
    // the final window is a subset of the task: its mean square can exceed
    // the task's only by the ratio of the grid times (40 against 8 here: t = 32/39 .. 1)
    let n_final = 8.0;
    assert!(
        get("tip_error_final").powi(2) * n_final <= get("tip_error_task").powi(2) * 40.0 + 1e-12
    );
    // the demos agree more at the end than over the whole task (the fixtures' design)
    assert!(get("tip_spread_final") < get("tip_spread_task"));
    // the tip at t = 1 is one of the final window's points
    assert!(get("tip_error_end").powi(2) <= get("tip_error_final").powi(2) * n_final + 1e-12);
    let _ = std::fs::remove_dir_all(&out);
}
