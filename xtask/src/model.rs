//! Independent checks of a written Gaussian mixture model: validation as in
//! docs/cli.md (Files) and the average log-likelihood of data under it, with
//! a small Cholesky of its own (deliberately not the `gmm-em` crate: this is
//! the check of that crate's output).

use serde_json::Value;

use crate::check::{Fail, as_num, fmt};

const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// A validated model: weights, means, covariances.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// K weights.
    pub weights: Vec<f64>,
    /// K means of length D.
    pub means: Vec<Vec<f64>>,
    /// K covariances D x D.
    pub covs: Vec<Vec<Vec<f64>>>,
}

/// Lower Cholesky factor, or `None` when not positive definite.
pub fn cholesky(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = a.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let mut s = *a.get(i)?.get(j)?;
            s -= l[i][..j]
                .iter()
                .zip(&l[j][..j])
                .map(|(a, b)| a * b)
                .sum::<f64>();
            if i == j {
                if s.is_nan() || s <= 0.0 {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    Some(l)
}

fn finite_vec(v: &Value, d: usize) -> Option<Vec<f64>> {
    let a = v.as_array()?;
    if a.len() != d {
        return None;
    }
    a.iter()
        .map(|x| as_num(x).filter(|x| x.is_finite()))
        .collect()
}

/// Validates a model object (format, version, shapes, finite numbers,
/// weights, symmetry to 1e-9, positive definiteness), optionally with the
/// expected number of components `k` and dimension `d`.
pub fn validate(label: &str, m: &Value, k: Option<usize>, d: Option<usize>) -> Result<Model, Fail> {
    let Value::Object(o) = m else {
        return Err(format!("{label}: model is not a JSON/CBOR map"));
    };
    for key in ["format", "version", "weights", "means", "covariances"] {
        if !o.contains_key(key) {
            return Err(format!("{label}: model has no '{key}' field"));
        }
    }
    if o["format"] != "gmm" {
        return Err(format!("{label}: format {}, expected \"gmm\"", o["format"]));
    }
    if as_num(&o["version"]) != Some(1.0) {
        return Err(format!("{label}: version {}, expected 1", o["version"]));
    }
    let w = o["weights"].as_array().filter(|w| !w.is_empty());
    let Some(w) = w else {
        return Err(format!("{label}: weights must be a non-empty array"));
    };
    let kk = w.len();
    if let Some(k) = k.filter(|&k| k != kk) {
        return Err(format!("{label}: {kk} components, expected {k}"));
    }
    let (Some(mu), Some(cov)) = (o["means"].as_array(), o["covariances"].as_array()) else {
        return Err(format!(
            "{label}: weights, means and covariances must all have {kk} entries"
        ));
    };
    if mu.len() != kk || cov.len() != kk {
        return Err(format!(
            "{label}: weights, means and covariances must all have {kk} entries"
        ));
    }
    let dd = mu[0].as_array().map_or(usize::MAX, Vec::len);
    if let Some(d) = d.filter(|&d| d != dd) {
        return Err(format!("{label}: dimension {}, expected {d}", dd as isize));
    }
    let mut model = Model {
        weights: Vec::with_capacity(kk),
        means: Vec::with_capacity(kk),
        covs: Vec::with_capacity(kk),
    };
    for i in 0..kk {
        let wi = as_num(&w[i]).filter(|x| x.is_finite() && *x >= 0.0);
        let Some(wi) = wi else {
            return Err(format!(
                "{label}: weights[{i}] = {} is not a finite number >= 0",
                w[i]
            ));
        };
        model.weights.push(wi);
        let Some(m) = finite_vec(&mu[i], dd) else {
            return Err(format!("{label}: means[{i}] is not {dd} finite numbers"));
        };
        model.means.push(m);
        let c: Option<Vec<Vec<f64>>> = cov[i]
            .as_array()
            .filter(|r| r.len() == dd)
            .and_then(|rows| rows.iter().map(|r| finite_vec(r, dd)).collect());
        let Some(c) = c else {
            return Err(format!(
                "{label}: covariances[{i}] is not a {dd}x{dd} matrix of finite numbers"
            ));
        };
        for a in 0..dd {
            for b in 0..a {
                let tol = 1e-9 * (c[a][a] * c[b][b]).abs().sqrt() + 1e-300;
                if (c[a][b] - c[b][a]).abs() > tol {
                    return Err(format!(
                        "{label}: covariances[{i}] not symmetric at [{a}][{b}]: {} vs {}",
                        fmt(c[a][b]),
                        fmt(c[b][a])
                    ));
                }
            }
        }
        if cholesky(&c).is_none() {
            return Err(format!(
                "{label}: covariances[{i}] is not positive definite"
            ));
        }
        model.covs.push(c);
    }
    let s: f64 = model.weights.iter().sum();
    if (s - 1.0).abs() > 1e-9 {
        return Err(format!("{label}: weights sum to {s:e}, not 1 within 1e-9"));
    }
    Ok(model)
}

/// Mean over `rows` of `ln Σ_k w_k N(x; μ_k, Σ_k)`, by log-sum-exp. Rows
/// shorter than D are an error.
pub fn avg_loglik(m: &Model, rows: &[Vec<f64>]) -> Result<f64, Fail> {
    let d = m.means.first().map_or(0, Vec::len);
    let mut comps = Vec::with_capacity(m.weights.len());
    for (k, ((w, mu), cov)) in m.weights.iter().zip(&m.means).zip(&m.covs).enumerate() {
        let l =
            cholesky(cov).ok_or_else(|| format!("covariances[{k}] is not positive definite"))?;
        let lw = if *w > 0.0 { w.ln() } else { f64::NEG_INFINITY };
        let c = lw - (0..d).map(|i| l[i][i].ln()).sum::<f64>() - 0.5 * d as f64 * LN_2PI;
        comps.push((l, c, mu));
    }
    if rows.is_empty() {
        return Err("no data rows for the log-likelihood".into());
    }
    let mut total = 0.0;
    let mut z = vec![0.0; d];
    let mut lps = Vec::with_capacity(comps.len());
    for (r, x) in rows.iter().enumerate() {
        if x.len() < d {
            return Err(format!(
                "data row {r} has {} values, the model has dimension {d}",
                x.len()
            ));
        }
        lps.clear();
        for (l, c, mu) in &comps {
            let mut q = 0.0;
            for i in 0..d {
                let mut s = x[i] - mu[i];
                for j in 0..i {
                    s -= l[i][j] * z[j];
                }
                z[i] = s / l[i][i];
                q += z[i] * z[i];
            }
            lps.push(c - 0.5 * q);
        }
        let mx = lps.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        total += if mx > f64::NEG_INFINITY {
            mx + lps.iter().map(|v| (v - mx).exp()).sum::<f64>().ln()
        } else {
            mx
        };
    }
    Ok(total / rows.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn model() -> Value {
        json!({"format": "gmm", "version": 1, "weights": [0.25, 0.75],
               "means": [[0.0, 0.0], [1.0, -1.0]],
               "covariances": [[[1.0, 0.0], [0.0, 1.0]], [[2.0, 0.5], [0.5, 1.0]]]})
    }

    #[test]
    fn loglik_of_one_standard_normal_point() {
        let m = validate(
            "m",
            &json!({"format": "gmm", "version": 1, "weights": [1.0],
            "means": [[0.0]], "covariances": [[[1.0]]]}),
            Some(1),
            Some(1),
        )
        .unwrap();
        let ll = avg_loglik(&m, &[vec![0.0], vec![2.0]]).unwrap();
        let want = -0.5 * LN_2PI - 0.5 * 4.0 / 2.0;
        assert!((ll - want).abs() < 1e-14);
    }

    #[test]
    fn two_components_match_a_direct_sum() {
        let m = validate("m", &model(), Some(2), Some(2)).unwrap();
        let x = [0.3, -0.2];
        let n = |mu: [f64; 2], s: [[f64; 2]; 2], w: f64| {
            let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
            let (a, b) = (x[0] - mu[0], x[1] - mu[1]);
            let q = (s[1][1] * a * a - 2.0 * s[0][1] * a * b + s[0][0] * b * b) / det;
            w * (-0.5 * q).exp() / (2.0 * std::f64::consts::PI * det.sqrt())
        };
        let p = n([0.0, 0.0], [[1.0, 0.0], [0.0, 1.0]], 0.25)
            + n([1.0, -1.0], [[2.0, 0.5], [0.5, 1.0]], 0.75);
        let ll = avg_loglik(&m, &[x.to_vec()]).unwrap();
        assert!((ll - p.ln()).abs() < 1e-13);
    }

    #[test]
    fn validation_errors() {
        let mut m = model();
        m["weights"] = json!([0.3, 0.6]);
        assert!(validate("m", &m, None, None).unwrap_err().contains("sum"));
        let mut m = model();
        m["covariances"][1] = json!([[1.0, 2.0], [2.0, 1.0]]);
        assert!(
            validate("m", &m, None, None)
                .unwrap_err()
                .contains("positive definite")
        );
        let mut m = model();
        m["covariances"][0] = json!([[1.0, 0.1], [0.0, 1.0]]);
        assert!(
            validate("m", &m, None, None)
                .unwrap_err()
                .contains("symmetric")
        );
        assert!(
            validate("m", &model(), Some(3), None)
                .unwrap_err()
                .contains("expected 3")
        );
        let mut m = model();
        m["version"] = json!(2);
        assert!(validate("m", &m, None, None).is_err());
    }
}
