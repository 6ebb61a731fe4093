//! Demonstration durations (docs/limits.md, "Ranges of the data"): every
//! duration inside the documented range gives exit 0 with finite outputs under
//! every horizon; one outside it is refused before any work, naming the demo.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_stiffness")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stiffness-durations-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// fixtures/arm/spatial_small (demos of 3.8 to 4.43 s) with every time
/// multiplied by `factor`.
fn scaled_demos(dir: &Path, factor: f64) -> PathBuf {
    let src =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/arm/spatial_small/DEMOS.csv");
    let text = std::fs::read_to_string(src).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("demo,time,"), "{header}");
    let mut out = format!("{header}\n");
    for line in lines {
        let mut fields: Vec<String> = line.split(',').map(str::to_string).collect();
        let t: f64 = fields[1].parse().unwrap();
        fields[1] = format!("{}", t * factor);
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    let path = dir.join(format!("demos-{factor}.csv"));
    std::fs::write(&path, out).unwrap();
    path
}

#[test]
fn the_longest_demonstrations_in_range_learn_under_every_horizon() {
    let dir = scratch("long");
    // The longest demo lasts 4.4333 x 800 = 3546.7 s, under the 3600 s bound.
    let demos = scaled_demos(&dir, 800.0);
    for horizon in ["finite", "infinite", "finite-continuous"] {
        let out_dir = dir.join(horizon);
        let out = Command::new(bin())
            .args(["--threads", "1", "learn", "--demos"])
            .arg(&demos)
            .arg("--out")
            .arg(&out_dir)
            .args(["--horizon", horizon, "--no-report", "--quiet"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{horizon}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
        let duration = summary["duration_s"].as_f64().unwrap();
        assert!((3000.0..3600.0).contains(&duration), "{duration}");
        let csv = std::fs::read_to_string(out_dir.join("stiffness.csv")).unwrap();
        let lower = csv.to_ascii_lowercase();
        assert!(
            !lower.contains("nan") && !lower.contains("inf"),
            "{horizon}: stiffness.csv holds a non-finite value"
        );
        assert!(csv.lines().count() > 100, "{horizon}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_demonstration_longer_than_an_hour_is_refused_naming_it() {
    let dir = scratch("too-long");
    // Demo 1: 4.4 x 850 = 3740 s (demo 2 stays under an hour, demo 3 not).
    let demos = scaled_demos(&dir, 850.0);
    let out = Command::new(bin())
        .args(["learn", "--demos"])
        .arg(&demos)
        .args(["--out", "out"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("demo 1 lasts 37")
            && err.contains("learn accepts demonstrations from 0.001 to 3600 s"),
        "{err}"
    );
    assert!(!dir.join("out").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
