//! `stiffness simulate`: bad options are one `error:` line with exit 2 and
//! nothing written; a run writes the whole folder with the contract's keys;
//! the same inputs give byte-identical CSVs.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_stiffness")
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("stiffness-simulate-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str], dir: &Path) -> Output {
    Command::new(bin())
        .args(["--threads", "1"])
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn ok(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON summary")
}

/// A small model learned from the planar fixture into `dir/learned`.
fn learn(dir: &Path) {
    let demos = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/arm/planar/DEMOS.csv");
    ok(&run(
        &[
            "learn",
            "--demos",
            demos.to_str().unwrap(),
            "--out",
            "learned",
            "--links",
            "5",
            "--grid-t",
            "24",
            "--components",
            "6",
            "--no-report",
            "--quiet",
        ],
        dir,
    ));
}

#[test]
fn bad_options_are_one_error_line_and_nothing_is_written() {
    let dir = scratch("bad");
    learn(&dir);
    for (args, needle) in [
        (vec!["--controller", "hard"], "--controller"),
        (vec!["--dt", "0"], "--dt"),
        (vec!["--dt", "nan"], "--dt"),
        (vec!["--gravity", "-1"], "--gravity"),
        (vec!["--substeps", "0"], "--substeps"),
        (vec!["--mass-per-metre", "0"], "--mass-per-metre"),
        (vec!["--push-force", "-2"], "--push-force"),
        (vec!["--push-times", "0.9,0.3"], "--push-times"),
        (vec!["--push-times", "0.3,x"], "--push-times"),
        (vec!["--push-times", "1.5"], "--push-times"),
        (vec!["--obstacle-time", "2"], "--obstacle-time"),
        (vec!["--sample-every", "0"], "--sample-every"),
    ] {
        let mut all = vec!["simulate", "--model", "learned/model.cbor", "--out", "sim"];
        all.extend(args.iter().copied());
        let out = run(&all, &dir);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("error:") && err.contains(needle),
            "{args:?}: {err}"
        );
        assert!(!dir.join("sim").exists(), "{args:?} wrote a folder");
    }
    let out = run(
        &["simulate", "--model", "missing.cbor", "--out", "sim"],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(!dir.join("sim").exists());
}

#[test]
fn a_run_writes_the_folder_and_repeats_byte_for_byte() {
    let dir = scratch("run");
    learn(&dir);
    let args = |out: &'static str| {
        vec![
            "simulate",
            "--model",
            "learned/model.cbor",
            "--out",
            out,
            "--controller",
            "learned",
            "--dt",
            "0.002",
            "--sample-every",
            "25",
        ]
    };
    let a = ok(&run(&args("a"), &dir));
    let c = &a["controllers"]["learned"];
    for key in ["final_tip_rms_m", "contact_peak_force_n", "peak_actuation"] {
        assert!(c[key].as_f64().is_some_and(f64::is_finite), "{key}: {a}");
    }
    assert_eq!(c["push_peak_deviation_m"].as_array().unwrap().len(), 2);
    let pushes = a["pushes"].as_array().unwrap();
    assert_eq!(pushes.len(), 2);
    for p in pushes {
        for key in ["t", "force_n", "duration_s"] {
            assert!(p[key].as_f64().is_some_and(|v| v > 0.0), "{key}: {p}");
        }
    }
    assert!(a["simulation_seconds"].as_f64().is_some_and(|s| s > 0.0));
    assert!(a["controllers"].get("soft").is_none());
    let files: Vec<&str> = a["manifest"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["file"].as_str().unwrap())
        .collect();
    assert_eq!(files, ["sim_learned.csv", "closed_loop.html"]);
    let html = std::fs::read_to_string(dir.join("a/closed_loop.html")).unwrap();
    assert!(html.contains("<svg") && html.contains("learned"));
    ok(&run(&args("b"), &dir));
    let first = std::fs::read(dir.join("a/sim_learned.csv")).unwrap();
    let second = std::fs::read(dir.join("b/sim_learned.csv")).unwrap();
    assert!(first == second, "the two runs' CSVs differ");
    let text = String::from_utf8(first).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with("run,t,tip_x,tip_y,tip_z,ref_tip_x"),
        "{header}"
    );
    assert!(header.ends_with("p5_x,p5_y,p5_z"), "{header}");
}

/// Every controller's contract keys are finite numbers, and `diverged_at_s`
/// is null or a time within the run.
fn check_controllers(summary: &serde_json::Value) {
    let end = summary["end_s"].as_f64().unwrap();
    for name in ["learned", "soft", "stiff", "mean"] {
        let c = &summary["controllers"][name];
        for key in ["final_tip_rms_m", "contact_peak_force_n", "peak_actuation"] {
            assert!(
                c[key].as_f64().is_some_and(f64::is_finite),
                "{name}.{key}: {summary}"
            );
        }
        let pushes = c["push_peak_deviation_m"].as_array().unwrap();
        assert_eq!(pushes.len(), 2, "{name}");
        assert!(
            pushes
                .iter()
                .all(|p| p.as_f64().is_some_and(f64::is_finite))
        );
        let d = &c["diverged_at_s"];
        assert!(
            d.as_str() == Some("none") || d.as_f64().is_some_and(|t| (0.0..=end).contains(&t)),
            "{name}.diverged_at_s: {d}"
        );
    }
}

#[test]
fn all_four_controllers_run_with_the_default_scenario() {
    let dir = scratch("all");
    learn(&dir);
    // The default scenario on a 5-link model, at a coarser step to stay fast.
    let a = ok(&run(
        &[
            "simulate",
            "--model",
            "learned/model.cbor",
            "--out",
            "all",
            "--dt",
            "0.004",
            "--sample-every",
            "50",
        ],
        &dir,
    ));
    check_controllers(&a);
    for name in ["learned", "soft", "stiff", "mean"] {
        assert!(dir.join(format!("all/sim_{name}.csv")).exists(), "{name}");
    }
}

#[test]
fn a_diverging_controller_is_reported_and_the_others_kept() {
    let dir = scratch("diverge");
    learn(&dir);
    // A push of 1e4 N on the 0.4 kg arm stretches its soft links beyond ten
    // rest lengths: every run with the pushes stops there, which the summary
    // reports per controller; the command still writes everything, exit 0.
    let out = run(
        &[
            "simulate",
            "--model",
            "learned/model.cbor",
            "--out",
            "far",
            "--dt",
            "0.004",
            "--sample-every",
            "50",
            "--push-force",
            "10000",
        ],
        &dir,
    );
    let a = ok(&out);
    check_controllers(&a);
    for name in ["learned", "soft", "stiff", "mean"] {
        let d = a["controllers"][name]["diverged_at_s"].as_f64();
        assert!(d.is_some(), "{name} did not diverge: {a}");
    }
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning:") && err.contains("diverged"),
        "{err}"
    );
    assert!(dir.join("far/closed_loop.html").exists());
}
