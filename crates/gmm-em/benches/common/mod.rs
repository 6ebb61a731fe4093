//! Deterministic benchmark data, the same recipe as bench/peers/gmm_sklearn.py.
//!
//! Row n belongs to cluster k = n mod K; x = c_k + A_k e with e_j approximately
//! standard normal (Irwin-Hall sum of four uniforms from splitmix64 of
//! n * D * 4 + j * 4 + m), c_k[j] = 4 sin(1 + k + 2 j) * (k + 1) / K * 3,
//! A_k[i][j] = 1 / (1 + i + j + k) for j <= i (0 above).

use faer::Mat;
use gmm_em::GaussianMixture;

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn uniform(x: u64) -> f64 {
    (splitmix64(x) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Centre of cluster `k`, dimension `j`, of `kk` clusters.
pub fn center(k: usize, j: usize, kk: usize) -> f64 {
    4.0 * (1.0 + k as f64 + 2.0 * j as f64).sin() * (k as f64 + 1.0) / kk as f64 * 3.0
}

/// N x D data from K clusters.
pub fn data(n: usize, d: usize, kk: usize) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(n, d);
    let mut e = vec![0.0; d];
    for r in 0..n {
        let k = r % kk;
        for (j, ej) in e.iter_mut().enumerate() {
            let base = (r * d * 4 + j * 4) as u64;
            let s: f64 = (0..4).map(|m| uniform(base + m)).sum();
            *ej = (s - 2.0) * 3f64.sqrt();
        }
        for i in 0..d {
            let mut v = center(k, i, kk);
            for (j, ej) in e.iter().enumerate().take(i + 1) {
                v += ej / (1 + i + j + k) as f64;
            }
            out[(r, i)] = v;
        }
    }
    out
}

/// The start of every timed EM: weights 1/K, means c_k + 0.5, covariances 2 I.
pub fn start(d: usize, kk: usize) -> GaussianMixture {
    GaussianMixture::new(
        vec![1.0 / kk as f64; kk],
        (0..kk)
            .map(|k| (0..d).map(|j| center(k, j, kk) + 0.5).collect())
            .collect(),
        (0..kk).map(|_| Mat::<f64>::identity(d, d) * 2.0).collect(),
    )
    .expect("valid start")
}
