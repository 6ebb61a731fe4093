//! Finite horizon: the recursion as written in docs/cli.md, the ODE against
//! a closed form and an independent fine-step integrator, and convergence of
//! long horizons to the algebraic solutions.
#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;
use common::*;
use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Mat, mat};
use proptest::prelude::*;
use riccati::double_integrator::{self, GainSettings, Horizon, Terminal, min_intervention_gains};
use riccati::{RiccatiError, finite_continuous, finite_discrete, solve_care, solve_dare};

/// The recursion of docs/cli.md with plain faer operators.
fn naive_recursion(
    a: &Mat<f64>,
    b: &Mat<f64>,
    r: &Mat<f64>,
    qs: &[Mat<f64>],
) -> (Vec<Mat<f64>>, Vec<Mat<f64>>) {
    let n = a.nrows();
    let mut p = Mat::<f64>::zeros(n, n);
    let mut ps = vec![p.clone()];
    let mut ks = Vec::new();
    for q in qs.iter().rev() {
        let s = r + b.transpose() * &p * b;
        let k = s.partial_piv_lu().solve(b.transpose() * &p * a);
        p = q + a.transpose() * &p * (a - b * &k);
        ps.push(p.clone());
        ks.push(k);
    }
    ps.reverse();
    ks.reverse();
    (ps, ks)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn discrete_matches_the_contract_recursion(seed in 0u64..100_000, n in 1usize..=8, m in 1usize..=3, t in 1usize..=40) {
        let mut g = rng(seed);
        let a = randn(&mut g, n, n) * 0.5;
        let b = randn(&mut g, n, m);
        let r = spd(&mut g, m, 2.0);
        let qs: Vec<Mat<f64>> = (0..t).map(|_| spd(&mut g, n, 1.0)).collect();
        let sol = finite_discrete(a.as_ref(), b.as_ref(), r.as_ref(), &qs, None).unwrap();
        let (ps, ks) = naive_recursion(&a, &b, &r, &qs);
        prop_assert_eq!(sol.p_seq().len(), t + 1);
        prop_assert_eq!(sol.k_seq().len(), t);
        prop_assert_eq!((sol.p_len(), sol.k_len(), sol.state_dim(), sol.input_dim()), (t + 1, t, n, m));
        prop_assert!(sol.p(t + 1).is_none() && sol.k(t).is_none());
        for (x, y) in sol.p_seq().zip(&ps) {
            prop_assert!(rel_diff(&x.to_owned(), y) < 1e-10);
        }
        for (x, y) in sol.k_seq().zip(&ks) {
            prop_assert!(rel_diff(&x.to_owned(), y) < 1e-10);
        }
    }

    #[test]
    fn long_horizons_converge_to_the_algebraic_gains(seed in 0u64..100_000, d in 1usize..=4, logr in -4.0f64..1.0) {
        let mut g = rng(seed);
        let sigma = spd(&mut g, d, 1.0);
        let q = blockdiag_inv(&sigma);
        let r = Mat::<f64>::identity(d, d) * 10f64.powf(logr);
        let dt = 0.02;
        let (ad, bd) = double_integrator::discrete(d, dt).unwrap();
        let dare = solve_dare(ad.as_ref(), bd.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        let qs = vec![q.clone(); 4000];
        let fin = finite_discrete(ad.as_ref(), bd.as_ref(), r.as_ref(), &qs, None).unwrap();
        prop_assert!(rel_diff(&fin.k(0).unwrap().to_owned(), &dare.k) < 1e-8);
        let (ac, bc) = double_integrator::continuous(d);
        let care = solve_care(ac.as_ref(), bc.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        let qs = vec![q.clone(); 2001];
        let fin = finite_continuous(ac.as_ref(), bc.as_ref(), r.as_ref(), &qs, 0.05, None).unwrap();
        prop_assert!(rel_diff(&fin.k(0).unwrap().to_owned(), &care.k) < 1e-7);
    }
}

#[test]
fn continuous_matches_the_tanh_closed_form() {
    // a = 0, b = 1: dp/dτ = q − p²/r → p(τ) = sqrt(q r) tanh(τ sqrt(q / r)).
    for &(q, r) in &[(1.0f64, 1.0f64), (4.0, 1e-4), (1e-2, 1e2)] {
        let qs = vec![mat![[q]]; 51];
        let dt = 0.04;
        let sol = finite_continuous(
            mat![[0.0]].as_ref(),
            mat![[1.0]].as_ref(),
            mat![[r]].as_ref(),
            &qs,
            dt,
            None,
        )
        .unwrap();
        for (i, p) in sol.p_seq().enumerate() {
            let tau = (50 - i) as f64 * dt;
            let exact = (q * r).sqrt() * (tau * (q / r).sqrt()).tanh();
            assert!(
                (p[(0, 0)] - exact).abs() <= 1e-9 * exact.max(1e-300) + 1e-300,
                "{i}: {} vs {exact}",
                p[(0, 0)]
            );
            assert!((sol.k(i).unwrap()[(0, 0)] - exact / r).abs() <= 1e-9 * (exact / r) + 1e-300);
        }
    }
}

/// Classic RK4 with many fixed substeps (independent reference).
fn rk4_reference(
    a: &Mat<f64>,
    b: &Mat<f64>,
    r: &Mat<f64>,
    qs: &[Mat<f64>],
    dt: f64,
    sub: usize,
) -> Vec<Mat<f64>> {
    let n = a.nrows();
    let g = b * r.partial_piv_lu().inverse() * b.transpose();
    let f = |p: &Mat<f64>, q: &Mat<f64>| a.transpose() * p + p * a - p * &g * p + q;
    let mut p = Mat::<f64>::zeros(n, n);
    let mut out = vec![p.clone()];
    for i in (0..qs.len() - 1).rev() {
        let (q0, q1) = (&qs[i + 1], &qs[i]);
        let h = dt / sub as f64;
        for s in 0..sub {
            let w = |x: f64| q0 + (q1 - q0) * (x / dt);
            let t0 = s as f64 * h;
            let k1 = f(&p, &w(t0));
            let k2 = f(&(&p + &k1 * (h / 2.0)), &w(t0 + h / 2.0));
            let k3 = f(&(&p + &k2 * (h / 2.0)), &w(t0 + h / 2.0));
            let k4 = f(&(&p + &k3 * h), &w(t0 + h));
            p = &p + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        out.push(p.clone());
    }
    out.reverse();
    out
}

#[test]
fn continuous_with_linear_q_matches_a_fine_rk4() {
    let mut g = rng(7);
    let (a, b) = double_integrator::continuous(2);
    let r = mat![[1e-3, 0.0], [0.0, 2e-3]];
    let qs: Vec<Mat<f64>> = (0..30)
        .map(|_| blockdiag_inv(&spd(&mut g, 2, 1.5)))
        .collect();
    let dt = 0.02;
    let sol = finite_continuous(a.as_ref(), b.as_ref(), r.as_ref(), &qs, dt, None).unwrap();
    let reference = rk4_reference(&a, &b, &r, &qs, dt, 400);
    for (x, y) in sol.p_seq().zip(&reference) {
        let x = x.to_owned();
        assert!(
            (&x - y).norm_max() <= 1e-8 * y.norm_max().max(1e-300),
            "{}",
            rel_diff(&x, y)
        );
    }
}

#[test]
fn terminal_cost_is_used() {
    let term = mat![[2.0]];
    let qs = vec![mat![[0.0]]; 3];
    let sol = finite_discrete(
        mat![[1.0]].as_ref(),
        mat![[0.0]].as_ref(),
        mat![[1.0]].as_ref(),
        &qs,
        Some(term.as_ref()),
    )
    .unwrap();
    // B = 0: P_t = A² P_{t+1} = 2 everywhere, K = 0.
    assert!(sol.p_seq().all(|p| (p[(0, 0)] - 2.0).abs() < 1e-15));
    let sol = finite_continuous(
        mat![[0.0]].as_ref(),
        mat![[0.0]].as_ref(),
        mat![[1.0]].as_ref(),
        &qs,
        0.1,
        Some(term.as_ref()),
    )
    .unwrap();
    assert_eq!(sol.p_seq().len(), 3);
    assert!(sol.p_seq().all(|p| (p[(0, 0)] - 2.0).abs() < 1e-13));
}

#[test]
fn finite_errors() {
    let (a, b) = double_integrator::continuous(1);
    let r = mat![[1.0]];
    let q = mat![[1.0, 0.0], [0.0, 0.0]];
    assert!(matches!(
        finite_discrete(a.as_ref(), b.as_ref(), r.as_ref(), &[], None),
        Err(RiccatiError::Empty { .. })
    ));
    assert!(matches!(
        finite_continuous(
            a.as_ref(),
            b.as_ref(),
            r.as_ref(),
            std::slice::from_ref(&q),
            0.0,
            None
        ),
        Err(RiccatiError::InvalidParameter { .. })
    ));
    assert!(matches!(
        finite_continuous(
            a.as_ref(),
            b.as_ref(),
            r.as_ref(),
            std::slice::from_ref(&q),
            f64::NAN,
            None
        ),
        Err(RiccatiError::InvalidParameter { .. })
    ));
    let bad = mat![[1.0, 0.0], [0.0, -1.0]];
    let e =
        finite_discrete(a.as_ref(), b.as_ref(), r.as_ref(), &[q.clone(), bad], None).unwrap_err();
    assert_eq!(e.to_string(), "Q_seq[1] is not positive semi-definite");
    let e = finite_discrete(
        a.as_ref(),
        b.as_ref(),
        r.as_ref(),
        &[q.clone(), mat![[1.0]]],
        None,
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("Q_seq[1] is 1x1"));
    let e = finite_discrete(
        a.as_ref(),
        b.as_ref(),
        r.as_ref(),
        std::slice::from_ref(&q),
        Some(mat![[1.0]].as_ref()),
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("terminal is 1x1"));
}

#[test]
fn min_intervention_matches_the_general_solvers() {
    let mut g = rng(11);
    for d in 1..=4 {
        for &r in &[1e-6, 1e-3, 1.0, 1e2] {
            let sigmas: Vec<Mat<f64>> = (0..25).map(|_| spd(&mut g, d, 2.0)).collect();
            let dt = 0.01;
            // Infinite: closed form vs CARE.
            let inf = min_intervention_gains(&sigmas, &zero(dt, r, Horizon::Infinite)).unwrap();
            let (ac, bc) = double_integrator::continuous(d);
            let rm = Mat::<f64>::identity(d, d) * r;
            for (t, s) in sigmas.iter().enumerate() {
                let q = blockdiag_inv(s);
                let care = solve_care(ac.as_ref(), bc.as_ref(), q.as_ref(), rm.as_ref()).unwrap();
                let k = Mat::from_fn(d, 2 * d, |i, j| {
                    if j < d {
                        inf.kp[t][(i, j)]
                    } else {
                        inf.kv[t][(i, j - d)]
                    }
                });
                assert!(
                    rel_diff(&k, &care.k) < 1e-8,
                    "d {d} r {r} t {t}: {}",
                    rel_diff(&k, &care.k)
                );
            }
            let qs: Vec<Mat<f64>> = sigmas.iter().map(blockdiag_inv).collect();
            // Finite discrete.
            let fd =
                min_intervention_gains(&sigmas, &zero(dt, r, Horizon::FiniteDiscrete)).unwrap();
            let (ad, bd) = double_integrator::discrete(d, dt).unwrap();
            let sol = finite_discrete(ad.as_ref(), bd.as_ref(), rm.as_ref(), &qs, None).unwrap();
            for t in 0..sigmas.len() {
                let k = Mat::from_fn(d, 2 * d, |i, j| {
                    if j < d {
                        fd.kp[t][(i, j)]
                    } else {
                        fd.kv[t][(i, j - d)]
                    }
                });
                assert!(rel_diff(&k, &sol.k(t).unwrap().to_owned()) < 1e-12);
            }
            // Finite continuous.
            let fc =
                min_intervention_gains(&sigmas, &zero(dt, r, Horizon::FiniteContinuous)).unwrap();
            let sol =
                finite_continuous(ac.as_ref(), bc.as_ref(), rm.as_ref(), &qs, dt, None).unwrap();
            for t in 0..sigmas.len() - 1 {
                let k = Mat::from_fn(d, 2 * d, |i, j| {
                    if j < d {
                        fc.kp[t][(i, j)]
                    } else {
                        fc.kv[t][(i, j - d)]
                    }
                });
                assert!(rel_diff(&k, &sol.k(t).unwrap().to_owned()) < 1e-9);
            }
            assert!(fc.kp[sigmas.len() - 1].norm_max() == 0.0);
        }
    }
}

#[test]
fn discrete_double_integrator_is_exact() {
    let (a, b) = double_integrator::discrete(2, 0.1).unwrap();
    // x(dt) for constant u from x = 0, v = 0: x = u dt²/2, v = u dt.
    assert!((b[(0, 0)] - 0.005).abs() < 1e-15 && (b[(2, 0)] - 0.1).abs() < 1e-15);
    assert!((a[(0, 2)] - 0.1).abs() < 1e-15 && a[(2, 0)] == 0.0 && a[(3, 3)] == 1.0);
    assert!(double_integrator::discrete(2, -1.0).is_err());
    let (a0, b0) = double_integrator::continuous(0);
    assert_eq!((a0.nrows(), b0.ncols()), (0, 0));
}

#[test]
fn min_intervention_errors_name_t() {
    let good = mat![[1.0, 0.0], [0.0, 1.0]];
    let bad = mat![[1.0, 2.0], [2.0, 1.0]];
    for h in [
        Horizon::Infinite,
        Horizon::FiniteDiscrete,
        Horizon::FiniteContinuous,
    ] {
        let e = min_intervention_gains(
            &[good.clone(), bad.clone(), good.clone()],
            &zero(0.1, 1.0, h),
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "sigmas[1] is not positive definite");
        assert!(min_intervention_gains(&[], &zero(0.1, 1.0, h)).is_err());
        assert!(min_intervention_gains(std::slice::from_ref(&good), &zero(0.1, 0.0, h)).is_err());
        assert!(min_intervention_gains(std::slice::from_ref(&good), &zero(-0.1, 1.0, h)).is_err());
        let e =
            min_intervention_gains(&[good.clone(), mat![[1.0]]], &zero(0.1, 1.0, h)).unwrap_err();
        assert!(e.to_string().starts_with("sigmas[1] is 1x1"));
    }
}

/// Settings with a zero terminal cost.
fn zero(dt: f64, r: f64, horizon: Horizon) -> GainSettings {
    GainSettings {
        dt,
        r,
        horizon,
        terminal: Terminal::Zero,
    }
}

/// `[Kp, Kv]` of step t as one d x 2d gain.
fn gain_at(g: &double_integrator::Gains, t: usize) -> Mat<f64> {
    let d = g.kp[t].nrows();
    Mat::from_fn(d, 2 * d, |i, j| {
        if j < d {
            g.kp[t][(i, j)]
        } else {
            g.kv[t][(i, j - d)]
        }
    })
}

#[test]
fn zero_terminal_cost_releases_the_last_gain() {
    let mut g = rng(21);
    for d in 1..=4 {
        let sigmas: Vec<Mat<f64>> = (0..12).map(|_| spd(&mut g, d, 2.0)).collect();
        for h in [Horizon::FiniteDiscrete, Horizon::FiniteContinuous] {
            let z = min_intervention_gains(&sigmas, &zero(0.02, 1e-2, h)).unwrap();
            assert_eq!(gain_at(&z, 11).norm_max(), 0.0, "{h}");
            assert!(gain_at(&z, 10).norm_max() > 0.0, "{h}");
        }
    }
}

#[test]
fn stationary_terminal_gives_the_infinite_horizon_gains_at_the_end() {
    let mut g = rng(22);
    for d in 1..=4 {
        for &r in &[1e-4, 1e-2, 1.0] {
            let sigmas: Vec<Mat<f64>> = (0..30).map(|_| spd(&mut g, d, 2.0)).collect();
            let last = sigmas.len() - 1;
            let dt = 0.02;
            let stat = |horizon| GainSettings {
                terminal: Terminal::Stationary,
                ..zero(dt, r, horizon)
            };
            // Continuous ODE: the CARE's gain, i.e. the closed form of eq. (7).
            let inf = min_intervention_gains(&sigmas, &zero(dt, r, Horizon::Infinite)).unwrap();
            let fc = min_intervention_gains(&sigmas, &stat(Horizon::FiniteContinuous)).unwrap();
            let e = rel_diff(&gain_at(&fc, last), &gain_at(&inf, last));
            assert!(e < 1e-9, "continuous d {d} r {r}: {e}");
            // Discrete recursion: the gain of the DARE of the discretised system
            // for the last Q (checked against a separate DARE solve) ...
            let fd = min_intervention_gains(&sigmas, &stat(Horizon::FiniteDiscrete)).unwrap();
            let (a, b) = double_integrator::discrete(d, dt).unwrap();
            let rm = Mat::<f64>::identity(d, d) * r;
            let q = blockdiag_inv(&sigmas[last]);
            let dare = solve_dare(a.as_ref(), b.as_ref(), q.as_ref(), rm.as_ref()).unwrap();
            let e = rel_diff(&gain_at(&fd, last), &dare.k);
            assert!(e < 1e-9, "discrete d {d} r {r}: {e}");
            // ... which is also where a long zero-terminal recursion with that Q
            // converges far from its end (no DARE solver involved).
            let long = vec![sigmas[last].clone(); 4000];
            let z = min_intervention_gains(&long, &zero(dt, r, Horizon::FiniteDiscrete)).unwrap();
            let e = rel_diff(&gain_at(&fd, last), &gain_at(&z, 0));
            assert!(e < 1e-6, "discrete vs long recursion d {d} r {r}: {e}");
        }
    }
}

#[test]
fn stationary_terminal_with_constant_weight_gives_constant_gains() {
    let mut g = rng(23);
    for d in 1..=4 {
        let sigma = spd(&mut g, d, 2.0);
        let sigmas = vec![sigma; 400];
        for h in [Horizon::FiniteDiscrete, Horizon::FiniteContinuous] {
            let s = GainSettings {
                terminal: Terminal::Stationary,
                ..zero(0.01, 1e-2, h)
            };
            let gains = min_intervention_gains(&sigmas, &s).unwrap();
            let end = gain_at(&gains, 399);
            for t in [0, 100, 250, 398] {
                let e = rel_diff(&gain_at(&gains, t), &end);
                assert!(e < 1e-9, "{h} d {d} t {t}: {e}");
            }
        }
    }
}

#[test]
fn infinite_horizon_ignores_the_terminal_cost() {
    let mut g = rng(24);
    let sigmas: Vec<Mat<f64>> = (0..5).map(|_| spd(&mut g, 3, 2.0)).collect();
    let z = min_intervention_gains(&sigmas, &zero(0.1, 1e-2, Horizon::Infinite)).unwrap();
    let s = min_intervention_gains(
        &sigmas,
        &GainSettings {
            terminal: Terminal::Stationary,
            ..zero(0.1, 1e-2, Horizon::Infinite)
        },
    )
    .unwrap();
    for t in 0..5 {
        assert_eq!(gain_at(&z, t), gain_at(&s, t));
    }
}

#[test]
fn horizon_and_terminal_names_round_trip() {
    for h in Horizon::ALL {
        assert_eq!(h.to_string().parse::<Horizon>().unwrap(), h);
    }
    assert_eq!(
        "finite-discrete".parse::<Horizon>().unwrap(),
        Horizon::FiniteDiscrete
    );
    assert_eq!(Horizon::FiniteDiscrete.to_string(), "finite");
    for t in Terminal::ALL {
        assert_eq!(t.to_string().parse::<Terminal>().unwrap(), t);
    }
    let e = "sometimes".parse::<Terminal>().unwrap_err().to_string();
    assert_eq!(
        e,
        "unknown terminal cost 'sometimes' (expected stationary or zero)"
    );
    assert!("Finite".parse::<Horizon>().is_err());
    assert_eq!(Terminal::default(), Terminal::Stationary);
}
