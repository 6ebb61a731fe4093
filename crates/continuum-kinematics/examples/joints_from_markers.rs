//! Joint variables from marker positions, and the forward-kinematics round
//! trip: a bent, twisted and stretched arm of 30 links is seen through 7
//! markers; the joint variables are read back from the markers and forward
//! kinematics of them must pass through the markers again. Then the same
//! from a set of recordings, with the base frame and the rest length
//! estimated from the data (what `stiffness joints` does).
//!
//! `cargo run -p continuum-kinematics --example joints_from_markers`

#![allow(clippy::print_stdout, reason = "an example prints its results")]

use std::error::Error;

use continuum_kinematics::{
    Chain, Demo, JointExtractor, LinkJoint, Recordings, extract_recordings, link_s,
};
use nalgebra::{Isometry3, Point3, Vector3};

const LINKS: usize = 30;
const REST_LENGTH: f64 = 0.4;

/// A smooth pose: bending in two planes, a little torsion, 1% stretch; `phase`
/// moves it.
fn pose(phase: f64) -> Vec<LinkJoint> {
    (0..LINKS)
        .map(|i| {
            let s = link_s(i, LINKS);
            LinkJoint {
                theta_x: 0.004 * (1.0 + phase),
                theta_y: 0.03 * (2.0 * s + phase).sin(),
                theta_z: 0.06 * (1.0 - s) + 0.02 * phase,
                dl: 0.01 * REST_LENGTH / LINKS as f64,
            }
        })
        .collect()
}

/// Marker positions at `m` equally spaced arc lengths, base first.
fn markers(
    chain: &Chain,
    joints: &[LinkJoint],
    m: usize,
) -> Result<Vec<Point3<f64>>, Box<dyn Error>> {
    let shape = chain.forward(joints)?;
    let step = shape.length() / (m - 1) as f64;
    Ok((0..m)
        .map(|j| shape.point_at_arclength(step * j as f64))
        .collect())
}

fn main() -> Result<(), Box<dyn Error>> {
    // One sample: the arm's base at the origin, pointing along +x.
    let base = Isometry3::identity();
    let chain = Chain::new(LINKS, REST_LENGTH, base)?;
    let truth = pose(0.3);
    let seen = markers(&chain, &truth, 7)?;

    let extractor = JointExtractor::new(LINKS, REST_LENGTH, base)?;
    let sample = extractor.extract(&seen)?;
    let rebuilt = chain.forward(&sample.joints)?;
    let worst = seen
        .iter()
        .zip(&sample.marker_arclengths)
        .map(|(m, s)| (rebuilt.point_at_arclength(*s) - m).norm())
        .fold(0.0, f64::max);
    println!(
        "one sample: tip at {:.4?}, markers rebuilt to {:.2e} m",
        rebuilt.points()[LINKS].coords.as_slice(),
        worst
    );
    // Between the markers the arm is only known through the spline.
    let true_shape = chain.forward(&truth)?;
    let gap = (0..=100)
        .map(|k| {
            let sigma = true_shape.length() * k as f64 / 100.0;
            (rebuilt.point_at_arclength(sigma) - true_shape.point_at_arclength(sigma)).norm()
        })
        .fold(0.0, f64::max);
    println!("rebuilt arm within {gap:.2e} m of the true arm between the markers");
    if worst > 1e-4 {
        return Err(format!("the round trip misses a marker by {worst} m").into());
    }

    // Recordings: 3 demos of 20 samples each, base shifted and turned, rest
    // length unknown (estimated: the median length of the markers' curves).
    let base = Isometry3::new(Vector3::new(0.1, 0.0, 0.05), Vector3::new(0.0, 0.0, 0.2));
    let chain = Chain::new(LINKS, REST_LENGTH, base)?;
    let mut demos = Vec::new();
    for id in 0..3 {
        let mut times = Vec::new();
        let mut sample_markers = Vec::new();
        for k in 0..20 {
            let phase = k as f64 / 19.0 + 0.1 * id as f64;
            times.push(k as f64 * 0.05);
            sample_markers.push(markers(&chain, &pose(phase), 7)?);
        }
        demos.push(Demo {
            id,
            times,
            markers: sample_markers,
        });
    }
    let rec = Recordings {
        demos,
        n_markers: 7,
    };
    let out = extract_recordings(&rec, LINKS, None)?;
    let est = out.chain.base();
    println!(
        "recordings: base at {:.4?}, rest length {:.4} m (true 0.4 m stretched by 1%: {:.4} m)",
        est.translation.vector.as_slice(),
        out.chain.rest_length(),
        1.01 * REST_LENGTH
    );
    let mut worst: f64 = 0.0;
    for (demo, joints) in rec.demos.iter().zip(&out.samples) {
        for (seen, sample) in demo.markers.iter().zip(joints) {
            let shape = out.chain.forward(&sample.joints)?;
            for (m, s) in seen.iter().zip(&sample.marker_arclengths) {
                worst = worst.max((shape.point_at_arclength(*s) - m).norm());
            }
        }
    }
    println!(
        "recordings: {} samples, markers rebuilt to {worst:.2e} m",
        rec.n_samples()
    );
    if worst > 1e-3 {
        return Err(format!("the round trip misses a marker by {worst} m").into());
    }
    Ok(())
}
