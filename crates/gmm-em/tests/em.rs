//! EM against a naive reference, the stopping rule, determinism and the
//! defined behaviour on degenerate input.

#![allow(clippy::unwrap_used)]

use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, mat};
use gmm_em::{EmConfig, GaussianMixture, GmmError, Init, fit};

/// Textbook EM step (two-pass, per row, densities exponentiated after
/// subtracting the row maximum), written independently of the crate.
fn naive_step(m: &GaussianMixture, x: &Mat<f64>, reg: f64) -> (GaussianMixture, f64) {
    let (n, d, k) = (x.nrows(), x.ncols(), m.n_components());
    let mut resp = Mat::<f64>::zeros(n, k);
    let mut ll = 0.0;
    for r in 0..n {
        let mut lp = vec![0.0; k];
        for (c, lpc) in lp.iter_mut().enumerate() {
            let cov = m.covariance(c).to_owned();
            let inv = cov.llt(faer::Side::Lower).unwrap().inverse();
            let diff: Vec<f64> = (0..d).map(|i| x[(r, i)] - m.mean(c)[i]).collect();
            let mut q = 0.0;
            for i in 0..d {
                for j in 0..d {
                    q += diff[i] * inv[(i, j)] * diff[j];
                }
            }
            *lpc = m.weights()[c].ln()
                - 0.5 * cov.determinant().ln()
                - 0.5 * d as f64 * (2.0 * std::f64::consts::PI).ln()
                - 0.5 * q;
        }
        let mx = lp.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let s: f64 = lp.iter().map(|v| (v - mx).exp()).sum();
        ll += mx + s.ln();
        for c in 0..k {
            resp[(r, c)] = (lp[c] - mx).exp() / s;
        }
    }
    let mut weights = Vec::new();
    let mut means = Vec::new();
    let mut covs = Vec::new();
    for c in 0..k {
        let nk: f64 = (0..n).map(|r| resp[(r, c)]).sum::<f64>() + 10.0 * f64::EPSILON;
        let mu: Vec<f64> = (0..d)
            .map(|i| (0..n).map(|r| resp[(r, c)] * x[(r, i)]).sum::<f64>() / nk)
            .collect();
        let cov = Mat::from_fn(d, d, |i, j| {
            (0..n)
                .map(|r| resp[(r, c)] * (x[(r, i)] - mu[i]) * (x[(r, j)] - mu[j]))
                .sum::<f64>()
                / nk
                + if i == j { reg } else { 0.0 }
        });
        weights.push(nk);
        means.push(mu);
        covs.push(cov);
    }
    let tot: f64 = weights.iter().sum();
    let weights = weights.iter().map(|w| w / tot).collect();
    (
        GaussianMixture::new(weights, means, covs).unwrap(),
        ll / n as f64,
    )
}

fn blobs(n: usize, seed: u64) -> Mat<f64> {
    let truth = GaussianMixture::new(
        vec![0.5, 0.3, 0.2],
        vec![vec![0.0, 0.0], vec![4.0, 1.0], vec![-1.0, 5.0]],
        vec![
            mat![[1.0, 0.3], [0.3, 0.7]],
            mat![[0.5, -0.2], [-0.2, 1.5]],
            mat![[2.0, 0.0], [0.0, 0.3]],
        ],
    )
    .unwrap();
    truth.sample_seeded(n, seed)
}

fn start3() -> GaussianMixture {
    GaussianMixture::new(
        vec![1.0 / 3.0; 3],
        vec![vec![1.0, 1.0], vec![2.0, 0.0], vec![0.0, 3.0]],
        vec![
            Mat::identity(2, 2),
            Mat::identity(2, 2),
            Mat::identity(2, 2),
        ],
    )
    .unwrap()
}

fn cfg(init: Init, k: usize) -> EmConfig {
    EmConfig {
        components: k,
        max_iter: 7,
        tol: 0.0,
        reg: 1e-3,
        init,
        ..EmConfig::default()
    }
}

fn close(a: f64, b: f64, rtol: f64) -> bool {
    (a - b).abs() <= rtol * b.abs().max(1e-12)
}

#[test]
fn matches_naive_em_iteration_by_iteration() {
    let x = blobs(500, 1);
    let res = fit(x.as_ref(), &cfg(Init::Given(start3()), 3)).unwrap();
    let mut m = start3();
    let mut hist = Vec::new();
    for _ in 0..7 {
        let (next, ll) = naive_step(&m, &x, 1e-3);
        hist.push(ll);
        m = next;
    }
    assert_eq!(res.iterations, 7);
    assert!(!res.converged);
    for (a, b) in res.history.iter().zip(&hist) {
        assert!(close(*a, *b, 1e-11), "{a} vs {b}");
    }
    for c in 0..3 {
        assert!(close(res.model.weights()[c], m.weights()[c], 1e-10));
        for i in 0..2 {
            assert!(close(res.model.mean(c)[i], m.mean(c)[i], 1e-10));
            for j in 0..2 {
                let (a, b) = (res.model.covariance(c)[(i, j)], m.covariance(c)[(i, j)]);
                assert!(
                    (a - b).abs() < 1e-10 * m.covariance(c)[(i, i)],
                    "{a} vs {b}"
                );
            }
        }
    }
    let own = res.model.avg_log_likelihood(x.as_ref()).unwrap();
    assert_eq!(own, res.avg_log_likelihood);
}

#[test]
fn tolerance_rule_and_iteration_count() {
    let x = blobs(300, 2);
    let mut c = cfg(Init::Given(start3()), 3);
    c.max_iter = 1000;
    c.tol = 1e-4;
    let res = fit(x.as_ref(), &c).unwrap();
    assert!(res.converged);
    assert_eq!(res.history.len(), res.iterations);
    let h = &res.history;
    let n = h.len();
    assert!(n >= 2 && (h[n - 1] - h[n - 2]).abs() < 1e-4);
    for w in h[..n - 1].windows(2) {
        assert!((w[1] - w[0]).abs() >= 1e-4);
    }
    c.tol = 1e9;
    let res = fit(x.as_ref(), &c).unwrap();
    assert_eq!(res.iterations, 2);
    assert!(res.converged);
}

#[test]
fn same_seed_same_bits_for_any_thread_count() {
    let x = blobs(5000, 3);
    let mut c = cfg(Init::KMeans, 3);
    c.n_init = 3;
    c.seed = 42;
    let a = fit(x.as_ref(), &c).unwrap();
    let b = fit(x.as_ref(), &c).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let t = pool.install(|| fit(x.as_ref(), &c)).unwrap();
    for r in [&b, &t] {
        assert_eq!(
            a.avg_log_likelihood.to_bits(),
            r.avg_log_likelihood.to_bits()
        );
        assert_eq!(a.model.means(), r.model.means());
        assert_eq!(a.model.weights(), r.model.weights());
        assert_eq!(a.model.covariances(), r.model.covariances());
    }
}

#[test]
fn kmeans_and_time_init_find_the_blobs() {
    let x = blobs(3000, 4);
    for init in [Init::KMeans, Init::Time { column: 0 }] {
        let mut c = cfg(init, 3);
        c.max_iter = 300;
        c.tol = 1e-8;
        c.n_init = 4;
        let res = fit(x.as_ref(), &c).unwrap();
        let single = fit(x.as_ref(), &cfg(Init::KMeans, 1)).unwrap();
        assert!(res.avg_log_likelihood > single.avg_log_likelihood + 0.3);
    }
}

fn assert_finite(m: &GaussianMixture) {
    assert!(m.weights().iter().all(|v| v.is_finite()));
    assert!(m.means().iter().flatten().all(|v| v.is_finite()));
    for c in m.covariances() {
        for j in 0..c.ncols() {
            for i in 0..c.nrows() {
                assert!(c[(i, j)].is_finite());
            }
        }
    }
}

#[test]
fn identical_rows_give_reg_covariances() {
    let x = Mat::from_fn(50, 2, |_, j| j as f64 + 0.5);
    for init in [Init::KMeans, Init::Time { column: 0 }] {
        let res = fit(x.as_ref(), &cfg(init, 3)).unwrap();
        assert_finite(&res.model);
        assert!(res.avg_log_likelihood.is_finite());
        for c in 0..3 {
            assert_eq!(res.model.mean(c), &[0.5, 1.5]);
            assert!(close(res.model.covariance(c)[(0, 0)], 1e-3, 1e-9));
        }
    }
    // Without a regulariser the covariance is singular: a defined error.
    let mut c = cfg(Init::KMeans, 2);
    c.reg = 0.0;
    assert!(matches!(
        fit(x.as_ref(), &c),
        Err(GmmError::SingularCovariance { .. })
    ));
}

#[test]
fn more_components_than_distinct_rows() {
    let x = Mat::from_fn(40, 2, |i, j| ((i % 3) * (j + 1)) as f64);
    let res = fit(x.as_ref(), &cfg(Init::KMeans, 5)).unwrap();
    assert_finite(&res.model);
    assert!(res.avg_log_likelihood.is_finite());
    let w = res.model.weights();
    assert!(w.iter().all(|&v| v > 0.0));
}

#[test]
fn component_without_responsibility_stays_put() {
    let x = blobs(400, 5);
    let mut start = start3();
    let far = GaussianMixture::new(
        vec![0.25, 0.25, 0.25, 0.25],
        vec![
            start.mean(0).to_vec(),
            start.mean(1).to_vec(),
            start.mean(2).to_vec(),
            vec![1e6, -1e6],
        ],
        vec![
            Mat::identity(2, 2),
            Mat::identity(2, 2),
            Mat::identity(2, 2),
            Mat::<f64>::identity(2, 2) * 1e-4,
        ],
    )
    .unwrap();
    start = far;
    let res = fit(x.as_ref(), &cfg(Init::Given(start), 4)).unwrap();
    assert_finite(&res.model);
    assert_eq!(res.model.mean(3), &[1e6, -1e6]);
    assert!(res.model.weights()[3] < 1e-15);
    assert!(close(res.model.covariance(3)[(1, 1)], 1e-3, 1e-9));
    assert!(res.avg_log_likelihood.is_finite());
}

#[test]
fn constant_column() {
    let x = Mat::from_fn(300, 3, |i, j| {
        if j == 1 {
            7.0
        } else {
            ((i * (j + 3)) as f64).sin()
        }
    });
    let res = fit(x.as_ref(), &cfg(Init::KMeans, 2)).unwrap();
    assert_finite(&res.model);
    for c in 0..2 {
        assert!(close(res.model.covariance(c)[(1, 1)], 1e-3, 1e-6));
        assert!(close(res.model.mean(c)[1], 7.0, 1e-12));
    }
}

#[test]
fn bad_configuration_and_data_are_errors() {
    let x = blobs(20, 6);
    let ok = cfg(Init::KMeans, 2);
    assert!(fit(x.as_ref(), &ok).is_ok());
    let mut c = ok.clone();
    c.components = 0;
    assert!(matches!(fit(x.as_ref(), &c), Err(GmmError::NoComponents)));
    c.components = 21;
    assert!(fit(x.as_ref(), &c).is_err());
    assert!(fit(Mat::<f64>::zeros(0, 2).as_ref(), &ok).is_err());
    let mut bad = x.clone();
    bad[(3, 1)] = f64::NAN;
    assert!(matches!(
        fit(bad.as_ref(), &ok),
        Err(GmmError::NonFinite { .. })
    ));
    bad[(3, 1)] = f64::INFINITY;
    assert!(fit(bad.as_ref(), &ok).is_err());
    for f in [
        |c: &mut EmConfig| c.reg = -1.0,
        |c: &mut EmConfig| c.reg = f64::NAN,
        |c: &mut EmConfig| c.tol = -1e-3,
        |c: &mut EmConfig| c.max_iter = 0,
        |c: &mut EmConfig| c.n_init = 0,
        |c: &mut EmConfig| c.init = Init::Time { column: 2 },
    ] {
        let mut c = ok.clone();
        f(&mut c);
        assert!(matches!(
            fit(x.as_ref(), &c),
            Err(GmmError::InvalidConfig(_))
        ));
    }
    let mut c = ok.clone();
    c.init = Init::Given(start3());
    assert!(fit(x.as_ref(), &c).is_err(), "K of the init model differs");
    let one_d = GaussianMixture::new(
        vec![0.5, 0.5],
        vec![vec![0.0], vec![1.0]],
        vec![mat![[1.0]], mat![[1.0]]],
    )
    .unwrap();
    c.init = Init::Given(one_d);
    assert!(matches!(
        fit(x.as_ref(), &c),
        Err(GmmError::DimensionMismatch { .. })
    ));
}
