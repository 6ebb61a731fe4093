//! Property tests: exact reproduction, derivatives, P-spline limits, GCV,
//! grid vs scattered agreement, serialisation, refusals.

use faer::Mat;
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use surface_fit::{
    Basis, FittedSurface, Lambda, PSplineSmoother, PolynomialSmoother, Smoother, Surface,
    SurfaceError,
};

fn scattered(n: usize, seed: u64, t0: f64, t1: f64, s0: f64, s1: f64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let t = (0..n).map(|_| rng.random_range(t0..t1)).collect();
    let s = (0..n).map(|_| rng.random_range(s0..s1)).collect();
    (t, s)
}

/// A monomial polynomial with the given exponents and coefficients.
fn poly(terms: &[((usize, usize), f64)], t: f64, s: f64) -> f64 {
    terms
        .iter()
        .map(|&((i, j), c)| c * t.powi(i as i32) * s.powi(j as i32))
        .sum()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn polynomial_of_the_fitted_degree_is_reproduced(
        degree in 1usize..=7,
        tensor in any::<bool>(),
        seed in 0u64..1000,
        t0 in -2.0f64..1.0,
        s0 in -2.0f64..1.0,
        width_t in 0.5f64..3.0,
        width_s in 0.5f64..3.0,
    ) {
        let basis = if tensor { Basis::Tensor } else { Basis::Total };
        let mut rng = StdRng::seed_from_u64(seed);
        let terms: Vec<_> = basis.exponents(degree).into_iter()
            .map(|e| (e, rng.random_range(-1.0..1.0))).collect();
        let n = 3 * basis.terms(degree) + 10;
        let (t, s) = scattered(n, seed + 1, t0, t0 + width_t, s0, s0 + width_s);
        let y = Mat::from_fn(n, 2, |r, c| (c as f64 + 1.0) * poly(&terms, t[r], s[r]));
        let fit = PolynomialSmoother::new(degree, basis).fit(&t, &s, y.as_ref()).unwrap();
        let scale = (0..n).map(|r| y[(r, 1)].abs()).fold(1.0, f64::max);
        prop_assert!(fit.rmse().iter().all(|&e| e <= 1e-9 * scale), "{:?}", fit.rmse());
        let mut v = [0.0; 2];
        for _ in 0..10 {
            let (pt, ps) = (rng.random_range(t0..t0 + width_t), rng.random_range(s0..s0 + width_s));
            fit.eval(pt, ps, &mut v).unwrap();
            let want = poly(&terms, pt, ps);
            prop_assert!((v[0] - want).abs() <= 1e-8 * scale, "{} vs {}", v[0], want);
            prop_assert!((v[1] - 2.0 * want).abs() <= 2e-8 * scale);
        }
    }

    #[test]
    fn derivatives_match_finite_differences(seed in 0u64..1000, spline in any::<bool>()) {
        let (t, s) = scattered(600, seed, 0.0, 2.0, -1.0, 3.0);
        let y = Mat::from_fn(600, 1, |r, _| (1.3 * t[r]).sin() * (0.7 * s[r]).cos() + 0.1 * t[r] * s[r]);
        let fit: Box<dyn Surface> = if spline {
            PSplineSmoother { lambda: Lambda::Fixed { t: 1e-3, s: 1e-3 }, ..PSplineSmoother::new(8, 6) }
                .fit(&t, &s, y.as_ref()).unwrap()
        } else {
            PolynomialSmoother::new(6, Basis::Total).fit(&t, &s, y.as_ref()).unwrap()
        };
        let mut rng = StdRng::seed_from_u64(seed + 7);
        let h = 1e-6;
        for _ in 0..10 {
            let (pt, ps) = (rng.random_range(0.1..1.9), rng.random_range(-0.8..2.8));
            let (mut v, mut dt, mut ds) = ([0.0], [0.0], [0.0]);
            fit.eval_with_derivatives(pt, ps, &mut v, &mut dt, &mut ds).unwrap();
            let (mut a, mut b) = ([0.0], [0.0]);
            fit.eval(pt + h, ps, &mut a).unwrap();
            fit.eval(pt - h, ps, &mut b).unwrap();
            let fd_t = (a[0] - b[0]) / (2.0 * h);
            fit.eval(pt, ps + h, &mut a).unwrap();
            fit.eval(pt, ps - h, &mut b).unwrap();
            let fd_s = (a[0] - b[0]) / (2.0 * h);
            prop_assert!((fd_t - dt[0]).abs() < 1e-5, "d/dt {} vs {}", dt[0], fd_t);
            prop_assert!((fd_s - ds[0]).abs() < 1e-5, "d/ds {} vs {}", ds[0], fd_s);
            let mut w = [0.0];
            fit.eval(pt, ps, &mut w).unwrap();
            prop_assert!((w[0] - v[0]).abs() < 1e-14);
        }
    }

    #[test]
    fn pspline_with_vanishing_penalty_reproduces_a_bicubic(seed in 0u64..1000, grid in any::<bool>()) {
        let mut rng = StdRng::seed_from_u64(seed);
        let c: Vec<f64> = (0..16).map(|_| rng.random_range(-1.0..1.0)).collect();
        let f = |t: f64, s: f64| -> f64 {
            (0..4).flat_map(|i| (0..4).map(move |j| (i, j)))
                .map(|(i, j)| c[i * 4 + j] * t.powi(i as i32) * s.powi(j as i32)).sum()
        };
        let sm = PSplineSmoother { lambda: Lambda::Fixed { t: 1e-9, s: 1e-9 }, ..PSplineSmoother::new(6, 4) };
        let fit = if grid {
            let ts: Vec<f64> = (0..30).map(|i| i as f64 / 29.0).collect();
            let ss: Vec<f64> = (0..20).map(|j| -1.0 + 2.0 * j as f64 / 19.0).collect();
            let vals: Vec<f64> = ts.iter().flat_map(|&a| ss.iter().map(move |&b| (a, b))).map(|(a, b)| f(a, b)).collect();
            sm.fit_grid(&ts, &ss, &vals, 1).unwrap()
        } else {
            let (t, s) = scattered(800, seed + 3, 0.0, 1.0, -1.0, 1.0);
            let y = Mat::from_fn(800, 1, |r, _| f(t[r], s[r]));
            sm.fit(&t, &s, y.as_ref()).unwrap()
        };
        prop_assert!(fit.rmse()[0] < 1e-8, "rmse {}", fit.rmse()[0]);
        let d = fit.domain();
        let mut v = [0.0];
        for _ in 0..10 {
            let (pt, ps) = (rng.random_range(d.t_min..d.t_max), rng.random_range(d.s_min..d.s_max));
            fit.eval(pt, ps, &mut v).unwrap();
            prop_assert!((v[0] - f(pt, ps)).abs() < 1e-6, "{} vs {}", v[0], f(pt, ps));
        }
    }
}

fn noisy_grid(nt: usize, ns: usize, m: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let ts: Vec<f64> = (0..nt).map(|i| i as f64 / (nt - 1) as f64).collect();
    let ss: Vec<f64> = (0..ns).map(|j| j as f64 / (ns - 1) as f64).collect();
    let mut v = Vec::with_capacity(nt * ns * m);
    for &t in &ts {
        for &s in &ss {
            for k in 0..m {
                let truth = (6.0 * t + k as f64).sin() * (1.0 + s * s) + 0.3 * (14.0 * t).cos() * s;
                v.push(truth + 0.01 * rng.random_range(-1.0..1.0));
            }
        }
    }
    (ts, ss, v)
}

#[test]
fn grid_fit_equals_scattered_fit_on_the_flattened_grid() {
    let (ts, ss, vals) = noisy_grid(60, 15, 2, 3);
    let flat_t: Vec<f64> = ts.iter().flat_map(|&t| ss.iter().map(move |_| t)).collect();
    let flat_s: Vec<f64> = ts.iter().flat_map(|_| ss.iter().copied()).collect();
    let y = Mat::from_fn(flat_t.len(), 2, |r, k| vals[r * 2 + k]);
    for lambda in [Lambda::Fixed { t: 0.5, s: 0.02 }, Lambda::Gcv] {
        let sm = PSplineSmoother {
            lambda,
            ..PSplineSmoother::new(12, 5)
        };
        let a = sm.fit_grid_surface(&ts, &ss, &vals, 2).unwrap();
        let b = sm.fit_surface(&flat_t, &flat_s, y.as_ref()).unwrap();
        for (pa, pb) in a.penalties().iter().zip(b.penalties()) {
            let rel = (pa.lambda_t - pb.lambda_t).abs() / pa.lambda_t;
            assert!(rel < 1e-4, "{lambda:?}: {pa:?} vs {pb:?}");
        }
        for (x, z) in a.rmse().iter().zip(b.rmse()) {
            assert!((x - z).abs() < 1e-6 * x, "{x} vs {z}");
        }
        let (ga, gb) = (
            a.eval_grid(&ts, &ss).unwrap(),
            b.eval_grid(&ts, &ss).unwrap(),
        );
        for k in 0..2 {
            for (x, z) in ga.values(k).unwrap().iter().zip(gb.values(k).unwrap()) {
                assert!((x - z).abs() < 1e-7, "{x} vs {z}");
            }
        }
    }
}

#[test]
fn gcv_picks_a_finite_penalty_that_removes_noise() {
    let (ts, ss, vals) = noisy_grid(200, 30, 1, 9);
    let fit = PSplineSmoother::new(30, 8)
        .fit_grid_surface(&ts, &ss, &vals, 1)
        .unwrap();
    let p = fit.penalties()[0];
    assert!(p.lambda_t.is_finite() && p.lambda_t > 0.0, "{p:?}");
    let edf = p.edf.unwrap();
    assert!(edf > 16.0 && edf < 38.0 * 11.0, "{p:?}");
    // Noise is uniform in [-0.01, 0.01]: sd 0.0058; the residual is near it.
    let rmse = fit.rmse()[0];
    assert!(rmse > 0.004 && rmse < 0.0065, "rmse {rmse}");
}

#[test]
fn eval_grid_matches_pointwise_evaluation() {
    let (ts, ss, vals) = noisy_grid(20, 8, 3, 1);
    let fit = PSplineSmoother::new(6, 4)
        .fit_grid(&ts, &ss, &vals, 3)
        .unwrap();
    let (gt, gs) = ([0.05, 0.5, 0.93], [0.1, 0.7]);
    let g = fit.eval_grid(&gt, &gs).unwrap();
    assert_eq!((g.shape(), g.n_values()), ((3, 2), 3));
    assert!(g.values(3).is_none());
    let (mut v, mut dt, mut ds) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    fit.eval_with_derivatives(0.93, 0.7, &mut v, &mut dt, &mut ds)
        .unwrap();
    for k in 0..3 {
        assert_eq!(*g.values(k).unwrap().at(2, 1), v[k]);
        assert_eq!(*g.d_dt(k).unwrap().at(2, 1), dt[k]);
        assert_eq!(*g.d_ds(k).unwrap().at(2, 1), ds[k]);
    }
}

#[cfg(feature = "serde")]
#[test]
fn surfaces_round_trip_through_json() {
    let (ts, ss, vals) = noisy_grid(20, 8, 2, 1);
    let spline = PSplineSmoother::new(6, 4)
        .fit_grid(&ts, &ss, &vals, 2)
        .unwrap();
    let poly = PolynomialSmoother::new(3, Basis::Tensor)
        .fit_grid(&ts, &ss, &vals, 2)
        .unwrap();
    for fit in [spline, poly] {
        let text = serde_json::to_string(&fit.to_fitted()).unwrap();
        let back: FittedSurface = serde_json::from_str(&text).unwrap();
        let boxed = back.into_boxed();
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        boxed.eval(0.3, 0.4, &mut a).unwrap();
        fit.eval(0.3, 0.4, &mut b).unwrap();
        // serde_json's default parser may be one ulp off on some numbers.
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-14 * y.abs().max(1.0), "{x} vs {y}");
        }
        assert_eq!(boxed.rmse().len(), 2);
    }
    // A stored surface with the wrong number of coefficients is refused.
    let bad = r#"{"kind":"polynomial","degree":1,"basis":"total","domain":{"t_min":0,"t_max":1,"s_min":0,"s_max":1},"n_values":1,"coefficients":[1,2],"rmse":[0]}"#;
    assert!(serde_json::from_str::<FittedSurface>(bad).is_err());
}

#[test]
fn refusals_are_clear_errors() {
    let t = [0.0, 1.0, 0.0, 1.0];
    let s = [0.0, 0.0, 1.0, 1.0];
    let y = Mat::from_fn(4, 1, |r, _| r as f64);
    let e = PolynomialSmoother::new(2, Basis::Total)
        .fit(&t, &s, y.as_ref())
        .unwrap_err();
    assert_eq!(
        e,
        SurfaceError::Underdetermined {
            distinct: 4,
            terms: 6
        }
    );
    // Repeated points do not count twice.
    let (t2, s2) = ([0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 1.0, 1.0]);
    let e = PolynomialSmoother::new(1, Basis::Total)
        .fit(&t2, &s2, y.as_ref())
        .unwrap_err();
    assert_eq!(
        e,
        SurfaceError::Underdetermined {
            distinct: 2,
            terms: 3
        }
    );
    // Points on a line: rank-deficient unless a ridge is given.
    let tl: Vec<f64> = (0..10).map(|i| i as f64).collect();
    let yl = Mat::from_fn(10, 1, |r, _| 2.0 * r as f64);
    let e = PolynomialSmoother::new(1, Basis::Total)
        .fit(&tl, &tl, yl.as_ref())
        .unwrap_err();
    assert!(matches!(e, SurfaceError::RankDeficient { .. }), "{e}");
    let ridge = PolynomialSmoother {
        ridge: 1e-8,
        ..PolynomialSmoother::new(1, Basis::Total)
    };
    let fit = ridge.fit(&tl, &tl, yl.as_ref()).unwrap();
    assert!(fit.rmse()[0] < 1e-5);
    // Non-finite input, bad options, bad buffers.
    let yn = Mat::from_fn(4, 1, |r, _| if r == 2 { f64::NAN } else { 0.0 });
    let e = PolynomialSmoother::new(1, Basis::Total)
        .fit(&t, &s, yn.as_ref())
        .unwrap_err();
    assert!(matches!(e, SurfaceError::NonFinite { row: 2, .. }), "{e}");
    assert!(
        PolynomialSmoother::new(21, Basis::Total)
            .fit(&t, &s, y.as_ref())
            .is_err()
    );
    assert!("cubic".parse::<Basis>().is_err());
    let sm = PSplineSmoother {
        segments_t: 0,
        ..PSplineSmoother::new(4, 4)
    };
    assert!(matches!(
        sm.fit(&t, &s, y.as_ref()),
        Err(SurfaceError::InvalidOption { .. })
    ));
    let fit = PolynomialSmoother::new(1, Basis::Total)
        .fit(&t, &s, y.as_ref())
        .unwrap();
    assert!(matches!(
        fit.eval(0.5, 0.5, &mut [0.0; 2]),
        Err(SurfaceError::OutputLength { .. })
    ));
    assert!(matches!(
        fit.eval(f64::NAN, 0.5, &mut [0.0]),
        Err(SurfaceError::NonFinitePoint { .. })
    ));
    // A P-spline on data that leaves segments empty still fits (guarded Gram).
    let fit = PSplineSmoother::new(20, 20)
        .fit(&t, &s, y.as_ref())
        .unwrap();
    assert!(fit.rmse()[0].is_finite());
}
