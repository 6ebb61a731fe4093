//! A rigid motion of the recordings (the motion-capture frame) is no
//! information about the task: the base frame moves with the recordings, so
//! every output but the Cartesian ones is unchanged to rounding.
#![allow(clippy::unwrap_used)]

#[path = "common/fixture.rs"]
mod fixture;

use fixture::fixture;
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use proptest::prelude::*;
use stiffness_learn::{
    Demo, GmmSettings, GridSettings, LearnSettings, Learned, Recordings, ValidLearnSettings, learn,
};

fn settings() -> ValidLearnSettings {
    LearnSettings {
        links: 8,
        grid: GridSettings {
            grid_t: 40,
            train_s: 8,
        },
        gmm: GmmSettings {
            components: 10,
            ..GmmSettings::default()
        },
        explore_end: Some(0.45),
        ..LearnSettings::default()
    }
    .check()
    .unwrap()
}

fn moved(rec: &Recordings, g: &Isometry3<f64>) -> Recordings {
    Recordings {
        demos: rec
            .demos
            .iter()
            .map(|d| Demo {
                markers: d
                    .markers
                    .iter()
                    .map(|ms| ms.iter().map(|p| g * p).collect())
                    .collect(),
                ..d.clone()
            })
            .collect(),
        n_markers: rec.n_markers,
    }
}

fn rigid(axis: Vector3<f64>, degrees: f64, shift: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(Vector3::from(shift)),
        UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), degrees.to_radians()),
    )
}

/// Every non-Cartesian output of `b` equals `a`'s: the stiffness maps to
/// `rel` of their largest value, the contrasts to 1e-4, the error figures
/// (distances) to 1e-6 relative (the reproduction is an integration over
/// time: rounding of 1e-16 grows to a few 1e-8 there).
fn assert_same(a: &Learned, b: &Learned, rel: f64, what: &str) {
    for (ga, gb) in [
        (a.kp_t_norm(), b.kp_t_norm()),
        (a.kp_s_norm(), b.kp_s_norm()),
    ] {
        let scale = ga.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (x, y) in ga.iter().zip(gb.iter()) {
            assert!((x - y).abs() <= rel * scale, "{what}: {x} vs {y}");
        }
    }
    let (sa, sb) = (a.stats(), b.stats());
    for (x, y) in [
        (sa.kp_t_contrast_distal, sb.kp_t_contrast_distal),
        (sa.kp_t_contrast_proximal, sb.kp_t_contrast_proximal),
        (sa.kp_s_contrast_distal, sb.kp_s_contrast_distal),
    ] {
        let (x, y) = (x.unwrap(), y.unwrap());
        assert!(
            (x - y).abs() <= 1e-4 * x.abs(),
            "{what}: contrast {x} vs {y}"
        );
    }
    assert_eq!(sa.gmm_iterations, sb.gmm_iterations, "{what}");
    assert_eq!(sa.warnings, sb.warnings, "{what}");
    for (x, y) in [
        (sa.fit_rmse, sb.fit_rmse),
        (sa.rest_length, sb.rest_length),
        (
            sa.reproduction.reproduction_rmse,
            sb.reproduction.reproduction_rmse,
        ),
        (
            sa.reproduction.tip_error_final,
            sb.reproduction.tip_error_final,
        ),
    ] {
        assert!((x - y).abs() <= 1e-6 * x.abs(), "{what}: {x} vs {y}");
    }
}

#[test]
fn the_issues_rigid_motions_change_no_stiffness() {
    let s = settings();
    let cases = [
        ("planar", Vector3::z(), 30.0, [0.1, -0.2, 0.3]),
        ("planar", Vector3::z(), 90.0, [0.0; 3]),
        ("planar", Vector3::x(), 90.0, [-1.0, 2.0, 0.5]),
        ("planar", Vector3::y(), 180.0, [0.0; 3]),
        ("spatial_small", Vector3::y(), 180.0, [0.3, 0.0, -0.1]),
        (
            "spatial_small",
            Vector3::new(1.0, -2.0, 0.5),
            137.0,
            [0.0; 3],
        ),
    ];
    let mut reference: Option<(&str, Learned)> = None;
    for (name, axis, deg, shift) in cases {
        if reference.as_ref().is_none_or(|(n, _)| *n != name) {
            reference = Some((name, learn(&fixture(name), &s, &mut |_| {}).unwrap()));
        }
        let there = moved(&fixture(name), &rigid(axis, deg, shift));
        let b = learn(&there, &s, &mut |_| {}).unwrap();
        let what = format!("{name} turned {deg} deg about {axis:?}");
        assert_same(&reference.as_ref().unwrap().1, &b, 1e-6, &what);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3))]

    #[test]
    fn random_rigid_motions_change_no_stiffness(
        axis in prop::array::uniform3(-1.0f64..1.0),
        deg in -180.0f64..180.0,
        shift in prop::array::uniform3(-3.0f64..3.0),
    ) {
        let axis = Vector3::from(axis);
        prop_assume!(axis.norm() > 0.1);
        let rec = fixture("spatial_small");
        let s = settings();
        let a = learn(&rec, &s, &mut |_| {}).unwrap();
        let b = learn(&moved(&rec, &rigid(axis, deg, shift)), &s, &mut |_| {}).unwrap();
        assert_same(&a, &b, 1e-6, "random motion");
    }
}
