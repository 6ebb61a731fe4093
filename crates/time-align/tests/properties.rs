//! Property tests: DTW against an independent brute-force recursion, warps
//! monotone with both ends fixed, identity on identical inputs.

use proptest::prelude::*;
use time_align::{
    DtwTimeline, PathSmoothing, Series, Warp, band_width, dtw, dtw_timeline, landmark_timeline,
    recentre,
};

/// Full O(n m) DTW by memoised recursion over the whole table (no band
/// layout, no shared code with the crate): D(i, j) = c(i, j) + min of the
/// three predecessors, cells with |i - j| > w excluded.
fn brute_force(a: &[Vec<f64>], b: &[Vec<f64>], w: usize) -> f64 {
    fn rec(
        i: usize,
        j: usize,
        a: &[Vec<f64>],
        b: &[Vec<f64>],
        w: usize,
        memo: &mut Vec<Vec<Option<f64>>>,
    ) -> f64 {
        if i.abs_diff(j) > w {
            return f64::INFINITY;
        }
        if let Some(v) = memo[i][j] {
            return v;
        }
        let c: f64 = a[i].iter().zip(&b[j]).map(|(x, y)| (x - y).powi(2)).sum();
        let prev = match (i, j) {
            (0, 0) => 0.0,
            (0, _) => rec(0, j - 1, a, b, w, memo),
            (_, 0) => rec(i - 1, 0, a, b, w, memo),
            _ => rec(i - 1, j - 1, a, b, w, memo)
                .min(rec(i - 1, j, a, b, w, memo))
                .min(rec(i, j - 1, a, b, w, memo)),
        };
        memo[i][j] = Some(c + prev);
        c + prev
    }
    let mut memo = vec![vec![None; b.len()]; a.len()];
    rec(a.len() - 1, b.len() - 1, a, b, w, &mut memo)
}

fn rows(n: usize, d: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
    prop::collection::vec(prop::collection::vec(-3.0f64..3.0, d), n)
}

fn pair() -> impl Strategy<Value = (Vec<Vec<f64>>, Vec<Vec<f64>>, f64)> {
    (1usize..3, 1usize..25, 1usize..25, 0.05f64..=1.0)
        .prop_flat_map(|(d, n, m, band)| (rows(n, d), rows(m, d), Just(band)))
}

fn path_cost(a: &[Vec<f64>], b: &[Vec<f64>], path: &[(usize, usize)]) -> f64 {
    path.iter()
        .map(|&(i, j)| {
            a[i].iter()
                .zip(&b[j])
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
        })
        .sum()
}

/// Strictly increasing knots from 0 to 1 built from positive increments.
fn knots() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (1usize..8).prop_flat_map(|k| {
        (
            prop::collection::vec(0.05f64..1.0, k + 1),
            prop::collection::vec(0.05f64..1.0, k + 1),
        )
            .prop_map(|(dx, dy)| {
                let cum = |d: Vec<f64>| {
                    let total: f64 = d.iter().sum();
                    let mut acc = 0.0;
                    let mut v = vec![0.0];
                    for x in &d[..d.len() - 1] {
                        acc += x / total;
                        v.push(acc);
                    }
                    v.push(1.0);
                    v
                };
                (cum(dx), cum(dy))
            })
    })
}

/// Knots of warps whose slope stays within [1/3, 3] of the mean slope
/// before normalisation (realistic timing changes).
fn moderate_knots() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (1usize..8).prop_flat_map(|k| {
        prop::collection::vec((0.05f64..1.0, 0.33f64..3.0), k + 1).prop_map(|d| {
            let (sx, sy): (f64, f64) = d
                .iter()
                .fold((0.0, 0.0), |(a, b), (dx, r)| (a + dx, b + dx * r));
            let (mut x, mut y) = (vec![0.0], vec![0.0]);
            let (mut ax, mut ay) = (0.0, 0.0);
            for (dx, r) in &d[..d.len() - 1] {
                ax += dx / sx;
                ay += dx * r / sy;
                x.push(ax);
                y.push(ay);
            }
            x.push(1.0);
            y.push(1.0);
            (x, y)
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn dtw_equals_brute_force((a, b, band) in pair()) {
        let (sa, sb) = (Series::from_rows(&a).unwrap(), Series::from_rows(&b).unwrap());
        match band_width(band, a.len(), b.len()) {
            Ok(w) => {
                let r = dtw(&sa, &sb, band).unwrap();
                let reference = brute_force(&a, &b, w);
                prop_assert_eq!(time_align::dtw_cost(&sa, &sb, band).unwrap(), r.cost);
                prop_assert!((r.cost - reference).abs() <= 1e-9 * reference.max(1.0),
                    "banded {} vs brute force {}", r.cost, reference);
                // The path is monotone, continuous, pinned at both ends, in
                // the band, and its cost is the reported cost.
                prop_assert_eq!(r.path[0], (0, 0));
                prop_assert_eq!(*r.path.last().unwrap(), (a.len() - 1, b.len() - 1));
                for p in r.path.windows(2) {
                    let step = (p[1].0 - p[0].0, p[1].1 - p[0].1);
                    prop_assert!(matches!(step, (1, 0) | (0, 1) | (1, 1)), "step {:?}", step);
                }
                prop_assert!(r.path.iter().all(|&(i, j)| i.abs_diff(j) <= w));
                let pc = path_cost(&a, &b, &r.path);
                prop_assert!((pc - r.cost).abs() <= 1e-9 * pc.max(1.0));
                // The full table (band 1) is never worse than a band.
                let full = dtw(&sa, &sb, 1.0).unwrap().cost;
                prop_assert!(full <= r.cost + 1e-12);
                let unbanded = brute_force(&a, &b, usize::MAX);
                prop_assert!((full - unbanded).abs() <= 1e-9 * unbanded.max(1.0));
            }
            Err(_) => {
                // Too narrow exactly when no cell path can satisfy |i - j| <= w.
                prop_assert!(dtw(&sa, &sb, band).is_err());
                let w = ((band * a.len().max(b.len()) as f64).ceil()) as usize;
                prop_assert!(a.len().abs_diff(b.len()) > w);
            }
        }
    }

    #[test]
    fn dtw_of_a_series_with_itself_is_the_diagonal(a in (1usize..3, 1usize..40).prop_flat_map(|(d, n)| rows(n, d)), band in 0.01f64..=1.0) {
        let s = Series::from_rows(&a).unwrap();
        let r = dtw(&s, &s, band).unwrap();
        prop_assert_eq!(r.cost, 0.0);
        prop_assert_eq!(&r.path, &(0..a.len()).map(|i| (i, i)).collect::<Vec<_>>());
        let w = Warp::from_path(&r.path, a.len(), a.len(), &PathSmoothing::default()).unwrap();
        for k in 0..=20 {
            let t = k as f64 / 20.0;
            prop_assert!((w.eval(t).unwrap() - t).abs() < 1e-5);
        }
    }

    #[test]
    fn warps_are_monotone_with_ends_fixed((x, y) in knots()) {
        let w = Warp::from_knots(x.clone(), y.clone()).unwrap();
        prop_assert_eq!(w.eval(0.0).unwrap(), 0.0);
        prop_assert_eq!(w.eval(1.0).unwrap(), 1.0);
        for (xk, yk) in x.iter().zip(&y) {
            prop_assert!((w.eval(*xk).unwrap() - yk).abs() < 1e-12);
        }
        let mut prev = -1.0;
        for k in 0..=2000 {
            let t = k as f64 / 2000.0;
            let v = w.eval(t).unwrap();
            prop_assert!(v >= prev, "not monotone at {}: {} < {}", t, v, prev);
            prop_assert!(w.derivative(t).unwrap() >= -1e-12);
            prev = v;
            let back = w.inverse(v).unwrap();
            prop_assert!((w.eval(back).unwrap() - v).abs() < 1e-12);
        }
    }

    #[test]
    fn warps_from_random_paths_are_monotone((a, b, _) in pair(), sigma in 0.0f64..0.2, knots in 2usize..30) {
        let (sa, sb) = (Series::from_rows(&a).unwrap(), Series::from_rows(&b).unwrap());
        let r = dtw(&sa, &sb, 1.0).unwrap();
        let w = Warp::from_path(&r.path, a.len(), b.len(), &PathSmoothing { sigma, knots }).unwrap();
        prop_assert_eq!(w.eval(0.0).unwrap(), 0.0);
        prop_assert_eq!(w.eval(1.0).unwrap(), 1.0);
        let mut prev = 0.0;
        for k in 1..=500 {
            let v = w.eval(k as f64 / 500.0).unwrap();
            prop_assert!(v > prev || (v == 1.0 && prev == 1.0), "not increasing: {} then {}", prev, v);
            prev = v;
        }
    }

    #[test]
    fn landmark_timeline_sends_landmarks_to_their_means(l in prop::collection::vec((0.05f64..0.45, 0.55f64..0.95), 1..6)) {
        let lm: Vec<Vec<f64>> = l.iter().map(|&(a, b)| vec![a, b]).collect();
        let warps = landmark_timeline(&lm).unwrap();
        let mean = |k: usize| lm.iter().map(|v| v[k]).sum::<f64>() / lm.len() as f64;
        for (w, v) in warps.iter().zip(&lm) {
            prop_assert!((w.eval(v[0]).unwrap() - mean(0)).abs() < 1e-12);
            prop_assert!((w.eval(v[1]).unwrap() - mean(1)).abs() < 1e-12);
        }
        // Identical landmarks everywhere: every warp is the identity.
        let same = vec![lm[0].clone(); 3];
        for w in landmark_timeline(&same).unwrap() {
            for k in 0..=10 {
                let t = k as f64 / 10.0;
                prop_assert!((w.eval(t).unwrap() - t).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn recentred_inverse_warps_average_to_the_identity((x1, y1) in knots(), (x2, y2) in knots(), (x3, y3) in moderate_knots(), (x4, y4) in moderate_knots()) {
        let warps = [Warp::from_knots(x1, y1).unwrap(), Warp::from_knots(x2, y2).unwrap(), Warp::identity()];
        let r = recentre(&warps).unwrap();
        // Exact at the knots (the aligned knot times are the same for all).
        for &u in r[0].knots_y() {
            let mean = r.iter().map(|w| w.inverse(u).unwrap()).sum::<f64>() / 3.0;
            prop_assert!((mean - u).abs() < 1e-9, "mean inverse at knot {} is {}", u, mean);
        }
        // Between knots (PCHIP) close to it for realistic warps.
        let warps = [Warp::from_knots(x3, y3).unwrap(), Warp::from_knots(x4, y4).unwrap(), Warp::identity()];
        let r = recentre(&warps).unwrap();
        for k in 0..=400 {
            let u = k as f64 / 400.0;
            let mean = r.iter().map(|w| w.inverse(u).unwrap()).sum::<f64>() / 3.0;
            prop_assert!((mean - u).abs() < 5e-3, "mean inverse at {} is {}", u, mean);
        }
    }
}

#[test]
fn dtw_timeline_of_identical_series_is_the_identity() {
    let a = Series::new((0..100).map(|i| (i as f64 * 0.1).sin()).collect(), 1).unwrap();
    let tl = dtw_timeline(&[a.clone(), a.clone(), a], &DtwTimeline::default()).unwrap();
    for w in &tl.warps {
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            assert!((w.eval(t).unwrap() - t).abs() < 1e-5);
        }
    }
}

#[test]
fn dtw_timeline_undoes_a_known_shift() {
    // A step from 1 to 0 at 0.3, 0.5 and 0.7: after alignment all three
    // steps sit at the mean time 0.5, within the smoothing.
    let step = |c: f64| {
        let v = (0..200).map(|i| {
            let t = i as f64 / 199.0;
            1.0 / (1.0 + ((t - c) / 0.02).exp())
        });
        Series::new(v.collect(), 1).unwrap()
    };
    let series = [step(0.3), step(0.5), step(0.7)];
    let settings = DtwTimeline {
        band: 0.3,
        ..DtwTimeline::default()
    };
    let tl = dtw_timeline(&series, &settings).unwrap();
    assert_eq!(tl.reference, 1);
    for (w, c) in tl.warps.iter().zip([0.3, 0.5, 0.7]) {
        let landed = w.eval(c).unwrap();
        assert!(
            (landed - 0.5).abs() < 0.03,
            "step at {c} landed at {landed}"
        );
    }
}
