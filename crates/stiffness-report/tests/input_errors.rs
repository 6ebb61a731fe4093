//! Bad input gives a [`ReportError::Invalid`] naming the field, never a panic; NaN
//! in optional data is skipped with a note on the page.

use proptest::prelude::*;
use stiffness_report::{FIGURE_NAMES, Grid, ReportError, ReportInput, render};

fn small() -> ReportInput {
    ReportInput::example(12, 6, 3)
}

/// Sets the value at (i, j) of a grid.
fn set(grid: &mut Grid<f64>, i: usize, j: usize, value: f64) {
    *grid.get_mut(i, j).expect("inside the grid") = value;
}

fn ones(nt: usize, ns: usize) -> Grid<f64> {
    Grid::from_fn(nt, ns, |_, _| 1.0)
}

/// The `field` of the Invalid error `render` returns for `input`.
fn invalid_field(input: &ReportInput) -> String {
    match render(input) {
        Err(ReportError::Invalid { field, reason }) => {
            assert!(!reason.is_empty());
            field
        }
        Err(other) => panic!("expected Invalid, got {other}"),
        Ok(_) => panic!("expected an error, rendering succeeded"),
    }
}

#[test]
fn the_example_is_valid() {
    assert!(render(&small()).is_ok());
}

#[test]
fn mis_sized_grids_name_the_field() {
    let mut i = small();
    i.kp_t_norm = ones(12, 5);
    assert_eq!(invalid_field(&i), "kp_t_norm");

    let mut i = small();
    i.kp_s_norm = ones(13, 6);
    assert_eq!(invalid_field(&i), "kp_s_norm");

    let mut i = small();
    i.joints[2].std = ones(6, 12);
    assert_eq!(invalid_field(&i), "joints[2].std");

    let mut i = small();
    i.joints[1].demos[2] = ones(12, 1);
    assert_eq!(invalid_field(&i), "joints[1].demos[2]");

    let mut i = small();
    i.grid_s.push(2.0);
    assert_eq!(invalid_field(&i), "joints[0].mean");
}

#[test]
fn non_finite_required_values_are_errors() {
    let mut i = small();
    set(&mut i.joints[3].mean, 1, 1, f64::NAN);
    assert_eq!(invalid_field(&i), "joints[3].mean[1, 1]");

    let mut i = small();
    set(&mut i.kp_s_norm, 0, 0, f64::INFINITY);
    assert_eq!(invalid_field(&i), "kp_s_norm[0, 0]");

    let mut i = small();
    set(&mut i.kp_t_norm, 0, 5, -1.0);
    assert_eq!(invalid_field(&i), "kp_t_norm[0, 5]");

    let mut i = small();
    i.grid_t[4] = f64::NAN;
    assert_eq!(invalid_field(&i), "grid_t[4]");

    let mut i = small();
    i.duration_s = 0.0;
    assert_eq!(invalid_field(&i), "duration_s");

    let mut i = small();
    i.duration_s = f64::MAX;
    assert_eq!(invalid_field(&i), "duration_s");

    let mut i = small();
    i.grid_s[5] = 1e300;
    assert_eq!(invalid_field(&i), "grid_s[5]");
}

#[test]
fn structural_problems_are_errors() {
    let mut i = small();
    i.grid_t.swap(2, 3);
    assert_eq!(invalid_field(&i), "grid_t[3]");

    let mut i = small();
    i.grid_t.clear();
    assert_eq!(invalid_field(&i), "grid_t");

    let mut i = small();
    i.demos.clear();
    assert_eq!(invalid_field(&i), "demos");

    let mut i = small();
    i.joints.clear();
    assert_eq!(invalid_field(&i), "joints");

    let mut i = small();
    i.demos[1].t.pop();
    assert_eq!(invalid_field(&i), "demos[1].t");

    let mut i = small();
    i.demos[2].markers[9].pop();
    assert_eq!(invalid_field(&i), "demos[2].markers[9]");

    let mut i = small();
    i.arm_snapshots[1].stiffness.pop();
    assert_eq!(invalid_field(&i), "arm_snapshots[1].stiffness");

    let mut i = ReportInput::example(600, 600, 1);
    i.demos.truncate(1);
    assert_eq!(invalid_field(&i), "grid_t, grid_s");
}

#[test]
fn nan_in_optional_data_is_skipped_with_a_note() {
    let mut i = small();
    set(&mut i.joints[0].std, 0, 3, f64::NAN);
    set(&mut i.joints[1].demos[0], 0, 4, f64::INFINITY);
    i.demos[0].markers[5][2][1] = f64::NAN;
    i.demos[1].t[0] = f64::NAN;
    i.components[0].cov[0][0] = f64::NAN;
    i.components[1].cov = [[1.0, 2.0], [2.0, 1.0]]; // indefinite
    i.reproduction[3].points[0][0] = f64::NAN;
    i.arm_snapshots[0].stiffness[1] = f64::NAN;
    i.explore_end = Some(f64::NAN);
    let report = render(&i).expect("optional NaN is not an error");
    for field in [
        "joints[0].std: 1 skipped",
        "joints[1].demos[0]: 1 skipped",
        "demos[0]: 1 skipped",
        "demos[1]: 1 skipped",
        "components: 2 skipped",
        "reproduction: 1 skipped",
        "explore_end: 1 skipped",
        "arm_snapshots stiffness: 1 skipped",
    ] {
        assert!(report.html.contains(field), "no note for {field}");
    }
    assert!(!report.html.contains("NaN"), "NaN leaked into the page");
    assert_eq!(report.files.len(), FIGURE_NAMES.len());
}

#[test]
fn errors_display_the_field() {
    let mut i = small();
    i.kp_t_norm = ones(12, 5);
    let msg = render(&i).expect_err("mis-sized").to_string();
    assert!(
        msg.contains("kp_t_norm") && msg.contains("grid is 12 x 5 but grid_t x grid_s is 12 x 6"),
        "{msg}"
    );
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -1e3..1e3f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(0.0),
        1 => Just(1e308),
        1 => Just(-f64::MAX),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// Random sizes, random values (NaN and infinities included), random truncation:
    /// rendering returns Ok or Err, never panics, and an Ok report has every figure.
    #[test]
    fn random_inputs_never_panic(
        nt in 0usize..6,
        ns in 0usize..6,
        demos in 0usize..3,
        values in proptest::collection::vec(value(), 0..40),
        cut in 0usize..4,
        duration in prop_oneof![Just(5.0), Just(0.0), Just(f64::NAN), 0.1..100.0f64],
    ) {
        let mut input = ReportInput::example(nt, ns, demos);
        input.duration_s = duration;
        let mut it = values.iter().copied().cycle();
        if !values.is_empty() {
            for v in input.kp_t_norm.iter_mut() { *v = it.next().unwrap_or(0.0).abs(); }
            for j in input.joints.iter_mut() {
                for v in j.std.iter_mut() { *v = it.next().unwrap_or(0.0); }
                for v in j.mean.iter_mut().step_by(3) { *v = it.next().unwrap_or(0.0); }
            }
            for d in input.demos.iter_mut() {
                for p in d.markers.iter_mut().flatten().step_by(7) { p[0] = it.next().unwrap_or(0.0); }
            }
            for c in input.components.iter_mut() { c.cov[0][1] = it.next().unwrap_or(0.0); }
        }
        match cut {
            1 => { input.kp_s_norm = ones(nt, ns / 2); }
            2 => { if let Some(j) = input.joints.first_mut() { j.mean = ones(nt.saturating_sub(1), ns); } }
            3 => { if let Some(s) = input.reproduction.first_mut() { s.points.truncate(1); } }
            _ => {}
        }
        if let Ok(report) = render(&input) {
            prop_assert_eq!(report.files.len(), FIGURE_NAMES.len());
            prop_assert_eq!(report.html.matches("<svg").count(), FIGURE_NAMES.len());
        }
    }
}

#[test]
fn extreme_magnitudes_render_without_panic() {
    for big in [1e308, -1e308, 1e-300, f64::MAX, f64::MIN_POSITIVE] {
        let mut i = small();
        set(&mut i.joints[0].mean, 0, 0, big);
        set(&mut i.joints[0].mean, 0, 1, -big);
        set(&mut i.joints[1].std, 0, 2, big.abs());
        set(&mut i.kp_t_norm, 0, 3, big.abs());
        i.demos[0].markers[1][1] = [big, -big, big];
        i.components[0].cov = [[big.abs(), 0.0], [0.0, big.abs()]];
        i.arm_snapshots[0].points[1] = [big, 0.0, -big];
        i.reproduction[0].points[1] = [big, 0.0, -big];
        let report = render(&i).expect("finite extremes are valid");
        assert_eq!(report.files.len(), FIGURE_NAMES.len());
    }
}
