//! C3D files written by two independent writers (the `c3d` Python package
//! and ezc3d; fixtures/c3d/generate.py), read point by point against what
//! the generator wrote.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mocap_import::{
    ImportError, ImportSettings, Trial, Units, read_trial, read_trial_bytes, read_trials,
};
use proptest::prelude::*;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/c3d")
}

fn planar_paths() -> Vec<PathBuf> {
    (1..=6)
        .map(|d| fixtures().join(format!("planar/demo{d}.c3d")))
        .collect()
}

fn markers(list: &[&str]) -> ImportSettings {
    ImportSettings {
        markers: Some(list.iter().map(|s| s.to_string()).collect()),
        ..ImportSettings::default()
    }
}

/// (demo, time bits, marker) -> [x, y, z] from a long CSV.
type Expected = BTreeMap<(usize, u64, usize), [f64; 3]>;

fn expected(name: &str) -> Expected {
    let mut out = BTreeMap::new();
    let mut r = csv::Reader::from_path(fixtures().join(name)).expect("expected csv");
    for rec in r.records() {
        let rec = rec.expect("row");
        let v = |i: usize| rec[i].parse::<f64>().expect("number");
        out.insert(
            (v(0) as usize, v(1).to_bits(), v(2) as usize),
            [v(3), v(4), v(5)],
        );
    }
    out
}

fn as_rows(demo: usize, trial: &Trial) -> Expected {
    let mut out = BTreeMap::new();
    for (f, t) in trial.times.iter().enumerate() {
        for m in 0..trial.labels.len() {
            if let Some(p) = trial.point(f, m) {
                out.insert((demo, t.to_bits(), m), p);
            }
        }
    }
    out
}

#[test]
fn planar_from_both_writers_is_read_exactly_with_its_gaps() {
    let settings = markers(&["m0", "m1", "m2", "m3", "m4", "m5"]);
    let paths = planar_paths();
    let refs: Vec<&Path> = paths.iter().map(|p| p.as_path()).collect();
    let (trials, warnings) = read_trials(&refs, &settings).expect("planar trials");
    assert!(warnings.is_empty(), "{warnings:?}");
    let mut got = BTreeMap::new();
    for (i, trial) in trials.iter().enumerate() {
        assert_eq!(trial.frame_rate, Some(50.0));
        got.extend(as_rows(i + 1, trial));
    }
    let want = expected("planar_expected.csv");
    assert_eq!(got.len(), want.len());
    assert_eq!(got, want);
    // The gaps: 10 in demo 2 (c3d package, residual -1), 5 in demo 5 (ezc3d, NaN).
    let gaps: Vec<usize> = trials.iter().map(Trial::n_gaps).collect();
    assert_eq!(gaps, [0, 10, 0, 0, 5, 0]);
    assert_eq!(trials[1].point(45, 3), None);
    assert!(trials[1].point(45, 2).is_some());
}

#[test]
fn integer_data_is_scaled_and_timed_from_its_first_frame() {
    let (trial, _) = read_trial(
        &fixtures().join("int_scaled.c3d"),
        &markers(&["base", "mid", "tip"]),
    )
    .expect("int trial");
    let want = expected("int_scaled_expected.csv");
    let got = as_rows(1, &trial);
    assert_eq!(got.len(), want.len());
    for ((key, a), (key_b, b)) in got.iter().zip(&want) {
        assert_eq!(key, key_b);
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() <= 1e-7, "{key:?}: {a:?} vs {b:?}");
        }
    }
    assert_eq!(trial.times[0], 0.1);
}

#[test]
fn marker_order_and_units_are_the_users() {
    let path = fixtures().join("planar/demo1.c3d");
    let (reversed, w) =
        read_trial(&path, &markers(&["m5", "m4", "m3", "m2", "m1", "m0"])).expect("read");
    assert!(w.is_empty());
    let (plain, w) = read_trial(&path, &ImportSettings::default()).expect("read");
    assert_eq!(w.len(), 1);
    assert!(w[0].contains("m0,m1,m2,m3,m4,m5"), "{w:?}");
    assert_eq!(reversed.point(7, 0), plain.point(7, 5));
    let metres = ImportSettings {
        units: Some(Units::Metres),
        ..ImportSettings::default()
    };
    let (as_m, w) = read_trial(&path, &metres).expect("read");
    assert!(
        w.iter().any(|m| m.contains("POINT:UNITS says 'mm'")),
        "{w:?}"
    );
    let (a, b) = (as_m.point(3, 4).expect("p"), plain.point(3, 4).expect("p"));
    assert!((a[0] / 1000.0 - b[0]).abs() <= 1e-12 * a[0].abs());
}

#[test]
fn a_missing_label_lists_the_labels_and_different_marker_sets_are_refused() {
    let path = fixtures().join("planar/demo1.c3d");
    let err = read_trial(&path, &markers(&["m0", "tip"])).expect_err("no tip");
    let text = err.to_string();
    assert!(
        text.contains("'tip'") && text.contains("m0, m1, m2, m3, m4, m5"),
        "{text}"
    );
    let planar = fixtures().join("planar/demo1.c3d");
    let int = fixtures().join("int_scaled.c3d");
    let err = read_trials(
        &[planar.as_path(), int.as_path()],
        &ImportSettings::default(),
    )
    .expect_err("different markers");
    assert!(matches!(err, ImportError::DifferentMarkers { .. }), "{err}");
    assert!(err.to_string().contains("int_scaled.c3d"));
}

#[test]
fn every_truncation_is_a_clean_error() {
    let bytes = std::fs::read(fixtures().join("planar/demo4.c3d")).expect("read");
    for len in (0..bytes.len())
        .step_by(97)
        .chain([511, 512, 513, bytes.len() - 1])
    {
        match read_trial_bytes("cut.c3d", &bytes[..len], &ImportSettings::default()) {
            Ok((trial, _)) => assert!(trial.n_frames() > 0),
            Err(e) => assert!(e.to_string().starts_with("cut.c3d"), "{e}"),
        }
    }
}

#[test]
fn a_header_that_asks_for_more_than_the_file_holds_is_refused_before_reading() {
    let mut bytes = std::fs::read(fixtures().join("planar/demo1.c3d")).expect("read");
    bytes[2] = 0xff;
    bytes[3] = 0xff; // 65535 points
    bytes[8] = 0xff;
    bytes[9] = 0xff; // last frame 65535
    let err = read_trial_bytes("bomb.c3d", &bytes, &ImportSettings::default()).expect_err("bomb");
    assert!(err.to_string().contains("truncated or corrupt"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Any few bytes changed anywhere: an error or a trial, never a panic.
    #[test]
    fn corrupted_files_never_panic(edits in prop::collection::vec((0usize..20_000, any::<u8>()), 1..8)) {
        let mut bytes = std::fs::read(fixtures().join("planar/demo1.c3d")).expect("read");
        for (at, value) in edits {
            let i = at % bytes.len();
            bytes[i] = value;
        }
        if let Ok((trial, _)) = read_trial_bytes("x.c3d", &bytes, &ImportSettings::default()) {
            prop_assert_eq!(trial.points.len(), trial.n_frames() * trial.labels.len());
            prop_assert!(trial.points.iter().flatten().all(|p| p.iter().all(|v| v.is_finite())));
        }
    }
}
