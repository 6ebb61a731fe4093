//! Property tests of GMR against independent computations.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

mod common;

use common::{assert_close, exact_component, mixture};
use gmr::{Conditioner, Workspace};
use proptest::prelude::*;

/// Inputs: a random non-empty proper subset of 0..d in random order.
fn split(d: usize) -> impl Strategy<Value = Vec<usize>> {
    Just((0..d).collect::<Vec<usize>>())
        .prop_shuffle()
        .prop_flat_map(move |perm| (1..d).prop_map(move |ni| perm[..ni].to_vec()))
}

fn case(k: std::ops::Range<usize>) -> impl Strategy<Value = (gmm_em::GaussianMixture, Vec<usize>)> {
    (k, 2usize..9).prop_flat_map(|(k, d)| (mixture(k, d), split(d)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// K = 1: GMR is exact Gaussian conditioning.
    #[test]
    fn single_component_is_exact_conditioning(
        (gmm, inputs) in case(1..2),
        x in proptest::collection::vec(-8.0f64..8.0, 8),
    ) {
        let cond = Conditioner::new(&gmm, &inputs).unwrap();
        let x = &x[..inputs.len()];
        let p = cond.predict(x).unwrap();
        let (m, c, _) = exact_component(&gmm, 0, &inputs, x);
        let scale = m.iter().chain(&c).fold(0.0f64, |a, v| a.max(v.abs()));
        assert_close("mean", &p.mean, &m, 1e-9, scale);
        assert_close("cov", &p.cov, &c, 1e-9, scale);
    }

    /// Responsibilities are Bayes' rule on the input marginals; the
    /// moment-matched Gaussian has the conditional mixture's moments
    /// (computed here in the plain uncentred form, fine near the data).
    #[test]
    fn mixture_moments_match_prediction(
        (gmm, inputs) in case(1..6),
        x in proptest::collection::vec(-4.0f64..4.0, 8),
    ) {
        let cond = Conditioner::new(&gmm, &inputs).unwrap();
        let x = &x[..inputs.len()];
        let mix = cond.conditional_mixture(x).unwrap();
        let k = gmm.n_components();
        let no = cond.n_outputs();
        let parts: Vec<_> = (0..k).map(|c| exact_component(&gmm, c, &inputs, x)).collect();
        let mx = parts.iter().map(|p| p.2).fold(f64::NEG_INFINITY, f64::max);
        let tot: f64 = parts.iter().map(|p| (p.2 - mx).exp()).sum();
        let h: Vec<f64> = parts.iter().map(|p| (p.2 - mx).exp() / tot).collect();
        assert_close("h", mix.weights(), &h, 1e-9, 1.0);
        for c in 0..k {
            let scale = parts[c].0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            assert_close("component mean", mix.mean(c).unwrap(), &parts[c].0, 1e-9, scale);
            assert_close("component cov", mix.covariance(c).unwrap(), &parts[c].1, 1e-9, scale);
        }
        let mut mean = vec![0.0; no];
        let mut second = vec![0.0; no * no];
        for c in 0..k {
            let (m, s) = (mix.mean(c).unwrap(), mix.covariance(c).unwrap());
            for b in 0..no {
                mean[b] += h[c] * m[b];
                for e in 0..no {
                    second[b * no + e] += h[c] * (s[b * no + e] + m[b] * m[e]);
                }
            }
        }
        let cov: Vec<f64> = (0..no * no).map(|i| second[i] - mean[i / no] * mean[i % no]).collect();
        let p = cond.predict(x).unwrap();
        let scale = second.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert_close("mean", &p.mean, &mean, 1e-9, scale);
        assert_close("cov", &p.cov, &cov, 1e-8, scale);
        prop_assert_eq!(mix.moments(), p);
    }

    /// Queries 30 to 1e4 standard deviations away: finite, and the nearest
    /// component's (the one of largest π N(x)) conditional.
    #[test]
    fn far_queries_give_the_nearest_component(
        (gmm, inputs) in case(2..6),
        dir in proptest::collection::vec(-1.0f64..1.0, 8),
        dist in prop_oneof![30.0f64..80.0, 1e3f64..1e4],
    ) {
        let cond = Conditioner::new(&gmm, &inputs).unwrap();
        let ni = inputs.len();
        let norm = dir[..ni].iter().map(|v| v * v).sum::<f64>().sqrt();
        prop_assume!(norm > 0.1);
        // Largest standard deviation of any input anywhere: the query is at
        // least `dist` of them from every input mean.
        let sd = (0..gmm.n_components())
            .flat_map(|c| inputs.iter().map(move |&a| (c, a)))
            .map(|(c, a)| gmm.covariance(c)[(a, a)].sqrt())
            .fold(0.0f64, f64::max);
        let x: Vec<f64> = dir[..ni].iter().map(|v| v / norm * dist * sd * 3.0).collect();
        let parts: Vec<_> = (0..gmm.n_components()).map(|c| exact_component(&gmm, c, &inputs, &x)).collect();
        let mut order: Vec<usize> = (0..parts.len()).collect();
        order.sort_by(|&a, &b| parts[b].2.total_cmp(&parts[a].2));
        // Nearest well separated from the next (otherwise both contribute).
        prop_assume!(parts[order[0]].2 - parts[order[1]].2 > 50.0);
        let p = cond.predict(&x).unwrap();
        prop_assert!(p.mean.iter().chain(&p.cov).all(|v| v.is_finite()));
        let (m, c, _) = &parts[order[0]];
        let scale = m.iter().chain(c).fold(0.0f64, |a, v| a.max(v.abs()));
        assert_close("far mean", &p.mean, m, 1e-8, scale);
        assert_close("far cov", &p.cov, c, 1e-8, scale);
    }

    /// Batch = single queries, bit for bit, sequential or parallel.
    #[test]
    fn batch_equals_single_queries(
        (gmm, inputs) in case(1..5),
        xs in proptest::collection::vec(-6.0f64..6.0, 0..60),
    ) {
        let cond = Conditioner::new(&gmm, &inputs).unwrap();
        let ni = inputs.len();
        let n = xs.len() / ni;
        let xs = &xs[..n * ni];
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let three = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        let b1 = one.install(|| cond.predict_batch(xs)).unwrap();
        prop_assert_eq!(b1.n, n);
        let mut ws = Workspace::default();
        let (mut m, mut c) = (vec![0.0; cond.n_outputs()], vec![0.0; cond.n_outputs().pow(2)]);
        for q in 0..n {
            cond.predict_into(&xs[q * ni..(q + 1) * ni], &mut ws, &mut m, &mut c).unwrap();
            prop_assert_eq!(b1.mean(q).unwrap(), &m[..]);
            prop_assert_eq!(b1.cov(q).unwrap(), &c[..]);
        }
        prop_assert_eq!(&three.install(|| cond.predict_batch(xs)).unwrap(), &b1);
        prop_assert_eq!(&cond.predict_batch(xs).unwrap(), &b1);
    }
}
