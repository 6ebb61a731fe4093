//! Shared helpers of the gmr integration tests: random mixtures and exact
//! Gaussian conditioning computed independently (faer LU inverse, no Cholesky).
#![allow(dead_code)]

use faer::Mat;
use faer::linalg::solvers::DenseSolveCore;
use gmm_em::GaussianMixture;
use proptest::prelude::*;

/// A random symmetric positive definite D x D matrix `B Bᵀ + 0.1 I`.
pub fn spd(d: usize) -> impl Strategy<Value = Mat<f64>> {
    proptest::collection::vec(-2.0f64..2.0, d * d).prop_map(move |b| {
        let b = Mat::from_fn(d, d, |i, j| b[i * d + j]);
        let mut a = &b * b.transpose();
        for i in 0..d {
            a[(i, i)] += 0.1;
        }
        // exact symmetry
        Mat::from_fn(d, d, |i, j| if i <= j { a[(i, j)] } else { a[(j, i)] })
    })
}

/// A random K-component mixture in D dimensions, means in [-5, 5].
pub fn mixture(k: usize, d: usize) -> impl Strategy<Value = GaussianMixture> {
    (
        proptest::collection::vec(0.05f64..1.0, k),
        proptest::collection::vec(proptest::collection::vec(-5.0f64..5.0, d), k),
        proptest::collection::vec(spd(d), k),
    )
        .prop_map(|(w, means, covs)| {
            let s: f64 = w.iter().sum();
            let mut w: Vec<f64> = w.iter().map(|x| x / s).collect();
            let rest: f64 = w[1..].iter().sum();
            w[0] = 1.0 - rest;
            GaussianMixture::new(w, means, covs).expect("valid mixture")
        })
}

/// Exact conditional of component `c` at `x`: (mean, cov row-major, log of
/// π_c N(x | μ_c^I, Σ_c^I)), with Σ^I inverted by LU.
pub fn exact_component(
    gmm: &GaussianMixture,
    c: usize,
    inputs: &[usize],
    x: &[f64],
) -> (Vec<f64>, Vec<f64>, f64) {
    let d = gmm.dim();
    let outputs: Vec<usize> = (0..d).filter(|j| !inputs.contains(j)).collect();
    let (ni, no) = (inputs.len(), outputs.len());
    let s = gmm.covariance(c);
    let mu = gmm.mean(c);
    let si = Mat::from_fn(ni, ni, |a, b| s[(inputs[a], inputs[b])]);
    let soi = Mat::from_fn(no, ni, |a, b| s[(outputs[a], inputs[b])]);
    let so = Mat::from_fn(no, no, |a, b| s[(outputs[a], outputs[b])]);
    let inv = si.partial_piv_lu().inverse();
    let diff = Mat::from_fn(ni, 1, |a, _| x[a] - mu[inputs[a]]);
    let gain = &soi * &inv;
    let m = &gain * &diff;
    let cv = &so - &gain * soi.transpose();
    let q = (diff.transpose() * &inv * &diff)[(0, 0)];
    let det = si.determinant();
    let logp = gmm.weights()[c].ln()
        - 0.5 * q
        - 0.5 * det.ln()
        - 0.5 * ni as f64 * (2.0 * std::f64::consts::PI).ln();
    let mean = (0..no).map(|b| mu[outputs[b]] + m[(b, 0)]).collect();
    let cov = (0..no * no).map(|i| cv[(i / no, i % no)]).collect();
    (mean, cov, logp)
}

/// `|a - b| <= tol * scale` elementwise, with a message.
pub fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64, scale: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * scale.max(1.0),
            "{what}[{i}]: {x} vs {y} (tol {tol} x {scale})"
        );
    }
}
