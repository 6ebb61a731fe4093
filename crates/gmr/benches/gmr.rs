//! GMR speed: one query (K = 10, I = 2, O = 4) and a batch of 1e6 queries.
#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use faer::Mat;
use gmm_em::GaussianMixture;
use gmr::{Conditioner, Workspace};
use rand::{Rng, SeedableRng, rngs::StdRng};

/// A random K-component mixture in D dimensions (fixed seed).
pub fn random_mixture(k: usize, d: usize, seed: u64) -> GaussianMixture {
    let mut rng = StdRng::seed_from_u64(seed);
    let w = vec![1.0 / k as f64; k];
    let means = (0..k)
        .map(|_| (0..d).map(|_| rng.random_range(-3.0..3.0)).collect())
        .collect();
    let covs = (0..k)
        .map(|_| {
            let b = Mat::<f64>::from_fn(d, d, |_, _| rng.random_range(-1.0..1.0));
            let a = &b * b.transpose();
            Mat::from_fn(d, d, |i, j| {
                let v = if i <= j { a[(i, j)] } else { a[(j, i)] };
                v + if i == j { 0.2 } else { 0.0 }
            })
        })
        .collect();
    GaussianMixture::new(w, means, covs).unwrap()
}

fn bench(c: &mut Criterion) {
    let gmm = random_mixture(10, 6, 7);
    let cond = Conditioner::new(&gmm, &[0, 1]).unwrap();
    let mut rng = StdRng::seed_from_u64(1);
    let queries: Vec<f64> = (0..2_000_000)
        .map(|_| rng.random_range(-4.0..4.0))
        .collect();

    let mut g = c.benchmark_group("gmr");
    g.sample_size(20).measurement_time(Duration::from_secs(3));
    let mut ws = Workspace::new(&cond);
    let (mut mean, mut cov) = ([0.0; 4], [0.0; 16]);
    let mut i = 0usize;
    g.bench_function("predict_into K10 I2 O4", |b| {
        b.iter(|| {
            i = (i + 2) % 2048;
            cond.predict_into(black_box(&queries[i..i + 2]), &mut ws, &mut mean, &mut cov)
                .unwrap();
            black_box(&mean);
        })
    });
    g.finish();

    let mut g = c.benchmark_group("gmr_batch");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.throughput(Throughput::Elements(1_000_000));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(format!("predict_batch 1e6 threads={threads}"), |b| {
            b.iter(|| black_box(pool.install(|| cond.predict_batch(&queries)).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
