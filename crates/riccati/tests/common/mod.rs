//! Shared helpers of the integration tests (random systems, eigenvalues).
#![allow(dead_code, clippy::unwrap_used)]

use faer::Mat;
use faer::linalg::solvers::DenseSolveCore;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

pub fn randn(rng: &mut StdRng, r: usize, c: usize) -> Mat<f64> {
    // Sum of uniforms: good enough, no rand_distr needed.
    Mat::from_fn(r, c, |_, _| {
        (0..4).map(|_| rng.random::<f64>() - 0.5).sum::<f64>() * 1.7
    })
}

/// Random SPD matrix with eigenvalues spread over `spread` decades.
pub fn spd(rng: &mut StdRng, n: usize, spread: f64) -> Mat<f64> {
    let m = randn(rng, n, n);
    let q = m.qr().compute_thin_Q();
    let d = Mat::from_fn(n, n, |i, j| {
        if i == j {
            10f64.powf(spread * (rng.random::<f64>() - 0.5))
        } else {
            0.0
        }
    });
    let s = &q * &d * q.transpose();
    Mat::from_fn(n, n, |i, j| 0.5 * (s[(i, j)] + s[(j, i)]))
}

pub fn max_real_eig(a: &Mat<f64>) -> f64 {
    a.eigenvalues()
        .unwrap()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

pub fn spectral_radius(a: &Mat<f64>) -> f64 {
    a.eigenvalues()
        .unwrap()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

pub fn rel_diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    (a - b).norm_max() / a.norm_max().max(b.norm_max()).max(f64::MIN_POSITIVE)
}

pub fn blockdiag_inv(sigma: &Mat<f64>) -> Mat<f64> {
    let d = sigma.nrows();
    let inv = sigma.llt(faer::Side::Lower).unwrap().inverse();
    Mat::from_fn(
        2 * d,
        2 * d,
        |i, j| if i < d && j < d { inv[(i, j)] } else { 0.0 },
    )
}
