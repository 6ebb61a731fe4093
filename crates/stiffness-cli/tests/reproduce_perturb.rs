//! `reproduce --perturb` with an onset (`@t=T`) and a link range: the arm
//! follows the unperturbed run exactly until the onset, jumps there only on
//! the links in range, and is pulled back; `--system arm-index` refuses a
//! range or an onset (exit 2, one `error:` line, no file written).
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stiffness-perturb-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stiffness"))
        .args(["--threads", "1"])
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn ok(out: &Output) -> serde_json::Value {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    serde_json::from_slice(&out.stdout).expect("one JSON summary")
}

/// Rows (time, marker, x, y, z) of a TRAJ.csv.
fn rows(path: &Path) -> Vec<[f64; 5]> {
    let table = stiffness_io::table::read_path(path, u64::MAX).unwrap();
    table
        .iter_rows()
        .map(|r| [r[0], r[1], r[2], r[3], r[4]])
        .collect()
}

fn reproduce(dir: &Path, out: &str, perturb: &str) -> Vec<[f64; 5]> {
    ok(&run(
        &[
            "reproduce",
            "--model",
            "learned/model.cbor",
            "--out",
            out,
            "--perturb",
            perturb,
        ],
        dir,
    ));
    rows(&dir.join(out))
}

#[test]
fn an_onset_perturbs_from_that_time_on_and_arm_index_refuses_it() {
    let dir = scratch();
    let demos = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/arm/planar/DEMOS.csv");
    ok(&run(
        &[
            "learn",
            "--demos",
            demos.to_str().unwrap(),
            "--out",
            "learned",
            "--links",
            "6",
            "--grid-t",
            "40",
            "--components",
            "8",
            "--no-report",
            "--quiet",
        ],
        &dir,
    ));
    let base = reproduce(&dir, "base.csv", "");
    let duration = base.last().unwrap()[0];
    let late = reproduce(&dir, "late.csv", "theta_y=0.2@t=0.7");
    let distal = reproduce(&dir, "distal.csv", "theta_y=0.2@0.5:1@t=0.7");
    assert_eq!(base.len(), late.len());
    let onset = 0.7 * duration;
    let tip = base.iter().map(|r| r[1]).fold(0.0, f64::max);
    let dist = |a: &[f64; 5], b: &[f64; 5]| {
        ((a[2] - b[2]).powi(2) + (a[3] - b[3]).powi(2) + (a[4] - b[4]).powi(2)).sqrt()
    };
    let mut jumped = 0.0f64;
    let mut proximal_moved = 0.0f64;
    for ((b, l), d) in base.iter().zip(&late).zip(&distal) {
        assert_eq!((b[0], b[1]), (l[0], l[1]));
        if b[0] < onset - 1e-9 {
            // before the onset: the same numbers, bit for bit
            assert_eq!(b, l, "moved before the onset at t = {} s", b[0]);
            assert_eq!(b, d, "moved before the onset at t = {} s", b[0]);
        } else if b[1] == tip {
            jumped = jumped.max(dist(b, l));
        }
        if b[1] == 1.0 {
            proximal_moved = proximal_moved.max(dist(b, d));
        }
    }
    assert!(
        jumped > 0.01,
        "the tip did not move after the onset: {jumped} m"
    );
    // the distal range (links with s >= 0.5) leaves marker 1, at a fifth of
    // the arm's length, where it was (up to the smooth curve the markers are
    // placed on, which the distal links bend slightly: 6e-5 m here)
    assert!(
        proximal_moved < 0.01 * jumped,
        "marker 1 moved {proximal_moved} m, the tip {jumped} m"
    );
    // the end: pulled back towards the unperturbed run
    let (b, l) = (base.last().unwrap(), late.last().unwrap());
    assert!(
        dist(b, l) < jumped,
        "not pulled back: {} of {jumped} m",
        dist(b, l)
    );

    for bad in ["theta_y=0.2@t=0.7", "theta_y=0.2@0.5:1"] {
        let out = run(
            &[
                "reproduce",
                "--model",
                "learned/model.cbor",
                "--out",
                "no.csv",
                "--perturb",
                bad,
                "--system",
                "arm-index",
            ],
            &dir,
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.starts_with("error: ") && err.lines().count() == 1,
            "{err}"
        );
        assert!(err.contains("--system time only"), "{err}");
        assert!(!dir.join("no.csv").exists());
    }
    for bad in ["theta_y=0.2@t=1.5", "theta_y=0.2@t=0.1@t=0.2"] {
        let out = run(
            &[
                "reproduce",
                "--model",
                "learned/model.cbor",
                "--out",
                "no.csv",
                "--perturb",
                bad,
            ],
            &dir,
        );
        assert_eq!(
            out.status.code(),
            Some(2),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
