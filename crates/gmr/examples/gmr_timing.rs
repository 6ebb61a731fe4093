//! CPU time per GMR query (K = 10, I = 2, O = 4, the mixture of
//! benches/gmr.rs), single queries and a batch, on one thread; robust to a
//! busy machine: reads this thread's time on CPU from
//! /proc/thread-self/schedstat.
//!
//! `cargo run --release -p gmr --example gmr_timing -- [queries]`

#![allow(missing_docs, clippy::unwrap_used, clippy::print_stdout)]

use std::hint::black_box;

use gmr::{Conditioner, Workspace};

#[path = "../benches/common/mod.rs"]
mod common;

fn cpu_ns() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(f64::NAN)
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().unwrap())
        .unwrap_or(1_000_000);
    let cond = Conditioner::new(&common::mixture(), &[0, 1]).unwrap();
    let queries = common::queries(n);
    let mut ws = Workspace::new(&cond);
    let (mut mean, mut cov) = ([0.0; 4], [0.0; 16]);
    let c0 = cpu_ns();
    for q in queries.chunks_exact(2) {
        cond.predict_into(black_box(q), &mut ws, &mut mean, &mut cov)
            .unwrap();
        black_box(&mean);
    }
    let single = (cpu_ns() - c0) / n as f64;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let batch = pool.install(|| {
        let c1 = cpu_ns();
        black_box(cond.predict_batch(&queries).unwrap());
        (cpu_ns() - c1) / n as f64
    });
    let mut means = Vec::with_capacity(n * 4);
    means.resize(n * 4, 0.0);
    let mut covs = Vec::with_capacity(n * 16);
    covs.resize(n * 16, 0.0);
    let into = pool.install(|| {
        let c1 = cpu_ns();
        cond.predict_batch_into(&queries, &mut means, &mut covs)
            .unwrap();
        (cpu_ns() - c1) / n as f64
    });
    println!(
        "gmr K=10 I=2 O=4, {n} queries, one thread, CPU time per query: {single:.1} ns single (predict_into), {batch:.1} ns predict_batch, {into:.1} ns predict_batch_into (buffers allocated and touched beforehand)"
    );
}
