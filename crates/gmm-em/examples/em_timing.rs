//! CPU-time per EM iteration (N = 1e6, D = 6, K = 10, one thread), robust to a
//! busy machine: reads this thread's time on CPU from /proc/thread-self/schedstat.
//! Same data and start as benches/em.rs and bench/peers/gmm_sklearn.py.
//!
//! `cargo run --release -p gmm-em --example em_timing -- [N] [K] [iterations] [clusters in the data, default K]`

#![allow(missing_docs, clippy::unwrap_used, clippy::print_stdout)]

#[path = "../benches/common/mod.rs"]
mod common;

use std::time::Instant;

use gmm_em::Stepper;

fn cpu_ns() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(f64::NAN)
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let n = args.first().copied().unwrap_or(1_000_000);
    let k = args.get(1).copied().unwrap_or(10);
    let iters = args.get(2).copied().unwrap_or(5);
    let clusters = args.get(3).copied().unwrap_or(k);
    let x = common::data(n, 6, clusters);
    let mut st = Stepper::new(x.as_ref(), common::start(6, k), true).unwrap();
    let (c0, w0) = (cpu_ns(), Instant::now());
    for _ in 0..iters {
        st.step(1e-6).unwrap();
    }
    let cpu = (cpu_ns() - c0) / 1e6 / iters as f64;
    let wall = w0.elapsed().as_secs_f64() * 1e3 / iters as f64;
    let (c1, w1) = (cpu_ns(), Instant::now());
    let ll = st.avg_log_likelihood();
    let lcpu = (cpu_ns() - c1) / 1e6;
    let lwall = w1.elapsed().as_secs_f64() * 1e3;
    println!(
        "rust em n={n} d=6 k={k}: {cpu:.1} ms/iter CPU, {wall:.1} ms/iter wall; loglik pass {lcpu:.1} ms CPU, {lwall:.1} ms wall (ll {ll:.6})"
    );
}
