//! Every error of the crate, and the defined behaviour on degenerate input.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

use faer::mat;
use gmm_em::GaussianMixture;
use gmr::{Conditioner, GmrError, Workspace};

fn gmm3() -> GaussianMixture {
    GaussianMixture::new(
        vec![0.4, 0.6],
        vec![vec![0.0, 1.0, 2.0], vec![3.0, -1.0, 0.5]],
        vec![
            mat![[1.0, 0.3, 0.1], [0.3, 2.0, 0.2], [0.1, 0.2, 1.5]],
            mat![[2.0, -0.4, 0.0], [-0.4, 1.0, 0.3], [0.0, 0.3, 0.7]],
        ],
    )
    .unwrap()
}

#[test]
fn construction_errors() {
    let g = gmm3();
    assert_eq!(Conditioner::new(&g, &[]).unwrap_err(), GmrError::NoInputs);
    assert_eq!(
        Conditioner::new(&g, &[0, 0]).unwrap_err(),
        GmrError::RepeatedInput { index: 0 }
    );
    let e = Conditioner::new(&g, &[0, 3]).unwrap_err();
    assert_eq!(e, GmrError::InputOutOfRange { index: 3, dim: 3 });
    assert!(e.to_string().contains("3 dimensions"));
    assert_eq!(
        Conditioner::new(&g, &[2, 0, 1]).unwrap_err(),
        GmrError::NoOutputs { dim: 3 }
    );
}

#[test]
fn outputs_are_the_other_dimensions_in_order() {
    let c = Conditioner::new(&gmm3(), &[1]).unwrap();
    assert_eq!(c.outputs(), &[0, 2]);
    assert_eq!(c.inputs(), &[1]);
    assert_eq!((c.n_inputs(), c.n_outputs(), c.n_components()), (1, 2, 2));
    assert!(c.conditional_covariance(1).is_some());
    assert!(c.conditional_covariance(2).is_none());
}

#[test]
fn query_errors() {
    let c = Conditioner::new(&gmm3(), &[0, 2]).unwrap();
    let mut ws = Workspace::new(&c);
    let (mut m, mut s) = ([0.0; 1], [0.0; 1]);
    assert!(matches!(
        c.predict_into(&[1.0], &mut ws, &mut m, &mut s),
        Err(GmrError::LengthMismatch {
            what: "query",
            expected: 2,
            got: 1
        })
    ));
    assert!(matches!(
        c.predict_into(&[1.0, 2.0], &mut ws, &mut [0.0; 2], &mut s),
        Err(GmrError::LengthMismatch { what: "mean", .. })
    ));
    assert!(matches!(
        c.predict_into(&[1.0, 2.0], &mut ws, &mut m, &mut [0.0; 4]),
        Err(GmrError::LengthMismatch { what: "cov", .. })
    ));
    assert!(matches!(
        c.predict(&[1.0, f64::NAN]),
        Err(GmrError::NonFiniteQuery { query: 0, input: 1, value }) if value.is_nan()
    ));
    assert!(matches!(
        c.conditional_mixture(&[f64::INFINITY, 0.0]),
        Err(GmrError::NonFiniteQuery { input: 0, .. })
    ));
    // Beyond ~1e154 sd the squared distance overflows: an error, not NaN.
    assert_eq!(
        c.predict(&[1e300, -1e300]).unwrap_err(),
        GmrError::NotRepresentable { query: 0 }
    );
    assert!(matches!(
        c.predict_batch(&[1.0, 2.0, 3.0]),
        Err(GmrError::LengthMismatch { got: 3, .. })
    ));
    let e = c
        .predict_batch(&[0.0, 0.0, 1.0, 1.0, 1e300, 1e300, f64::NAN, 0.0])
        .unwrap_err();
    assert_eq!(e, GmrError::NotRepresentable { query: 2 });
}

#[test]
fn empty_batch_and_zero_weight_component() {
    let c = Conditioner::new(&gmm3(), &[0]).unwrap();
    let b = c.predict_batch(&[]).unwrap();
    assert_eq!((b.n, b.means.len(), b.covs.len()), (0, 0, 0));
    // A zero weight component never contributes, even right at its mean.
    let g = GaussianMixture::new(
        vec![0.0, 1.0],
        vec![vec![0.0, 100.0], vec![5.0, 1.0]],
        vec![mat![[1.0, 0.0], [0.0, 1.0]], mat![[1.0, 0.5], [0.5, 1.0]]],
    )
    .unwrap();
    let c = Conditioner::new(&g, &[0]).unwrap();
    let p = c.predict(&[0.0]).unwrap();
    assert!((p.mean[0] - (1.0 + 0.5 * -5.0)).abs() < 1e-12);
    assert!((p.cov[0] - 0.75).abs() < 1e-12);
    assert_eq!(
        c.conditional_mixture(&[0.0]).unwrap().weights(),
        &[0.0, 1.0]
    );
}

#[test]
fn workspace_of_another_size_is_grown() {
    let small = Conditioner::new(&gmm3(), &[0, 1]).unwrap();
    let big = Conditioner::new(&gmm3(), &[0]).unwrap();
    let mut ws = Workspace::new(&small);
    let (mut m, mut s) = ([0.0; 2], [0.0; 4]);
    big.predict_into(&[0.5], &mut ws, &mut m, &mut s).unwrap();
    let p = big.predict(&[0.5]).unwrap();
    assert_eq!((p.mean.as_slice(), p.cov.as_slice()), (&m[..], &s[..]));
}
