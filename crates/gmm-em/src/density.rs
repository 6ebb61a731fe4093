//! Densities of a mixture: one point, a batch, the average log-likelihood,
//! responsibilities and BIC.

use faer::{Mat, MatRef};

use crate::kernel::{self, Blocked, Prepared};
use crate::{GaussianMixture, GmmError};

/// Number of free parameters of a K-component full-covariance mixture in D
/// dimensions: p = (K - 1) + K D + K D (D + 1) / 2.
pub fn n_parameters(k: usize, d: usize) -> usize {
    k.saturating_sub(1) + k * d + k * d * (d + 1) / 2
}

/// Bayesian information criterion from an average log-likelihood over `n`
/// rows: -2 N ℓ̄ + p ln N with p from [`n_parameters`].
pub fn bic(avg_log_likelihood: f64, n: usize, k: usize, d: usize) -> f64 {
    let nf = n as f64;
    -2.0 * nf * avg_log_likelihood + n_parameters(k, d) as f64 * nf.ln()
}

impl GaussianMixture {
    fn check_data(&self, data: MatRef<'_, f64>) -> Result<Blocked, GmmError> {
        if data.ncols() != self.dim() {
            return Err(GmmError::DimensionMismatch {
                what: "data columns".into(),
                expected: self.dim(),
                got: data.ncols(),
            });
        }
        Blocked::new(data)
    }

    /// ln p(x) = ln Σ_k π_k N(x | μ_k, Σ_k) of one point (length D), computed
    /// in log space through the Cholesky factors (never underflows to -inf
    /// for points far from every component).
    pub fn log_density(&self, x: &[f64]) -> Result<f64, GmmError> {
        let d = self.dim();
        if x.len() != d {
            return Err(GmmError::DimensionMismatch {
                what: "point".into(),
                expected: d,
                got: x.len(),
            });
        }
        let data = MatRef::from_row_major_slice(x, 1, d);
        Ok(self
            .log_density_batch(data)?
            .first()
            .copied()
            .unwrap_or(f64::NAN))
    }

    /// ln p(x_n) for every row of `data` (N x D). Runs on the current rayon
    /// thread pool. Errors on a wrong number of columns or a non-finite value.
    pub fn log_density_batch(&self, data: MatRef<'_, f64>) -> Result<Vec<f64>, GmmError> {
        let blocked = self.check_data(data)?;
        Ok(kernel::log_densities(&Prepared::new(self), &blocked, false))
    }

    /// Mean of ln p(x_n) over the rows of `data`. An empty table is an error.
    pub fn avg_log_likelihood(&self, data: MatRef<'_, f64>) -> Result<f64, GmmError> {
        if data.nrows() == 0 {
            return Err(GmmError::InvalidData("no rows".into()));
        }
        let blocked = self.check_data(data)?;
        let total = kernel::total_log_likelihood(&Prepared::new(self), &blocked, false);
        Ok(total / data.nrows() as f64)
    }

    /// BIC of the model on `data`: -2 N ℓ̄ + p ln N.
    pub fn bic(&self, data: MatRef<'_, f64>) -> Result<f64, GmmError> {
        let ll = self.avg_log_likelihood(data)?;
        Ok(bic(ll, data.nrows(), self.n_components(), self.dim()))
    }

    /// Number of free parameters, see [`n_parameters`].
    pub fn n_parameters(&self) -> usize {
        n_parameters(self.n_components(), self.dim())
    }

    /// Posterior probabilities h_{n,k} (N x K, rows sum to 1), the E-step of
    /// the GMM (docs/method.md), by log-sum-exp.
    pub fn responsibilities(&self, data: MatRef<'_, f64>) -> Result<Mat<f64>, GmmError> {
        let blocked = self.check_data(data)?;
        Ok(kernel::responsibilities(
            &Prepared::new(self),
            &blocked,
            false,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::BLOCK;
    use faer::mat;

    fn naive_log_density(m: &GaussianMixture, x: &[f64]) -> f64 {
        let d = m.dim();
        let mut total = 0.0;
        for k in 0..m.n_components() {
            let cov = m.covariance(k);
            let inv = cov.to_owned().llt(faer::Side::Lower).unwrap();
            let diff = Mat::from_fn(d, 1, |i, _| x[i] - m.mean(k)[i]);
            let sol = faer::linalg::solvers::Solve::solve(&inv, &diff);
            let q: f64 = (0..d).map(|i| diff[(i, 0)] * sol[(i, 0)]).sum();
            let det = cov.to_owned().determinant();
            total += m.weights()[k] * (-0.5 * q).exp()
                / ((2.0 * std::f64::consts::PI).powf(d as f64 / 2.0) * det.sqrt());
        }
        total.ln()
    }

    fn two_d() -> GaussianMixture {
        GaussianMixture::new(
            vec![0.3, 0.7],
            vec![vec![0.0, 1.0], vec![2.0, -1.0]],
            vec![mat![[1.0, 0.3], [0.3, 0.5]], mat![[2.0, -0.4], [-0.4, 1.0]]],
        )
        .unwrap()
    }

    #[test]
    fn matches_naive_formula() {
        let m = two_d();
        for x in [[0.0, 0.0], [1.0, 2.0], [-3.0, 0.5], [2.0, -1.0]] {
            let a = m.log_density(&x).unwrap();
            let b = naive_log_density(&m, &x);
            assert!((a - b).abs() < 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
    }

    #[test]
    fn far_points_stay_finite() {
        let m = two_d();
        let lp = m.log_density(&[1e6, -1e6]).unwrap();
        assert!(lp.is_finite() && lp < -1e11);
    }

    #[test]
    fn batch_and_average_agree_with_points_across_block_edges() {
        let m = two_d();
        let n = 3 * BLOCK + 5;
        let data = Mat::from_fn(n, 2, |i, j| (i as f64 * 0.37 + j as f64).sin() * 3.0);
        let batch = m.log_density_batch(data.as_ref()).unwrap();
        assert_eq!(batch.len(), n);
        for i in [0, BLOCK - 1, BLOCK, n - 1] {
            let p = m.log_density(&[data[(i, 0)], data[(i, 1)]]).unwrap();
            assert!((p - batch[i]).abs() < 1e-13 * p.abs().max(1.0));
        }
        let avg = m.avg_log_likelihood(data.as_ref()).unwrap();
        let mean = batch.iter().sum::<f64>() / n as f64;
        assert!((avg - mean).abs() < 1e-12 * mean.abs());
        let r = m.responsibilities(data.as_ref()).unwrap();
        for i in 0..n {
            assert!((r[(i, 0)] + r[(i, 1)] - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn errors_on_bad_data() {
        let m = two_d();
        assert!(m.log_density(&[1.0]).is_err());
        assert!(m.log_density(&[f64::NAN, 1.0]).is_err());
        assert!(
            m.avg_log_likelihood(Mat::<f64>::zeros(0, 2).as_ref())
                .is_err()
        );
        assert!(
            m.avg_log_likelihood(Mat::<f64>::zeros(3, 3).as_ref())
                .is_err()
        );
    }

    #[test]
    fn bic_formula() {
        assert_eq!(n_parameters(3, 2), 2 + 6 + 9);
        let b = bic(-1.5, 100, 3, 2);
        assert!((b - (300.0 + 17.0 * 100f64.ln())).abs() < 1e-9);
    }
}
