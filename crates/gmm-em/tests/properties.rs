//! Property tests: EM never lowers the likelihood; serialising then reading
//! is the identity; the log-density matches the textbook formula.

#![allow(clippy::unwrap_used)]

use faer::Mat;
use gmm_em::{
    EmConfig, GaussianMixture, GmmError, Init, fit, from_cbor, from_json, to_cbor, to_json,
};
use proptest::prelude::*;

/// A valid random model: weights from positive draws, covariance A Aᵀ + 0.1 I.
fn model_strategy() -> impl Strategy<Value = GaussianMixture> {
    (1usize..4, 1usize..4).prop_flat_map(|(k, d)| {
        (
            prop::collection::vec(0.05f64..1.0, k),
            prop::collection::vec(-5.0f64..5.0, k * d),
            prop::collection::vec(-1.0f64..1.0, k * d * d),
        )
            .prop_map(move |(w, m, a)| {
                let s: f64 = w.iter().sum();
                let weights = w.iter().map(|v| v / s).collect();
                let means = m.chunks(d).map(<[f64]>::to_vec).collect();
                let covs = a
                    .chunks(d * d)
                    .map(|a| {
                        let a = Mat::from_fn(d, d, |i, j| a[i * d + j]);
                        let mut c = &a * a.transpose();
                        for i in 0..d {
                            c[(i, i)] += 0.1;
                        }
                        // Exact symmetry.
                        Mat::from_fn(d, d, |i, j| if i >= j { c[(i, j)] } else { c[(j, i)] })
                    })
                    .collect();
                GaussianMixture::new(weights, means, covs).unwrap()
            })
    })
}

fn bits_equal(a: &GaussianMixture, b: &GaussianMixture) -> bool {
    let f = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    f(a.weights()) == f(b.weights())
        && a.means().iter().zip(b.means()).all(|(x, y)| f(x) == f(y))
        && a.covariances().iter().zip(b.covariances()).all(|(x, y)| {
            (0..x.nrows())
                .all(|i| (0..x.ncols()).all(|j| x[(i, j)].to_bits() == y[(i, j)].to_bits()))
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn serialise_then_read_is_identity(m in model_strategy(), named in any::<bool>()) {
        let cols: Vec<String> = (0..m.dim()).map(|i| format!("c{i}")).collect();
        let cols = named.then_some(cols);
        let j = from_json(&to_json(&m, cols.as_deref()).unwrap()).unwrap();
        prop_assert!(bits_equal(&m, &j.model));
        prop_assert_eq!(&j.columns, &cols);
        let c = from_cbor(&to_cbor(&m, cols.as_deref()).unwrap()).unwrap();
        prop_assert!(bits_equal(&m, &c.model));
        prop_assert_eq!(&c.columns, &cols);
    }

    #[test]
    fn log_density_matches_textbook(m in model_strategy(), seed in 0u64..1000) {
        let x = m.sample_seeded(5, seed);
        let d = m.dim();
        for r in 0..5 {
            let p: Vec<f64> = (0..d).map(|j| x[(r, j)]).collect();
            let mut dens = 0.0;
            for k in 0..m.n_components() {
                let cov = m.covariance(k).to_owned();
                let llt = cov.llt(faer::Side::Lower).unwrap();
                let diff = Mat::from_fn(d, 1, |i, _| p[i] - m.mean(k)[i]);
                let sol = faer::linalg::solvers::Solve::solve(&llt, &diff);
                let q: f64 = (0..d).map(|i| diff[(i, 0)] * sol[(i, 0)]).sum();
                dens += m.weights()[k] * (-0.5 * q).exp()
                    / ((2.0 * std::f64::consts::PI).powf(d as f64 / 2.0) * cov.determinant().sqrt());
            }
            let got = m.log_density(&p).unwrap();
            prop_assert!((got - dens.ln()).abs() < 1e-10 * dens.ln().abs().max(1.0));
        }
    }

    #[test]
    fn em_never_lowers_the_likelihood(truth in model_strategy(), seed in 0u64..1000, k in 1usize..4) {
        let x = truth.sample_seeded(150, seed);
        let cfg = EmConfig {
            components: k,
            max_iter: 25,
            tol: 0.0,
            reg: 0.0,
            init: Init::KMeans,
            seed,
            ..EmConfig::default()
        };
        match fit(x.as_ref(), &cfg) {
            Ok(res) => {
                let mut h = res.history.clone();
                h.push(res.avg_log_likelihood);
                for w in h.windows(2) {
                    prop_assert!(w[1] >= w[0] - 1e-9 * w[0].abs().max(1.0), "{} then {}", w[0], w[1]);
                }
            }
            // A component may collapse onto a few points without a regulariser.
            Err(GmmError::SingularCovariance { .. }) => {}
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}
