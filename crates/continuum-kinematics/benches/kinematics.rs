//! Benchmarks: per-sample joint extraction and forward kinematics.
#![allow(missing_docs)]

use continuum_kinematics::{Chain, JointExtractor, LinkJoint};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Point3};
use std::hint::black_box;
use std::time::Duration;

fn sample_markers(m: usize) -> Vec<Point3<f64>> {
    let chain = Chain::new(200, 0.4, Isometry3::identity()).expect("chain");
    let joints: Vec<LinkJoint> = (0..200)
        .map(|i| {
            let s = i as f64 / 199.0;
            LinkJoint {
                theta_x: 0.0,
                theta_y: 0.004 * (3.0 * s).sin(),
                theta_z: 0.01 - 0.006 * s,
                dl: 1e-5,
            }
        })
        .collect();
    let shape = chain.forward(&joints).expect("fk");
    let len = shape.length();
    (0..m)
        .map(|j| shape.point_at_arclength(len * j as f64 / (m - 1) as f64))
        .collect()
}

fn bench(c: &mut Criterion) {
    let markers = sample_markers(10);
    let ex = JointExtractor::new(50, 0.4, Isometry3::identity()).expect("extractor");
    let joints = ex.extract(&markers).expect("extract").joints;
    let mut g = c.benchmark_group("kinematics");
    g.sample_size(20).measurement_time(Duration::from_secs(3));
    let mut scratch = Vec::new();
    g.bench_function("extract_10_markers_50_links", |b| {
        b.iter(|| ex.extract_with(black_box(&markers), &mut scratch))
    });
    g.bench_function("forward_50_links", |b| {
        b.iter(|| ex.chain().forward(black_box(&joints)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
