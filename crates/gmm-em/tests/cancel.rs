//! `fit_cancellable`: a flag never set gives exactly `fit`'s result, a flag
//! already set stops before the first iteration; `sample_labelled` draws the
//! rows of `sample` and the component of each.

use std::sync::atomic::AtomicBool;

use faer::mat;
use gmm_em::{EmConfig, GaussianMixture, GmmError, Init, fit, fit_cancellable};
use rand::SeedableRng;
use rand::rngs::StdRng;

fn truth() -> GaussianMixture {
    GaussianMixture::new(
        vec![0.3, 0.7],
        vec![vec![-4.0, 0.0], vec![4.0, 1.0]],
        vec![mat![[1.0, 0.2], [0.2, 0.5]], mat![[0.7, 0.0], [0.0, 1.2]]],
    )
    .expect("a valid mixture")
}

#[test]
fn unset_flag_is_fit_and_set_flag_cancels() {
    let x = truth().sample_seeded(500, 3);
    let cfg = EmConfig {
        components: 2,
        init: Init::KMeans,
        n_init: 2,
        ..EmConfig::default()
    };
    let plain = fit(x.as_ref(), &cfg).expect("fit");
    let flag = AtomicBool::new(false);
    let cancellable = fit_cancellable(x.as_ref(), &cfg, &flag).expect("fit");
    assert_eq!(plain.history, cancellable.history);
    assert_eq!(plain.model.weights(), cancellable.model.weights());
    let set = AtomicBool::new(true);
    let err = fit_cancellable(x.as_ref(), &cfg, &set).expect_err("cancelled");
    assert!(matches!(err, GmmError::Cancelled { iteration: 0 }), "{err}");
    let given = EmConfig {
        init: Init::Given(truth()),
        ..cfg
    };
    let err = fit_cancellable(x.as_ref(), &given, &set).expect_err("cancelled");
    assert!(matches!(err, GmmError::Cancelled { iteration: 1 }), "{err}");
}

#[test]
fn labelled_sample_matches_sample() {
    let m = truth();
    let plain = m.sample(300, &mut StdRng::seed_from_u64(9));
    let (rows, labels) = m.sample_labelled(300, &mut StdRng::seed_from_u64(9));
    assert_eq!(plain, rows);
    assert_eq!(labels.len(), 300);
    // Means 8 standard deviations apart: the label is the side of x0.
    let agree = labels
        .iter()
        .enumerate()
        .filter(|&(r, &c)| (rows[(r, 0)] > 0.0) == (c == 1))
        .count();
    assert!(
        agree >= 298,
        "{agree} of 300 labels on their component's side"
    );
    assert!(labels.iter().filter(|&&c| c == 1).count() > 150);
}
