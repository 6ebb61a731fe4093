//! The variability stiffness.csv and the report show is the one the
//! stiffness norm follows: for the spectral norm the square root of the
//! smallest eigenvalue of the GMR covariance, whose rank correlation with
//! kp_t_norm is strong (and negative: more variability, less stiffness).
#![allow(clippy::unwrap_used)]

#[path = "common/fixture.rs"]
mod fixture;

use fixture::fixture;
use stiffness_learn::{LearnSettings, NormKind, learn, stiffness_table, variability};

/// Ranks (average ranks for ties), 0-based.
fn ranks(v: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
            j += 1;
        }
        for &k in &idx[i..=j] {
            r[k] = 0.5 * (i + j) as f64;
        }
        i = j + 1;
    }
    r
}

fn spearman(a: &[f64], b: &[f64]) -> f64 {
    let (ra, rb) = (ranks(a), ranks(b));
    let n = ra.len() as f64;
    let (ma, mb) = (ra.iter().sum::<f64>() / n, rb.iter().sum::<f64>() / n);
    let cov: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = ra.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = rb.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

#[test]
fn spearman_of_known_orders() {
    assert!((spearman(&[1.0, 2.0, 3.0], &[10.0, 20.0, 30.0]) - 1.0).abs() < 1e-12);
    assert!((spearman(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
    assert_eq!(ranks(&[2.0, 1.0, 2.0]), vec![1.5, 0.0, 1.5]);
}

#[test]
fn variability_follows_the_spectral_norm_on_the_fixtures() {
    for name in ["planar", "spatial_small"] {
        let s = LearnSettings::default().check().unwrap();
        let l = learn(&fixture(name), &s, &mut |_| {}).unwrap();
        let m = l.model();
        let var: Vec<f64> = m
            .cov()
            .iter()
            .map(|c| variability(c, NormKind::Spectral))
            .collect();
        let kp: Vec<f64> = l.kp_t_norm().iter().copied().collect();
        let rho = spearman(&var, &kp);
        assert!(rho <= -0.8, "{name}: Spearman rho {rho}");
        // the largest eigenvalue (what the map drew before) follows it less
        let largest: Vec<f64> = m
            .cov()
            .iter()
            .map(|c| c.symmetric_eigenvalues().max().sqrt())
            .collect();
        assert!(spearman(&largest, &kp).abs() < rho.abs(), "{name}");
        // the column of stiffness.csv is this map
        let (header, rows) = stiffness_table(m, NormKind::Spectral);
        let col = header.iter().position(|h| h == "variability").unwrap();
        for (row, v) in rows.iter().zip(&var) {
            assert_eq!(row[col], *v);
        }
    }
}

#[test]
fn each_norm_has_its_variability() {
    let c = nalgebra::Matrix4::from_diagonal(&nalgebra::Vector4::new(4.0, 1.0, 0.25, 16.0));
    assert!((variability(&c, NormKind::Spectral) - 0.5).abs() < 1e-12);
    assert!((variability(&c, NormKind::MaxEig) - 0.5).abs() < 1e-12);
    // harmonic mean of the eigenvalues: 4 / (1/4 + 1 + 4 + 1/16)
    let h = (4.0f64 / (0.25 + 1.0 + 4.0 + 0.0625)).sqrt();
    assert!((variability(&c, NormKind::Trace) - h).abs() < 1e-12);
    // geometric mean of the standard deviations: (2 * 1 * 0.5 * 4)^(1/4)
    assert!((variability(&c, NormKind::DetRoot) - 4.0f64.powf(0.25)).abs() < 1e-12);
    let zero = nalgebra::Matrix4::zeros();
    for n in NormKind::ALL {
        assert!(variability(&zero, n).is_finite());
    }
}
