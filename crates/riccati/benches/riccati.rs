//! Riccati benchmarks (docs/riccati.md). The problems follow the recipe of
//! bench/peers/riccati_scipy.py, which times SciPy / NumPy on the same matrices.
#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use faer::Mat;
use riccati::double_integrator::{self, GainSettings, Horizon, Terminal, min_intervention_gains};
use riccati::{finite_discrete, solve_care, solve_dare};

/// Pseudo-random number in [-0.5, 0.5) from an index (recipe shared with the
/// Python peer: frac(|sin(12.9898 k + 4.1414)| * 43758.5453) - 0.5).
fn u(k: usize) -> f64 {
    let x = (k as f64 * 12.9898 + 4.1414).sin().abs() * 43758.5453;
    x - x.floor() - 0.5
}

/// Dense random system: A, B, C entries 2 u(k), Q = CᵀC/n + 0.1 I, R = I, m = n/2.
fn dense(n: usize) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let m = n / 2;
    let a = Mat::from_fn(n, n, |i, j| 2.0 * u(i * n + j));
    let b = Mat::from_fn(n, m, |i, j| 2.0 * u(10_000 + i * m + j));
    let c = Mat::from_fn(n, n, |i, j| 2.0 * u(20_000 + i * n + j));
    let mut q = c.transpose() * &c * (1.0 / n as f64);
    for i in 0..n {
        q[(i, i)] += 0.1;
    }
    (a, b, q, Mat::identity(m, m))
}

/// Kac–Murdock–Szegő covariance `rho^|i-j|`.
fn kms(d: usize, rho: f64) -> Mat<f64> {
    Mat::from_fn(d, d, |i, j| rho.powi((i as i32 - j as i32).abs()))
}

fn di_weight(d: usize, rho: f64) -> Mat<f64> {
    let inv = kms(d, rho).partial_piv_lu().inverse();
    Mat::from_fn(
        2 * d,
        2 * d,
        |i, j| if i < d && j < d { inv[(i, j)] } else { 0.0 },
    )
}

use faer::linalg::solvers::DenseSolveCore;

fn are(c: &mut Criterion) {
    let mut g = c.benchmark_group("are");
    g.sample_size(20)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500));
    for d in [4usize, 6] {
        let (a, b) = double_integrator::continuous(d);
        let q = di_weight(d, 0.5);
        let r = Mat::<f64>::identity(d, d) * 0.01;
        g.bench_function(format!("care_di_n{}", 2 * d), |bch| {
            bch.iter(|| solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap())
        });
        let (ad, bd) = double_integrator::discrete(d, 0.01).unwrap();
        g.bench_function(format!("dare_di_n{}", 2 * d), |bch| {
            bch.iter(|| solve_dare(ad.as_ref(), bd.as_ref(), q.as_ref(), r.as_ref()).unwrap())
        });
    }
    for n in [8usize, 12, 20] {
        let (a, b, q, r) = dense(n);
        g.bench_function(format!("care_dense_n{n}"), |bch| {
            bch.iter(|| solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap())
        });
        let rho = a
            .eigenvalues()
            .unwrap()
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max);
        let ad = &a * (1.0 / rho);
        g.bench_function(format!("dare_dense_n{n}"), |bch| {
            bch.iter(|| solve_dare(ad.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap())
        });
    }
    g.finish();
}

/// Q_t of the finite-horizon benchmark: blockdiag(KMS(rho_t)^-1, 0).
fn q_seq(d: usize, t_len: usize) -> Vec<Mat<f64>> {
    (0..t_len)
        .map(|t| di_weight(d, 0.3 + 0.4 * (t as f64 / 100.0).sin()))
        .collect()
}

/// The same recursion over nalgebra `DMatrix` (dynamic sizes, like faer).
fn nalgebra_dynamic(
    a: &Mat<f64>,
    b: &Mat<f64>,
    r: &Mat<f64>,
    qs: &[Mat<f64>],
) -> Vec<nalgebra::DMatrix<f64>> {
    use nalgebra::DMatrix;
    let to = |m: &Mat<f64>| DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)]);
    let (a, b, r) = (to(a), to(b), to(r));
    let qs: Vec<DMatrix<f64>> = qs.iter().map(to).collect();
    let n = a.nrows();
    let mut p = DMatrix::<f64>::zeros(n, n);
    let mut ks = Vec::with_capacity(qs.len());
    for q in qs.iter().rev() {
        let btp = b.transpose() * &p;
        let s = &r + &btp * &b;
        let k = s.cholesky().unwrap().solve(&(&btp * &a));
        p = q + a.transpose() * &p * (&a - &b * &k);
        p = (&p + p.transpose()) * 0.5;
        ks.push(k);
    }
    ks
}

/// The same recursion over nalgebra `SMatrix` (sizes fixed at compile time: n = 8, m = 4).
fn nalgebra_static(
    a: &Mat<f64>,
    b: &Mat<f64>,
    r: &Mat<f64>,
    qs: &[Mat<f64>],
) -> Vec<nalgebra::SMatrix<f64, 4, 8>> {
    use nalgebra::SMatrix;
    let a = SMatrix::<f64, 8, 8>::from_fn(|i, j| a[(i, j)]);
    let b = SMatrix::<f64, 8, 4>::from_fn(|i, j| b[(i, j)]);
    let r = SMatrix::<f64, 4, 4>::from_fn(|i, j| r[(i, j)]);
    let qs: Vec<SMatrix<f64, 8, 8>> = qs
        .iter()
        .map(|q| SMatrix::from_fn(|i, j| q[(i, j)]))
        .collect();
    let mut p = SMatrix::<f64, 8, 8>::zeros();
    let mut ks = Vec::with_capacity(qs.len());
    for q in qs.iter().rev() {
        let btp = b.transpose() * p;
        let s = r + btp * b;
        let k = s.cholesky().unwrap().solve(&(btp * a));
        p = q + a.transpose() * p * (a - b * k);
        p = (p + p.transpose()) * 0.5;
        ks.push(k);
    }
    ks
}

fn finite(c: &mut Criterion) {
    let mut g = c.benchmark_group("finite");
    g.sample_size(20)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(500));
    let d = 4;
    let (a, b) = double_integrator::discrete(d, 0.01).unwrap();
    let r = Mat::<f64>::identity(d, d) * 0.01;
    let qs = q_seq(d, 1000);
    g.bench_function("discrete_n8_T1000_faer", |bch| {
        bch.iter(|| {
            finite_discrete(a.as_ref(), b.as_ref(), r.as_ref(), black_box(&qs), None).unwrap()
        })
    });
    g.bench_function("discrete_n8_T1000_nalgebra_dmatrix", |bch| {
        bch.iter(|| nalgebra_dynamic(&a, &b, &r, black_box(&qs)))
    });
    g.bench_function("discrete_n8_T1000_nalgebra_smatrix", |bch| {
        bch.iter(|| nalgebra_static(&a, &b, &r, black_box(&qs)))
    });
    let sigmas: Vec<Mat<f64>> = (0..200)
        .map(|t| kms(d, 0.3 + 0.4 * (t as f64 / 30.0).sin()))
        .collect();
    for (name, horizon, terminal) in [
        (
            "gains_d4_T200_infinite_closed_form",
            Horizon::Infinite,
            Terminal::Zero,
        ),
        (
            "gains_d4_T200_finite_discrete",
            Horizon::FiniteDiscrete,
            Terminal::Zero,
        ),
        (
            "gains_d4_T200_finite_discrete_stationary",
            Horizon::FiniteDiscrete,
            Terminal::Stationary,
        ),
        (
            "gains_d4_T200_finite_continuous",
            Horizon::FiniteContinuous,
            Terminal::Zero,
        ),
    ] {
        let settings = GainSettings {
            dt: 0.005,
            r: 1e-2,
            horizon,
            terminal,
        };
        g.bench_function(name, |bch| {
            bch.iter(|| min_intervention_gains(black_box(&sigmas), &settings).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, are, finite);
criterion_main!(benches);
