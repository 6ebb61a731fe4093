//! Wide CSV exports: header forms, units, gaps and the errors a user meets.

use mocap_import::{ImportSettings, Units, read_trial_bytes};

fn mm() -> ImportSettings {
    ImportSettings {
        units: Some(Units::Millimetres),
        ..ImportSettings::default()
    }
}

#[test]
fn colon_axis_names_empty_cells_and_zero_points_are_gaps() {
    let csv = "Frame,Time (s),base:X,base:Y,base:Z,tip:X,tip:Y,tip:Z\n\
               1,0.0,1,2,3,0,0,400\n\
               2,0.01,1,2,3,,,\n\
               3,0.02,0,0,0,0,1,400\n";
    let (t, w) = read_trial_bytes("w.csv", csv.as_bytes(), &mm()).expect("wide");
    assert_eq!(t.labels, ["base", "tip"]);
    assert_eq!(t.times, [0.0, 0.01, 0.02]);
    assert_eq!(t.point(0, 0), Some([0.001, 0.002, 0.003]));
    assert_eq!(t.point(1, 1), None);
    assert_eq!(t.point(2, 0), None);
    assert_eq!(t.n_gaps(), 2);
    assert_eq!(w.len(), 1);
}

#[test]
fn metres_by_default_and_selection_by_label() {
    let csv = "time,a_x,a_y,a_z,b_x,b_y,b_z,c_x,c_y,c_z\n0,0,0,0.1,0,0,0.2,0,0,0.3\n1,0,0,0.1,0,0,0.2,0,0,0.3\n";
    let s = ImportSettings {
        markers: Some(vec!["c".into(), "a".into()]),
        ..ImportSettings::default()
    };
    let (t, w) = read_trial_bytes("w.csv", csv.as_bytes(), &s).expect("wide");
    assert!(w.is_empty());
    assert_eq!(t.labels, ["c", "a"]);
    assert_eq!(t.point(1, 0), Some([0.0, 0.0, 0.3]));
}

#[test]
fn errors_name_the_file_the_line_and_the_column() {
    let cases = [
        ("frame,a_x,a_y,a_z\n0,1,2,3\n", "no time column"),
        ("time,a_x,a_y\n0,1,2\n", "lacks an x, y or z column"),
        (
            "time,a_x,a_y,a_z\n0,1,x2,3\n",
            "line 2, column 'a_y': 'x2' is not a finite number",
        ),
        (
            "time,a_x,a_y,a_z\n0,1,2,3\n0,1,2,3\n",
            "line 3: time 0 does not come after",
        ),
        ("time,a_x,a_y,a_z\n0,1,2\n", "line 2"),
        ("time,a_x,a_y,a_z\n", "no frames"),
        (
            "time,a_x,a_y,a_z,a_x\n0,1,2,3,4\n",
            "two columns for marker 'a'",
        ),
        ("time,a_x,a_y,a_z\n0,1,inf,3\n", "not a finite number"),
    ];
    for (csv, want) in cases {
        let err = read_trial_bytes("w.csv", csv.as_bytes(), &ImportSettings::default())
            .expect_err(csv)
            .to_string();
        assert!(err.starts_with("w.csv"), "{err}");
        assert!(err.contains(want), "{csv:?}: {err}");
    }
    let err = read_trial_bytes(
        "d.csv",
        b"demo,time,marker,x,y,z\n",
        &ImportSettings::default(),
    )
    .expect_err("long csv");
    assert!(
        err.to_string().contains("not a C3D file or a wide CSV"),
        "{err}"
    );
    let bad = ImportSettings {
        markers: Some(vec!["a".into(), "a".into()]),
        ..ImportSettings::default()
    };
    let err = read_trial_bytes("w.csv", b"time,a_x,a_y,a_z\n0,1,2,3\n", &bad).expect_err("twice");
    assert!(err.to_string().contains("listed twice"), "{err}");
}
