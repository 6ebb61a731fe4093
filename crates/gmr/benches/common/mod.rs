//! The benchmark problem of benches/gmr.rs, examples/gmr_timing.rs and
//! examples/gmr_data.rs (and so of `cargo xtask bench --compare`): a random
//! K-component mixture in D dimensions (fixed seed) and uniform queries.

#![allow(dead_code)]

use faer::Mat;
use gmm_em::GaussianMixture;
use rand::{Rng, SeedableRng, rngs::StdRng};

/// A random K-component mixture in D dimensions (fixed seed): weights 1/K,
/// means uniform in [-3, 3], covariances B Bᵀ + 0.2 I with B uniform in
/// [-1, 1].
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
    GaussianMixture::new(w, means, covs).expect("valid mixture")
}

/// The benchmark mixture: K = 10, D = 6 (inputs 0 and 1, four outputs).
pub fn mixture() -> GaussianMixture {
    random_mixture(10, 6, 7)
}

/// `n` queries of two values uniform in [-4, 4], row-major.
pub fn queries(n: usize) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(1);
    (0..2 * n).map(|_| rng.random_range(-4.0..4.0)).collect()
}
