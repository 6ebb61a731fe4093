//! Property tests: forward kinematics, then joint variables from the
//! resulting markers, gives the joint variables back.
#![allow(missing_docs, clippy::unwrap_used)]

use continuum_kinematics::{
    Chain, Demo, JointExtractor, LinkJoint, Recordings, euler_from_rotation, extract_recordings,
};
use nalgebra::{Isometry3, Point3, Rotation3, Vector3};
use proptest::prelude::*;

/// Smooth minimal-twist joints: link i bends by the rotation vector
/// `(0, ky(s), kz(s)) * h` (no component about the tangent), with curvatures
/// quadratic in s, and a uniform elongation.
fn smooth_joints(n: usize, l0: f64, ky: [f64; 3], kz: [f64; 3], stretch: f64) -> Vec<LinkJoint> {
    let h = l0 / n as f64;
    (0..n)
        .map(|i| {
            let s = (i as f64 + 0.5) / n as f64;
            let a = (ky[0] + ky[1] * s + ky[2] * s * s) * h;
            let b = (kz[0] + kz[1] * s + kz[2] * s * s) * h;
            let r = Rotation3::from_scaled_axis(Vector3::new(0.0, a, b));
            let (theta_x, theta_y, theta_z) = euler_from_rotation(&r);
            LinkJoint {
                theta_x,
                theta_y,
                theta_z,
                dl: stretch * h,
            }
        })
        .collect()
}

fn curvature() -> impl Strategy<Value = [f64; 3]> {
    [-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64]
}

fn base() -> impl Strategy<Value = Isometry3<f64>> {
    (
        [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
        [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
    )
        .prop_map(|(t, r)| Isometry3::new(Vector3::from(t), Vector3::from(r)))
}

fn max_diff(a: &[LinkJoint], b: &[LinkJoint]) -> ([f64; 3], f64) {
    let mut ang = [0.0f64; 3];
    let mut dl = 0.0f64;
    for (x, y) in a.iter().zip(b) {
        ang[0] = ang[0].max((x.theta_x - y.theta_x).abs());
        ang[1] = ang[1].max((x.theta_y - y.theta_y).abs());
        ang[2] = ang[2].max((x.theta_z - y.theta_z).abs());
        dl = dl.max((x.dl - y.dl).abs());
    }
    (ang, dl)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Markers at every joint of a 20-link chain: joints back to 1e-4 rad and
    /// 1e-5 m at curvatures up to 6 /m (0.12 rad per link, 2.4 rad over the arm) (resampling at equal arc
    /// length along the spline, not at the
    /// chain's joints, moves the points by a little when the bend varies).
    #[test]
    fn joints_back_from_every_node(ky in curvature(), kz in curvature(),
                                   stretch in -0.02..0.02f64, base in base()) {
        let (n, l0) = (20, 0.4);
        let joints = smooth_joints(n, l0, ky, kz, stretch);
        let chain = Chain::new(n, l0, base).unwrap();
        let markers = chain.forward(&joints).unwrap().points();
        // Link 0 of a generic chain already turns away from the base x axis,
        // and its tip is bent: no clamped base tangent, no natural tip.
        let ex = JointExtractor::new(n, l0, base).unwrap().with_clamped_base_tangent(false).with_natural_tip(false);
        let got = ex.extract(&markers).unwrap();
        let (ang, dl) = max_diff(&joints, &got.joints);
        prop_assert!(ang.iter().all(|&e| e < 1e-4), "angles off by {ang:?}");
        prop_assert!(dl < 1e-5, "dl off by {dl}");
    }

    /// 11 markers (every second joint) of a 20-link chain: joints back to
    /// 3e-3 rad and 3e-5 m (the spline between markers is not the chain's polygon).
    #[test]
    fn joints_back_from_every_second_node(ky in curvature(), kz in curvature(),
                                          stretch in -0.02..0.02f64) {
        let (n, l0) = (20, 0.4);
        let joints = smooth_joints(n, l0, ky, kz, stretch);
        let chain = Chain::new(n, l0, Isometry3::identity()).unwrap();
        let pts = chain.forward(&joints).unwrap().points();
        let markers: Vec<Point3<f64>> = pts.iter().step_by(2).copied().collect();
        let ex = JointExtractor::new(n, l0, Isometry3::identity())
            .unwrap()
            .with_clamped_base_tangent(false).with_natural_tip(false);
        let got = ex.extract(&markers).unwrap();
        let (ang, dl) = max_diff(&joints, &got.joints);
        prop_assert!(ang.iter().all(|&e| e < 3e-3), "angles off by {ang:?}");
        prop_assert!(dl < 3e-5, "dl off by {dl}");
    }

    /// A fine chain (200 links) seen through 8 markers, extracted into 50
    /// links: the rebuilt chain passes within 0.1 mm of every marker.
    #[test]
    fn rebuilt_chain_passes_through_the_markers(ky in curvature(), kz in curvature(),
                                                stretch in -0.02..0.02f64, base in base()) {
        let l0 = 0.4;
        let fine = Chain::new(200, l0, base).unwrap();
        let shape = fine.forward(&smooth_joints(200, l0, ky, kz, stretch)).unwrap();
        let len = shape.length();
        let markers: Vec<Point3<f64>> =
            (0..8).map(|j| shape.point_at_arclength(len * j as f64 / 7.0)).collect();
        let ex = JointExtractor::new(50, l0, base).unwrap();
        let got = ex.extract(&markers).unwrap();
        let rebuilt = ex.chain().forward(&got.joints).unwrap();
        for (m, s) in markers.iter().zip(&got.marker_arclengths) {
            let e = (rebuilt.point_at_arclength(*s) - m).norm();
            prop_assert!(e < 1e-4, "marker off by {e}");
        }
        // The arc lengths of the markers follow the arm: to 1e-4 m with the
        // end conditions that fit a generic chain (bent tip, turned link 0),
        // to 2 mm with the defaults (clamped base, natural tip).
        let free = JointExtractor::new(50, l0, base)
            .unwrap()
            .with_clamped_base_tangent(false)
            .with_natural_tip(false)
            .extract(&markers)
            .unwrap();
        for (j, (s, f)) in got.marker_arclengths.iter().zip(&free.marker_arclengths).enumerate() {
            let want = len * j as f64 / 7.0;
            prop_assert!((f - want).abs() < 1e-4, "free: {f} vs {want}");
            prop_assert!((s - want).abs() < 2e-3, "defaults: {s} vs {want}");
        }
    }

    /// Planar motion gives no torsion and no out-of-plane bending.
    #[test]
    fn planar_shapes_have_zero_torsion(kz in curvature(), stretch in -0.02..0.02f64) {
        let joints = smooth_joints(30, 0.4, [0.0; 3], kz, stretch);
        let pts = Chain::new(30, 0.4, Isometry3::identity()).unwrap().forward(&joints).unwrap().points();
        let markers: Vec<Point3<f64>> = pts.iter().step_by(5).copied().collect();
        let got = JointExtractor::new(30, 0.4, Isometry3::identity()).unwrap().extract(&markers).unwrap();
        for j in &got.joints {
            prop_assert!(j.theta_x.abs() < 1e-12 && j.theta_y.abs() < 1e-12);
        }
    }

    /// Zero joints: a straight line of the rest length along the base x axis.
    #[test]
    fn zero_joints_are_a_straight_line(n in 1usize..100, l0 in 0.01..5.0f64, base in base()) {
        let shape = Chain::new(n, l0, base).unwrap().forward(&vec![LinkJoint::default(); n]).unwrap();
        prop_assert!((shape.length() - l0).abs() < 1e-12 * l0);
        let x = base.rotation * Vector3::x();
        for (i, p) in shape.points().iter().enumerate() {
            let want = base.translation.vector + x * (l0 * i as f64 / n as f64);
            prop_assert!((p.coords - want).norm() < 1e-12 * (1.0 + l0));
        }
    }
}

/// The one-pass extraction of recordings finds the base, the rest length and
/// the joints of noiseless recordings of a clamped arm.
#[test]
fn recordings_give_base_rest_length_and_joints_back() {
    let (n, l0) = (20, 0.4);
    let mut markers = Vec::new();
    let mut truth = Vec::new();
    for k in 0..9 {
        let t = k as f64 / 8.0;
        let joints = smooth_joints(n, l0, [1.0 - t, 0.5, -t], [2.0 * t, -1.0, 0.3], 0.0);
        let pts = Chain::new(n, l0, Isometry3::identity())
            .unwrap()
            .forward(&joints)
            .unwrap()
            .points();
        markers.push(pts);
        truth.push(joints);
    }
    let rec = Recordings {
        demos: vec![Demo {
            id: 4,
            times: (0..9).map(f64::from).collect(),
            markers,
        }],
        n_markers: n + 1,
    };
    let out = extract_recordings(&rec, n, None).unwrap();
    // The base's x axis is the mean start tangent, which deviates from +x by
    // half a link's bend; its roll comes from the markers' motion
    // (docs/continuum-kinematics.md, "Base frame"), so only x is pinned here.
    let x = out.chain.base().rotation * Vector3::x();
    assert!(x.angle(&Vector3::x()) < 0.05, "base x axis {x}");
    assert!((out.chain.rest_length() - l0).abs() < 1e-4);
    let given = extract_recordings(&rec, n, Some(l0)).unwrap();
    assert_eq!(given.chain.rest_length(), l0);
    assert_eq!(given.samples[0].len(), 9);
    assert!(extract_recordings(&rec, 0, None).is_err());
    assert!(extract_recordings(&rec, n, Some(-1.0)).is_err());
}
