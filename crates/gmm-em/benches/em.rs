//! EM benchmarks: one iteration at N = 1e6, D = 6, K = 10 on one thread;
//! scaling in N and in K; the log-likelihood of a batch.
//!
//! Run: `cargo bench -p gmm-em --bench em`. Peer: `python3 bench/peers/gmm_sklearn.py`.

#![allow(missing_docs, clippy::unwrap_used)]

mod common;

use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use gmm_em::Stepper;

fn one_iteration(c: &mut Criterion) {
    let (n, d, k) = (1_000_000, 6, 10);
    let x = common::data(n, d, k);
    let mut g = c.benchmark_group("em_iteration");
    g.sample_size(10).measurement_time(Duration::from_secs(6));
    let mut st = Stepper::new(x.as_ref(), common::start(d, k), true).unwrap();
    g.bench_function("n1e6_d6_k10_1thread", |b| {
        b.iter(|| st.step(1e-6).unwrap());
    });
    g.finish();
}

fn scaling(c: &mut Criterion) {
    let d = 6;
    let mut g = c.benchmark_group("em_scaling");
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    for n in [10_000usize, 100_000, 1_000_000] {
        let x = common::data(n, d, 10);
        let mut st = Stepper::new(x.as_ref(), common::start(d, 10), true).unwrap();
        g.bench_with_input(BenchmarkId::new("n_k10", n), &n, |b, _| {
            b.iter(|| st.step(1e-6).unwrap());
        });
    }
    let x = common::data(100_000, d, 20);
    for k in [2usize, 5, 10, 20] {
        let mut st = Stepper::new(x.as_ref(), common::start(d, k), true).unwrap();
        g.bench_with_input(BenchmarkId::new("k_n1e5", k), &k, |b, _| {
            b.iter(|| st.step(1e-6).unwrap());
        });
    }
    g.finish();
}

fn loglik(c: &mut Criterion) {
    let (n, d, k) = (1_000_000, 6, 10);
    let x = common::data(n, d, k);
    let m = common::start(d, k);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("loglik");
    g.sample_size(10).measurement_time(Duration::from_secs(4));
    g.bench_function("n1e6_d6_k10_1thread", |b| {
        b.iter(|| pool.install(|| m.avg_log_likelihood(x.as_ref()).unwrap()));
    });
    g.finish();
}

criterion_group!(benches, one_iteration, scaling, loglik);
criterion_main!(benches);
