//! The Gaussian mixture model itself: parameters, validation, cached Cholesky factors.

use faer::{Mat, MatRef, Side};

use crate::GmmError;

/// Relative tolerance for the symmetry check of a covariance matrix.
pub const SYMMETRY_RTOL: f64 = 1e-9;
/// Tolerance on the sum of the weights.
pub const WEIGHT_SUM_TOL: f64 = 1e-9;

/// A K-component, full-covariance Gaussian mixture in D dimensions.
///
/// Built only through [`GaussianMixture::new`], which validates every
/// parameter, so a value of this type always has K >= 1, equal dimensions,
/// finite numbers, weights >= 0 summing to 1 and symmetric positive definite
/// covariances. The lower Cholesky factor of every covariance and the log
/// normaliser `ln w_k - ½ ln|Σ_k| - (D/2) ln 2π` are cached.
#[derive(Debug, Clone)]
pub struct GaussianMixture {
    weights: Vec<f64>,
    means: Vec<Vec<f64>>,
    covariances: Vec<Mat<f64>>,
    chol: Vec<Mat<f64>>,
    log_norm: Vec<f64>,
}

impl GaussianMixture {
    /// Builds and validates a mixture from weights (K), means (K x D) and
    /// covariances (K matrices D x D).
    pub fn new(
        weights: Vec<f64>,
        means: Vec<Vec<f64>>,
        covariances: Vec<Mat<f64>>,
    ) -> Result<Self, GmmError> {
        let k = weights.len();
        if k == 0 {
            return Err(GmmError::NoComponents);
        }
        if means.len() != k {
            return Err(GmmError::DimensionMismatch {
                what: "number of means".into(),
                expected: k,
                got: means.len(),
            });
        }
        if covariances.len() != k {
            return Err(GmmError::DimensionMismatch {
                what: "number of covariances".into(),
                expected: k,
                got: covariances.len(),
            });
        }
        let d = means[0].len();
        if d == 0 {
            return Err(GmmError::DimensionMismatch {
                what: "dimension of means[0]".into(),
                expected: 1,
                got: 0,
            });
        }
        for (i, w) in weights.iter().enumerate() {
            if !w.is_finite() {
                return Err(GmmError::NonFinite {
                    what: format!("weights[{i}]"),
                    value: *w,
                });
            }
            if *w < 0.0 {
                return Err(GmmError::InvalidWeights(format!(
                    "weights[{i}] = {w} is negative"
                )));
            }
        }
        let sum: f64 = weights.iter().sum();
        if (sum - 1.0).abs() > WEIGHT_SUM_TOL {
            return Err(GmmError::InvalidWeights(format!(
                "weights sum to {sum}, not 1 within {WEIGHT_SUM_TOL}"
            )));
        }
        for (i, m) in means.iter().enumerate() {
            if m.len() != d {
                return Err(GmmError::DimensionMismatch {
                    what: format!("dimension of means[{i}]"),
                    expected: d,
                    got: m.len(),
                });
            }
            if let Some((j, v)) = m.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(GmmError::NonFinite {
                    what: format!("means[{i}][{j}]"),
                    value: *v,
                });
            }
        }
        let mut chol = Vec::with_capacity(k);
        let mut log_norm = Vec::with_capacity(k);
        let half_d_log_2pi = 0.5 * d as f64 * (2.0 * std::f64::consts::PI).ln();
        for (c, cov) in covariances.iter().enumerate() {
            if cov.nrows() != d || cov.ncols() != d {
                return Err(GmmError::DimensionMismatch {
                    what: format!("covariances[{c}] (rows and columns)"),
                    expected: d,
                    got: if cov.nrows() != d {
                        cov.nrows()
                    } else {
                        cov.ncols()
                    },
                });
            }
            check_symmetric(c, cov.as_ref())?;
            let l = cholesky_lower(cov.as_ref())
                .ok_or(GmmError::NotPositiveDefinite { component: c })?;
            let log_det: f64 = 2.0 * (0..d).map(|i| l[(i, i)].ln()).sum::<f64>();
            let lw = if weights[c] > 0.0 {
                weights[c].ln()
            } else {
                f64::NEG_INFINITY
            };
            log_norm.push(lw - 0.5 * log_det - half_d_log_2pi);
            chol.push(l);
        }
        Ok(Self {
            weights,
            means,
            covariances,
            chol,
            log_norm,
        })
    }

    /// Number of components K.
    pub fn n_components(&self) -> usize {
        self.weights.len()
    }

    /// Dimension D of the space.
    pub fn dim(&self) -> usize {
        self.means[0].len()
    }

    /// Mixing weights π_k (sum to 1).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Mean μ_k of component `k` (length D). Panics if `k >= K`, like slice indexing.
    pub fn mean(&self, k: usize) -> &[f64] {
        &self.means[k]
    }

    /// All means, K vectors of length D.
    pub fn means(&self) -> &[Vec<f64>] {
        &self.means
    }

    /// Covariance Σ_k of component `k` (D x D).
    pub fn covariance(&self, k: usize) -> MatRef<'_, f64> {
        self.covariances[k].as_ref()
    }

    /// All covariances.
    pub fn covariances(&self) -> &[Mat<f64>] {
        &self.covariances
    }

    /// Lower Cholesky factor L_k of Σ_k (Σ_k = L_k L_kᵀ).
    pub fn cholesky_lower(&self, k: usize) -> MatRef<'_, f64> {
        self.chol[k].as_ref()
    }

    /// `ln π_k - ½ ln|Σ_k| - (D/2) ln 2π` for component `k`.
    pub fn log_normaliser(&self, k: usize) -> f64 {
        self.log_norm[k]
    }
}

fn check_symmetric(component: usize, a: MatRef<'_, f64>) -> Result<(), GmmError> {
    let d = a.nrows();
    for i in 0..d {
        for j in 0..d {
            let v = a[(i, j)];
            if !v.is_finite() {
                return Err(GmmError::NonFinite {
                    what: format!("covariances[{component}][{i}][{j}]"),
                    value: v,
                });
            }
        }
    }
    for i in 0..d {
        for j in 0..i {
            let (x, y) = (a[(i, j)], a[(j, i)]);
            let scale = (a[(i, i)] * a[(j, j)]).abs().sqrt();
            if (x - y).abs() > SYMMETRY_RTOL * scale + 1e-300 {
                return Err(GmmError::NotSymmetric {
                    component,
                    row: i,
                    col: j,
                    a: x,
                    b: y,
                });
            }
        }
    }
    Ok(())
}

/// Lower Cholesky factor of a symmetric matrix (reads the lower triangle), or
/// `None` when it is not positive definite or the factor is not finite.
pub(crate) fn cholesky_lower(a: MatRef<'_, f64>) -> Option<Mat<f64>> {
    let llt = a.llt(Side::Lower).ok()?;
    let l = llt.L();
    let d = l.nrows();
    let mut out = Mat::<f64>::zeros(d, d);
    for j in 0..d {
        for i in j..d {
            let v = l[(i, j)];
            if !v.is_finite() {
                return None;
            }
            out[(i, j)] = v;
        }
        if out[(j, j)].partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
    }
    Some(out)
}
