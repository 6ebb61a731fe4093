//! CARE and DARE: residuals on random stabilisable systems, known solutions,
//! the fallback path and the errors.
#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;
use common::*;
use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Mat, mat};
use proptest::prelude::*;
use riccati::{RiccatiError, solve_care, solve_dare};

fn care_residual(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>, p: &Mat<f64>) -> f64 {
    let rinv = r.llt(faer::Side::Lower).unwrap().inverse();
    let g = b * &rinv * b.transpose();
    let res = a.transpose() * p + p * a - p * &g * p + q;
    let den = q.norm_l2() + 2.0 * (a.transpose() * p).norm_l2() + (p * &g * p).norm_l2();
    res.norm_l2() / den
}

fn dare_residual(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>, p: &Mat<f64>) -> f64 {
    let s = r + b.transpose() * p * b;
    let sinv = s.llt(faer::Side::Lower).unwrap().inverse();
    let bpa = b.transpose() * p * a;
    let corr = bpa.transpose() * &sinv * &bpa;
    let atpa = a.transpose() * p * a;
    let res = q + &atpa - &corr - p;
    res.norm_l2() / (q.norm_l2() + atpa.norm_l2() + corr.norm_l2() + p.norm_l2())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn care_random_stabilisable(seed in 0u64..1_000_000, n in 1usize..=12, frac in 0.25f64..0.75, logr in -6.0f64..2.0) {
        // At least n/4 inputs: single-input systems of order 10 are so badly
        // conditioned that no double-precision solver (SciPy included) reaches 1e-9.
        let m = ((n as f64 * frac).ceil() as usize).max(1);
        let mut g = rng(seed);
        let a = randn(&mut g, n, n);
        let b = randn(&mut g, n, m);
        let c = randn(&mut g, n, n);
        let q = c.transpose() * &c;
        let r = spd(&mut g, m, 1.0) * 10f64.powf(logr);
        let sol = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        // With R below ~1e-4 the CARE is ill-conditioned (G = B R^-1 B^T grows
        // as 1/r): its residual floor in double precision grows with 1/r, SciPy's
        // answer included (seed 207438, n 6, r 1e-6: ours 2.1e-9, SciPy 1.0e-9;
        // seed 291632, n 10, r 1.8e-6: ours 5.9e-9, SciPy 6.3e-9, P agreeing to
        // 2e-8). So the bound is 1e-9 down to r = 1e-4 and scales as 1/r below.
        let tol = 1e-9 * (1e-4 / 10f64.powf(logr)).max(1.0);
        prop_assert!(sol.residual < tol, "reported residual {}", sol.residual);
        prop_assert!(care_residual(&a, &b, &q, &r, &sol.p) < tol);
        let ac = &a - &b * &sol.k;
        prop_assert!(max_real_eig(&ac) < 0.0);
        let k_check = r.llt(faer::Side::Lower).unwrap().solve(b.transpose() * &sol.p);
        prop_assert!(rel_diff(&k_check, &sol.k) < 1e-9);
    }

    #[test]
    fn dare_random_stabilisable(seed in 0u64..1_000_000, n in 1usize..=12, frac in 0.25f64..0.75, logr in -6.0f64..2.0, rho in 0.3f64..1.6) {
        let m = ((n as f64 * frac).ceil() as usize).max(1);
        let mut g = rng(seed);
        let a0 = randn(&mut g, n, n);
        let a = &a0 * (rho / spectral_radius(&a0).max(1e-3));
        let b = randn(&mut g, n, m);
        let c = randn(&mut g, n, n);
        let q = c.transpose() * &c;
        let r = spd(&mut g, m, 1.0) * 10f64.powf(logr);
        let sol = solve_dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        prop_assert!(sol.residual < 1e-9, "reported residual {}", sol.residual);
        prop_assert!(dare_residual(&a, &b, &q, &r, &sol.p) < 1e-9);
        let ac = &a - &b * &sol.k;
        prop_assert!(spectral_radius(&ac) < 1.0);
    }
}

#[test]
fn care_scalar_known() {
    // 2ap − p²b²/r + q = 0 → p = r(a + sqrt(a² + q b²/r))/b²
    for &(a, b, q, r) in &[
        (1.0f64, 1.0f64, 1.0f64, 1.0f64),
        (-2.0, 0.5, 3.0, 1e-6),
        (0.3, 2.0, 1e-3, 1e2),
    ] {
        let p = r * (a + (a * a + q * b * b / r).sqrt()) / (b * b);
        let s = solve_care(
            mat![[a]].as_ref(),
            mat![[b]].as_ref(),
            mat![[q]].as_ref(),
            mat![[r]].as_ref(),
        )
        .unwrap();
        assert!(
            (s.p[(0, 0)] - p).abs() <= 1e-12 * p,
            "{} vs {p}",
            s.p[(0, 0)]
        );
    }
}

#[test]
fn unstable_mode_with_zero_weight_uses_the_fallback() {
    // CARE: A = 1, Q = 0: the stabilising solution is P = 2 (closed loop −1), not 0.
    let s = solve_care(
        mat![[1.0]].as_ref(),
        mat![[1.0]].as_ref(),
        mat![[0.0]].as_ref(),
        mat![[1.0]].as_ref(),
    )
    .unwrap();
    assert!((s.p[(0, 0)] - 2.0).abs() < 1e-12);
    // DARE: A = 2, Q = 0: x = 4x/(1+x) → x = 3.
    let s = solve_dare(
        mat![[2.0]].as_ref(),
        mat![[1.0]].as_ref(),
        mat![[0.0]].as_ref(),
        mat![[1.0]].as_ref(),
    )
    .unwrap();
    assert!((s.p[(0, 0)] - 3.0).abs() < 1e-12);
    // Stable A, Q = 0: P = 0.
    let s = solve_care(
        mat![[-1.0]].as_ref(),
        mat![[1.0]].as_ref(),
        mat![[0.0]].as_ref(),
        mat![[1.0]].as_ref(),
    )
    .unwrap();
    assert!(s.p[(0, 0)].abs() < 1e-14);
}

#[test]
fn errors_say_which() {
    let i3 = Mat::<f64>::identity(3, 3);
    let a = mat![[0.5, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -2.0]];
    let b = mat![[0.0], [1.0], [1.0]];
    let r = mat![[1.0]];
    assert!(matches!(
        solve_care(a.as_ref(), b.as_ref(), i3.as_ref(), r.as_ref()),
        Err(RiccatiError::NotStabilisable { .. })
    ));
    let ad = &a * 2.4; // eigenvalue 1.2: unstable in discrete time too
    assert!(matches!(
        solve_dare(ad.as_ref(), b.as_ref(), i3.as_ref(), r.as_ref()),
        Err(RiccatiError::NotStabilisable { .. })
    ));
    // Undamped oscillator with no weight on it: unobservable on the imaginary axis.
    let osc = mat![[0.0, 1.0], [-1.0, 0.0]];
    let b2 = mat![[0.0], [1.0]];
    let z2 = Mat::<f64>::zeros(2, 2);
    assert!(matches!(
        solve_care(osc.as_ref(), b2.as_ref(), z2.as_ref(), r.as_ref()),
        Err(RiccatiError::NotDetectable { .. })
    ));
    // Rotation on the unit circle, no weight.
    let rot = mat![[0.0, 1.0], [-1.0, 0.0]];
    assert!(matches!(
        solve_dare(rot.as_ref(), b2.as_ref(), z2.as_ref(), r.as_ref()),
        Err(RiccatiError::NotDetectable { .. })
    ));
    let i2 = Mat::<f64>::identity(2, 2);
    assert!(matches!(
        solve_care(
            osc.as_ref(),
            b2.as_ref(),
            i2.as_ref(),
            mat![[-1.0]].as_ref()
        ),
        Err(RiccatiError::NotPositiveDefinite { .. })
    ));
    assert!(matches!(
        solve_care(osc.as_ref(), b2.as_ref(), i2.as_ref(), mat![[0.0]].as_ref()),
        Err(RiccatiError::NotPositiveDefinite { .. })
    ));
    let nonsym = mat![[1.0, 0.5], [0.0, 1.0]];
    assert!(matches!(
        solve_care(osc.as_ref(), b2.as_ref(), nonsym.as_ref(), r.as_ref()),
        Err(RiccatiError::NotSymmetric { .. })
    ));
    let indef = mat![[1.0, 0.0], [0.0, -1.0]];
    assert!(matches!(
        solve_dare(osc.as_ref(), b2.as_ref(), indef.as_ref(), r.as_ref()),
        Err(RiccatiError::NotPositiveSemiDefinite { .. })
    ));
    assert!(matches!(
        solve_dare(a.as_ref(), b2.as_ref(), i3.as_ref(), r.as_ref()),
        Err(RiccatiError::Shape { .. })
    ));
    assert!(matches!(
        solve_care(osc.as_ref(), b2.as_ref(), i3.as_ref(), r.as_ref()),
        Err(RiccatiError::Shape { .. })
    ));
    let nan = mat![[0.0, f64::NAN], [0.0, 0.0]];
    assert!(matches!(
        solve_care(nan.as_ref(), b2.as_ref(), i2.as_ref(), r.as_ref()),
        Err(RiccatiError::NonFinite { .. })
    ));
    let empty = Mat::<f64>::zeros(0, 0);
    assert!(matches!(
        solve_care(empty.as_ref(), b2.as_ref(), i2.as_ref(), r.as_ref()),
        Err(RiccatiError::Empty { .. })
    ));
}
