//! Interrupted and repeated runs through the binary (docs/limits.md): SIGINT
//! removes the run's temporary files and the folders it created and exits
//! with 130; a run into a folder holding an earlier run leaves either run
//! whole, never a mix of the two; a second run into a folder another run is
//! writing fails at once; temporary folders of dead runs are removed.

#![cfg(unix)]
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use stiffness_io::outdir::verify;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_stiffness")
}

fn demos() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/arm/spatial_small/DEMOS.csv")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stiffness-interrupt-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every path under `dir`, relative, sorted.
fn tree(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().map(Result::unwrap) {
            let p = e.path();
            out.push(p.strip_prefix(dir).unwrap().display().to_string());
            if p.is_dir() {
                stack.push(p);
            }
        }
    }
    out.sort();
    out
}

fn spawn(dir: &Path, args: &[&str]) -> Child {
    Command::new(bin())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until `ready` holds (or the child ends, or 120 s pass).
fn wait_for(child: &mut Child, ready: impl Fn() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(120) {
        if ready() {
            return true;
        }
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    false
}

fn interrupt(child: &mut Child) -> Option<i32> {
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    child.wait().unwrap().code()
}

fn has_temp(dir: &Path) -> bool {
    tree(dir)
        .iter()
        .any(|p| p.ends_with(".tmp") || p.contains(".stiffness-"))
}

#[test]
fn sigint_removes_the_temporary_folder_and_the_folders_it_created() {
    let dir = scratch("fresh");
    let mut child = spawn(
        &dir,
        &[
            "--threads",
            "1",
            "demo",
            "--out",
            "a/b/c",
            "--n-demos",
            "40",
            "--quiet",
        ],
    );
    // The run has started writing once the folders for its target exist.
    let started = wait_for(&mut child, || dir.join("a/b").is_dir());
    assert!(started, "the run ended before it created its folders");
    std::thread::sleep(Duration::from_millis(200));
    let code = interrupt(&mut child);
    let left = tree(&dir);
    if code == Some(0) {
        // Finished before the signal: then the folder is whole.
        verify(&dir.join("a/b/c")).unwrap();
        assert!(!has_temp(&dir), "{left:?}");
    } else {
        assert_eq!(code, Some(130), "exit status after SIGINT");
        assert!(left.is_empty(), "left behind: {left:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_into_an_earlier_runs_folder_never_mixes_the_two() {
    let dir = scratch("mix");
    let demos = demos();
    let demos = demos.to_str().unwrap();
    let first = Command::new(bin())
        .args([
            "--threads",
            "1",
            "learn",
            "--demos",
            demos,
            "--out",
            "out",
            "--links",
            "5",
        ])
        .args(["--grid-t", "20", "--no-report", "--quiet"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    std::fs::write(dir.join("out/notes.txt"), "mine").unwrap();
    let old = verify(&dir.join("out")).unwrap();
    let second_args = [
        "--threads",
        "1",
        "learn",
        "--demos",
        demos,
        "--out",
        "out",
        "--links",
        "12",
        "--quiet",
    ];

    // Interrupted while it works: the earlier run stays, whole.
    let mut child = spawn(&dir, &second_args);
    let temp_seen = wait_for(&mut child, || {
        tree(&dir).iter().any(|p| p.starts_with(".out.stiffness-"))
    });
    let code = interrupt(&mut child);
    let now = verify(&dir.join("out")).unwrap();
    if temp_seen && code == Some(130) {
        assert_eq!(now, old, "the earlier run changed");
    } else {
        assert_eq!(code, Some(0), "neither interrupted nor finished");
    }
    assert!(!has_temp(&dir), "{:?}", tree(&dir));

    // Run to the end: the new run's files replace the old ones.
    let second = Command::new(bin())
        .args(second_args)
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        second.status.success(),
        "{}",
        String::from_utf8_lossy(&second.stderr)
    );
    let warning = String::from_utf8_lossy(&second.stderr);
    assert!(
        warning.contains("already holds files learn does not write: notes.txt; left alone"),
        "{warning}"
    );
    let new = verify(&dir.join("out")).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["links"], 12);
    let names: Vec<&str> = new.iter().map(|m| m.file.as_str()).collect();
    assert!(
        names.contains(&"report.html") && names.contains(&"stiffness.csv"),
        "{names:?}"
    );
    let csv = std::fs::read_to_string(dir.join("out/stiffness.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 100 * 12,
        "stiffness.csv of the new run"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("out/notes.txt")).unwrap(),
        "mine"
    );
    assert!(!has_temp(&dir), "{:?}", tree(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_second_run_into_a_busy_folder_fails_at_once_and_the_first_finishes_whole() {
    let dir = scratch("busy");
    let mut first = spawn(
        &dir,
        &[
            "--threads",
            "1",
            "demo",
            "--out",
            "out",
            "--n-demos",
            "40",
            "--quiet",
        ],
    );
    let started = wait_for(&mut first, || {
        tree(&dir).iter().any(|p| p.starts_with(".out.stiffness-"))
    });
    assert!(started, "the first run ended before it began writing");
    let second = Command::new(bin())
        .args(["demo", "--out", "out", "--quiet"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: --out out: another stiffness run is writing into this folder"),
        "{err}"
    );
    let status = first.wait().unwrap();
    assert!(status.success(), "the first run failed");
    verify(&dir.join("out")).unwrap();
    assert!(!has_temp(&dir), "{:?}", tree(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_next_run_removes_the_temporary_folder_of_a_killed_run() {
    let dir = scratch("stale");
    // What a run killed with SIGKILL leaves: its temporary folder, named after
    // its (now gone) process.
    let stale = dir.join(".out.stiffness-4000000001.tmp");
    std::fs::create_dir_all(stale.join("figures")).unwrap();
    std::fs::write(stale.join("summary.json"), "{").unwrap();
    let out = Command::new(bin())
        .args([
            "--threads",
            "1",
            "demo",
            "--out",
            "out",
            "--no-report",
            "--quiet",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!stale.exists(), "{:?}", tree(&dir));
    verify(&dir.join("out")).unwrap();
    assert!(!has_temp(&dir), "{:?}", tree(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_options_create_nothing() {
    let dir = scratch("bad");
    for args in [
        &["demo", "--out", "a/b/c", "--markers", "2"][..],
        &["demo", "--out", "a/b/c", "--noise", "1e300"],
        &["learn", "--demos", "missing.csv", "--out", "a/b/c"],
        &[
            "gmm",
            "fit",
            "--data",
            "missing.csv",
            "--components",
            "2",
            "--out",
            "a/m.json",
        ],
    ] {
        let out = Command::new(bin())
            .args(args)
            .current_dir(&dir)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error:"), "{args:?}: {err}");
        assert!(tree(&dir).is_empty(), "{args:?} left {:?}", tree(&dir));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
