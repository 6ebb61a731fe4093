//! The base frame comes wholly from the recordings: a rigid motion of the
//! recordings moves the estimated frame with them and leaves every joint
//! variable unchanged.
#![allow(clippy::unwrap_used)]

use continuum_kinematics::{
    Demo, Recordings, base_from_axes, estimate_base, extract_recordings, extract_recordings_in,
};
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

/// An arm of length 0.4 along +x bent as a circular arc of curvature
/// `kappa` in the plane through x at angle `phi` about x.
fn arc(kappa: f64, phi: f64, m: usize) -> Vec<Point3<f64>> {
    let n = Vector3::new(0.0, phi.cos(), phi.sin());
    (0..m)
        .map(|i| {
            let s = 0.4 * i as f64 / (m - 1) as f64;
            let (along, across) = if kappa.abs() < 1e-12 {
                (s, 0.0)
            } else {
                ((kappa * s).sin() / kappa, (1.0 - (kappa * s).cos()) / kappa)
            };
            Point3::new(along, 0.0, 0.0) + n * across
        })
        .collect()
}

/// Two demos that bend mostly in the plane at angle `plane` (and a little
/// out of it), biased to one side.
fn recordings(plane: f64) -> Recordings {
    let demo = |id: i64, phase: f64| Demo {
        id,
        times: (0..30).map(|k| k as f64 * 0.1).collect(),
        markers: (0..30)
            .map(|k| {
                let u = k as f64 / 29.0;
                arc(
                    0.5 + 2.0 * (6.0 * u + phase).sin(),
                    plane + 0.15 * (4.0 * u + phase).cos(),
                    6,
                )
            })
            .collect(),
    };
    Recordings {
        demos: vec![demo(1, 0.0), demo(2, 1.3)],
        n_markers: 6,
    }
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

#[test]
fn roll_follows_the_plane_of_motion_with_its_sign() {
    // bends towards +y (positive curvature on average): y is +y, z is +z
    let base = estimate_base(&recordings(0.0)).unwrap();
    let r = base.rotation.to_rotation_matrix();
    assert!((r * Vector3::x() - Vector3::x()).norm() < 0.05, "{r}");
    assert!((r * Vector3::y() - Vector3::y()).norm() < 0.05, "{r}");
    // the same recordings bent in the x-z plane: y turns onto +z
    let base = estimate_base(&recordings(std::f64::consts::FRAC_PI_2)).unwrap();
    let y = base.rotation * Vector3::y();
    assert!((y - Vector3::z()).norm() < 0.05, "{y}");
}

#[test]
fn a_given_frame_is_orthonormalised_and_checked() {
    let b = base_from_axes(
        &Point3::new(1.0, 2.0, 3.0),
        &Vector3::new(0.0, 2.0, 0.0),
        &Vector3::new(1.0, 1.0, 0.0),
    )
    .unwrap();
    assert!((b.rotation * Vector3::x() - Vector3::y()).norm() < 1e-12);
    assert!((b.rotation * Vector3::y() - Vector3::x()).norm() < 1e-12);
    assert!((b.rotation * Vector3::z() + Vector3::z()).norm() < 1e-12);
    let o = Point3::origin();
    for (x, y) in [
        (Vector3::zeros(), Vector3::y()),
        (Vector3::x(), Vector3::x() * 3.0),
        (Vector3::x(), Vector3::new(f64::NAN, 0.0, 0.0)),
    ] {
        let e = base_from_axes(&o, &x, &y).unwrap_err().to_string();
        assert!(e.starts_with("bad base frame"), "{e}");
    }
    // in the frame the estimate gives, the joints are the estimate's
    let rec = recordings(0.3);
    let est = estimate_base(&rec).unwrap();
    let x = est.rotation * Vector3::x();
    let y = est.rotation * Vector3::y();
    let given = base_from_axes(&Point3::from(est.translation.vector), &x, &y).unwrap();
    let a = extract_recordings(&rec, 5, None).unwrap();
    let b = extract_recordings_in(&rec, 5, None, Some(given)).unwrap();
    for (da, db) in a.samples.iter().zip(&b.samples) {
        for (sa, sb) in da.iter().zip(db) {
            for (ja, jb) in sa.joints.iter().zip(&sb.joints) {
                for (u, v) in ja.to_array().iter().zip(jb.to_array()) {
                    assert!((u - v).abs() < 1e-9);
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn rigid_motions_move_the_frame_and_keep_the_joints(
        axis in prop::array::uniform3(-1.0f64..1.0),
        angle in -std::f64::consts::PI..std::f64::consts::PI,
        shift in prop::array::uniform3(-2.0f64..2.0),
        plane in -3.0f64..3.0,
    ) {
        let axis = Vector3::from(axis);
        prop_assume!(axis.norm() > 0.1);
        let rot = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
        let g = Isometry3::from_parts(Translation3::from(Vector3::from(shift)), rot);
        let rec = recordings(plane);
        let there = moved(&rec, &g);
        let b0 = estimate_base(&rec).unwrap();
        let b1 = estimate_base(&there).unwrap();
        let expect: Rotation3<f64> = (g * b0).rotation.to_rotation_matrix();
        let got = b1.rotation.to_rotation_matrix();
        prop_assert!((expect.matrix() - got.matrix()).norm() < 1e-9, "{} vs {}", expect, got);
        prop_assert!(((g * b0).translation.vector - b1.translation.vector).norm() < 1e-9);
        let j0 = extract_recordings(&rec, 6, None).unwrap();
        let j1 = extract_recordings(&there, 6, None).unwrap();
        prop_assert!((j0.chain.rest_length() - j1.chain.rest_length()).abs() < 1e-12);
        for (d0, d1) in j0.samples.iter().zip(&j1.samples) {
            for (s0, s1) in d0.iter().zip(d1) {
                for (a, b) in s0.joints.iter().zip(&s1.joints) {
                    for (u, v) in a.to_array().iter().zip(b.to_array()) {
                        prop_assert!((u - v).abs() < 1e-9, "{} vs {}", u, v);
                    }
                }
            }
        }
    }
}
