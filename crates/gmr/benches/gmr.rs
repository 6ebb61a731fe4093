//! GMR speed: one query (K = 10, I = 2, O = 4) and a batch of 1e6 queries
//! (allocating its result, and into buffers allocated once).
//!
//! Run: `cargo bench -p gmr --bench gmr`. Peer: `python3 bench/peers/gmr_python.py`.
#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gmr::{Conditioner, Workspace};

mod common;

fn bench(c: &mut Criterion) {
    let cond = Conditioner::new(&common::mixture(), &[0, 1]).unwrap();
    let queries = common::queries(1_000_000);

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
    // The same into buffers allocated once: the predictions without the
    // first touch of 160 MB of fresh memory.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let (mut means, mut covs) = (vec![0.0; 4_000_000], vec![0.0; 16_000_000]);
    g.bench_function("predict_batch_into 1e6 threads=1", |b| {
        b.iter(|| {
            one.install(|| cond.predict_batch_into(&queries, &mut means, &mut covs))
                .unwrap();
            black_box(&means);
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
