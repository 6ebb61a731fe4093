//! `stiffness import` and `learn --demos FILES.c3d`: motion-capture trials
//! written by two independent C3D writers (fixtures/c3d/generate.py) become
//! the DEMOS.csv the generator wrote for them, and learning from the trials
//! gives exactly what learning from that DEMOS.csv gives.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_stiffness")
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/c3d")
}

fn trials() -> Vec<String> {
    (1..=6)
        .map(|d| {
            fixtures()
                .join(format!("planar/demo{d}.c3d"))
                .display()
                .to_string()
        })
        .collect()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stiffness-import-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str]) -> Output {
    Command::new(bin())
        .args(["--threads", "1"])
        .args(args)
        .output()
        .unwrap()
}

fn refused(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with("error: ") && err.lines().count() == 1,
        "{err}"
    );
    err
}

fn values(path: &Path) -> Vec<Vec<f64>> {
    let table = stiffness_io::table::read_path(path, u64::MAX).unwrap();
    table.iter_rows().map(<[f64]>::to_vec).collect()
}

const MARKERS: &str = "m0,m1,m2,m3,m4,m5";

#[test]
fn import_writes_the_demos_the_trials_stand_for() {
    let dir = scratch("csv");
    let out = dir.join("DEMOS.csv");
    let mut args = vec![
        "import",
        "--out",
        out.to_str().unwrap(),
        "--markers",
        MARKERS,
    ];
    let files = trials();
    args.extend(files.iter().map(String::as_str));
    let res = run(&args);
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&res.stdout).unwrap();
    assert_eq!(summary["demos"], 6);
    assert_eq!(summary["gaps"], 15);
    assert_eq!(summary["labels"][5], "m5");
    assert_eq!(
        values(&out),
        values(&fixtures().join("planar_expected.csv"))
    );
    // The gaps make incomplete samples: one warning per demo that has them.
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(
        err.lines().filter(|l| l.starts_with("warning:")).count(),
        2,
        "{err}"
    );
}

#[test]
fn learning_from_the_trials_equals_learning_from_their_demos_csv() {
    let dir = scratch("learn");
    let (a, b) = (dir.join("from-c3d"), dir.join("from-csv"));
    let mut args = vec![
        "learn",
        "--no-report",
        "--quiet",
        "--out",
        a.to_str().unwrap(),
        "--markers",
        MARKERS,
        "--demos",
    ];
    let files = trials();
    args.extend(files.iter().map(String::as_str));
    let res = run(&args);
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let expected = fixtures().join("planar_expected.csv");
    let res = run(&[
        "learn",
        "--no-report",
        "--quiet",
        "--out",
        b.to_str().unwrap(),
        "--demos",
        expected.to_str().unwrap(),
    ]);
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let read = |d: &Path| std::fs::read(d.join("stiffness.csv")).unwrap();
    assert!(
        read(&a) == read(&b),
        "stiffness.csv differs between the C3D trials and their DEMOS.csv"
    );
    let model = |d: &Path| std::fs::read(d.join("model.cbor")).unwrap();
    assert!(model(&a) == model(&b), "model.cbor differs");
}

#[test]
fn bad_selections_and_mixes_are_one_error_line_before_any_file() {
    let dir = scratch("bad");
    let out = dir.join("x.csv");
    let o = out.to_str().unwrap();
    let files = trials();
    let planar = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/arm/planar/DEMOS.csv");
    let p = planar.to_str().unwrap();
    let err = refused(&run(&[
        "import",
        "--out",
        o,
        "--markers",
        "m0,tip",
        &files[0],
    ]));
    assert!(
        err.contains("'tip'") && err.contains("m0, m1, m2, m3, m4, m5"),
        "{err}"
    );
    let err = refused(&run(&[
        "import",
        "--out",
        o,
        "--markers",
        "m0,m0",
        &files[0],
    ]));
    assert!(err.contains("listed twice"), "{err}");
    let err = refused(&run(&["import", "--out", o, "--units", "km", &files[0]]));
    assert!(err.contains("km"), "{err}");
    let err = refused(&run(&["import", "--out", o, p]));
    assert!(err.contains("already a DEMOS.csv"), "{err}");
    let int = fixtures().join("int_scaled.c3d");
    let err = refused(&run(&[
        "import",
        "--out",
        o,
        &files[0],
        int.to_str().unwrap(),
    ]));
    assert!(err.contains("differ from those of"), "{err}");
    let learn_out = dir.join("l");
    let l = learn_out.to_str().unwrap();
    let err = refused(&run(&[
        "learn",
        "--out",
        l,
        "--markers",
        MARKERS,
        "--demos",
        p,
    ]));
    assert!(
        err.contains("--markers applies to motion-capture files"),
        "{err}"
    );
    let err = refused(&run(&["learn", "--out", l, "--demos", p, &files[0]]));
    assert!(err.contains("give it alone"), "{err}");
    let junk = dir.join("junk.c3d");
    std::fs::write(&junk, b"\x02\x50 not really a c3d file").unwrap();
    let err = refused(&run(&[
        "learn",
        "--out",
        l,
        "--demos",
        junk.to_str().unwrap(),
    ]));
    assert!(err.contains("junk.c3d"), "{err}");
    assert!(!out.exists() && !learn_out.exists());
}
