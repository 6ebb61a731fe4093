//! BIC, AIC and the average log-likelihood against scikit-learn's
//! `GaussianMixture.bic` / `aic` / `score` for the same fitted parameters
//! (fixtures/bic, made by fixtures/bic/make.py).

use std::path::PathBuf;

use faer::Mat;
use gmm_em::{Criterion, aic, bic, from_json};

fn case_dir(case: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/bic")
        .join(case)
}

fn read_data(case: &str) -> Mat<f64> {
    let text = std::fs::read_to_string(case_dir(case).join("data.csv")).expect("fixture data.csv");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .filter(|l| !l.is_empty())
        .map(|l| l.split(',').map(|v| v.parse().expect("a number")).collect())
        .collect();
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn check(case: &str) {
    let dir = case_dir(case);
    let model = from_json(&std::fs::read_to_string(dir.join("model.json")).expect("model.json"))
        .expect("a valid model")
        .model;
    let expect: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("expect.json")).expect("expect.json"),
    )
    .expect("valid JSON");
    let x = read_data(case);
    let (n, k, d) = (x.nrows(), model.n_components(), model.dim());
    assert_eq!(n as u64, expect["n"].as_u64().expect("n"));
    assert_eq!(k as u64, expect["k"].as_u64().expect("k"));
    assert_eq!(d as u64, expect["d"].as_u64().expect("d"));
    let ll = model.avg_log_likelihood(x.as_ref()).expect("finite data");
    let (sk_ll, sk_bic, sk_aic) = (
        expect["avg_log_likelihood"]
            .as_f64()
            .expect("avg_log_likelihood"),
        expect["bic"].as_f64().expect("bic"),
        expect["aic"].as_f64().expect("aic"),
    );
    assert!(
        rel(ll, sk_ll) < 1e-9,
        "{case}: avg ll {ll} vs sklearn {sk_ll}"
    );
    let ours = bic(ll, n, k, d);
    assert!(
        rel(ours, sk_bic) < 1e-9,
        "{case}: bic {ours} vs sklearn {sk_bic}"
    );
    assert!(rel(model.bic(x.as_ref()).expect("finite data"), sk_bic) < 1e-9);
    assert!(rel(Criterion::Bic.score(ll, n, k, d), sk_bic) < 1e-9);
    let ours = aic(ll, n, k, d);
    assert!(
        rel(ours, sk_aic) < 1e-9,
        "{case}: aic {ours} vs sklearn {sk_aic}"
    );
    assert!(rel(Criterion::Aic.score(ll, n, k, d), sk_aic) < 1e-9);
}

#[test]
fn bic_matches_sklearn_on_blobs() {
    check("blobs");
}

#[test]
fn bic_matches_sklearn_on_a_smooth_surface() {
    check("surface");
}
