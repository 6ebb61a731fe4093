//! `stiffness learn --terminal`: the stationary terminal cost keeps the
//! stiffness at the end of both horizons, zero releases it, a bad value is one
//! `error:` line with exit status 2 and nothing written.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_stiffness")
}

fn planar() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/arm/planar/DEMOS.csv")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stiffness-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs a small `learn` and returns the summary and the rows of stiffness.csv
/// as (t, s, kp_t_norm, kp_s_norm).
fn learn(terminal: &str) -> (serde_json::Value, Vec<[f64; 4]>) {
    let out = scratch(terminal);
    let run = Command::new(bin())
        .args(["--threads", "1", "learn", "--demos"])
        .arg(planar())
        .arg("--out")
        .arg(&out)
        .args(["--links", "8", "--grid-t", "40", "--no-report", "--quiet"])
        .args(["--terminal", terminal])
        .output()
        .expect("runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).expect("one JSON summary");
    let text = std::fs::read_to_string(out.join("stiffness.csv")).expect("stiffness.csv");
    let rows = text
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("number")).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect();
    let _ = std::fs::remove_dir_all(&out);
    (summary, rows)
}

fn mean(rows: &[[f64; 4]], keep: impl Fn(&[f64; 4]) -> bool, col: usize) -> f64 {
    let v: Vec<f64> = rows.iter().filter(|r| keep(r)).map(|r| r[col]).collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn stationary_holds_the_stiffness_to_the_end_and_zero_releases_it() {
    let (sz, zero) = learn("zero");
    let (ss, stat) = learn("stationary");
    assert_eq!(sz["terminal"], "zero");
    assert_eq!(ss["terminal"], "stationary");
    let end = |r: &[f64; 4]| r[0] == 1.0 && r[1] >= 0.5;
    let late = |r: &[f64; 4]| (0.8..0.95).contains(&r[0]) && r[1] >= 0.5;
    let top = |r: &[f64; 4]| r[1] == 1.0;
    // zero terminal cost: no stiffness at t = 1 along t, none at s = 1 along s
    assert_eq!(mean(&zero, end, 2), 0.0);
    assert_eq!(mean(&zero, top, 3), 0.0);
    // stationary: the end keeps the final phase's stiffness, the tip its own
    let (e, l) = (mean(&stat, end, 2), mean(&stat, late, 2));
    assert!(
        e > 0.8 * l,
        "kp_t at t = 1: {e} against {l} over [0.8, 0.95)"
    );
    assert!(mean(&stat, top, 3) > 0.0);
    let c = ss["kp_t_contrast_distal"].as_f64().expect("contrast");
    assert!(c > 2.0, "distal contrast {c}");
}

#[test]
fn an_unknown_terminal_is_one_error_line_and_nothing_written() {
    let out = scratch("bad");
    let run = Command::new(bin())
        .args(["learn", "--demos"])
        .arg(planar())
        .arg("--out")
        .arg(&out)
        .args(["--terminal", "sometimes"])
        .output()
        .expect("runs");
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.starts_with("error:") && err.contains("sometimes"),
        "{err}"
    );
    assert!(run.stdout.is_empty());
    assert!(!out.exists(), "nothing may be written");
}
