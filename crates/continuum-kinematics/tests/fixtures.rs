//! The sample recordings of fixtures/arm: base near the identity at the
//! origin, rest length near 0.4 m, round trip near the 1 mm marker noise.
#![allow(missing_docs, clippy::unwrap_used)]

use std::collections::BTreeMap;

use continuum_kinematics::{Demo, Recordings, extract_recordings};
use nalgebra::Point3;

/// Samples of one demo: time (as bits) to (marker, position).
type Samples = BTreeMap<u64, Vec<(usize, Point3<f64>)>>;

/// Reads a fixture DEMOS.csv (sorted, complete: no validation here; the CLI's
/// reader is tested in stiffness-cli).
fn read(name: &str) -> Recordings {
    let path = format!(
        "{}/../../fixtures/arm/{name}/DEMOS.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).unwrap();
    let mut demos: BTreeMap<i64, Samples> = BTreeMap::new();
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line.split(',').map(|f| f.trim().parse().unwrap()).collect();
        demos
            .entry(v[0] as i64)
            .or_default()
            .entry(v[1].to_bits())
            .or_default()
            .push((v[2] as usize, Point3::new(v[3], v[4], v[5])));
    }
    let mut n_markers = 0;
    let demos = demos
        .into_iter()
        .map(|(id, samples)| {
            let mut times = Vec::new();
            let mut markers = Vec::new();
            for (t, mut m) in samples {
                m.sort_by_key(|(j, _)| *j);
                n_markers = m.len();
                times.push(f64::from_bits(t));
                markers.push(m.into_iter().map(|(_, p)| p).collect());
            }
            Demo { id, times, markers }
        })
        .collect();
    Recordings { demos, n_markers }
}

fn check(name: &str, links: usize) {
    let rec = read(name);
    let out = extract_recordings(&rec, links, None).unwrap();
    let base = *out.chain.base();
    assert!(
        base.translation.vector.norm() < 1e-3,
        "{name}: base at {}",
        base.translation.vector
    );
    // The arm points along +x; the roll follows the markers' motion: for
    // the planar set (x-y plane, the target at +y) y is +y.
    let x = base.rotation * nalgebra::Vector3::x();
    assert!(
        x.x > 0.0 && x.angle(&nalgebra::Vector3::x()) < 0.05,
        "{name}: base x axis {x}"
    );
    if name == "planar" {
        assert!(
            base.rotation.angle() < 0.05,
            "{name}: base turned by {}",
            base.rotation.angle()
        );
    }
    assert!(
        (out.chain.rest_length() - 0.4).abs() < 0.004,
        "{name}: L0 {}",
        out.chain.rest_length()
    );
    let (mut sse, mut count) = (0.0, 0usize);
    for (d, samples) in rec.demos.iter().zip(&out.samples) {
        for (markers, sj) in d.markers.iter().zip(samples) {
            let shape = out.chain.forward(&sj.joints).unwrap();
            for (m, s) in markers.iter().zip(&sj.marker_arclengths) {
                sse += (shape.point_at_arclength(*s) - m).norm_squared();
                count += 1;
            }
            // Relative rotations of neighbouring links stay small: no jumps.
            for j in &sj.joints {
                assert!(j.theta_y.abs() < 0.5 && j.theta_z.abs() < 0.5 && j.theta_x.abs() < 0.05);
            }
        }
    }
    // Continuity in time: no jumps between neighbouring samples.
    for samples in &out.samples {
        for w in samples.windows(2) {
            for (a, b) in w[0].joints.iter().zip(&w[1].joints) {
                let jump = (a.theta_y - b.theta_y)
                    .abs()
                    .max((a.theta_z - b.theta_z).abs());
                assert!(jump < 0.2, "{name}: jump of {jump} rad between samples");
            }
        }
    }
    let rmse = (sse / count as f64).sqrt();
    // 1 mm noise per coordinate; only marker 0 (replaced by the base) is off.
    assert!(rmse < 1.5e-3, "{name}: round trip {rmse}");
}

#[test]
fn planar_recordings() {
    check("planar", 20);
    check("planar", 50);
}

#[test]
fn spatial_recordings() {
    check("spatial_small", 20);
}
