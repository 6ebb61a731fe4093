//! Drawing samples from a mixture, and marginal mixtures on some dimensions.

use faer::Mat;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;

use crate::{GaussianMixture, GmmError};

impl GaussianMixture {
    /// Draws `n` rows (N x D): a component by its weight, then μ_k + L_k e
    /// with e standard normal.
    pub fn sample<R: Rng + ?Sized>(&self, n: usize, rng: &mut R) -> Mat<f64> {
        self.sample_labelled(n, rng).0
    }

    /// [`GaussianMixture::sample`] that also returns, for every row, the
    /// component it was drawn from (the same rows for the same generator).
    pub fn sample_labelled<R: Rng + ?Sized>(
        &self,
        n: usize,
        rng: &mut R,
    ) -> (Mat<f64>, Vec<usize>) {
        let (k, d) = (self.n_components(), self.dim());
        let mut out = Mat::<f64>::zeros(n, d);
        let mut labels = Vec::with_capacity(n);
        let mut e = vec![0.0; d];
        for r in 0..n {
            let u: f64 = rng.random();
            let mut acc = 0.0;
            let mut c = k - 1;
            for (i, w) in self.weights().iter().enumerate() {
                acc += w;
                if u < acc && *w > 0.0 {
                    c = i;
                    break;
                }
            }
            for v in e.iter_mut() {
                *v = rng.sample(StandardNormal);
            }
            labels.push(c);
            let l = self.cholesky_lower(c);
            let mu = self.mean(c);
            for i in 0..d {
                let mut v = mu[i];
                for (j, ej) in e.iter().enumerate().take(i + 1) {
                    v += l[(i, j)] * ej;
                }
                out[(r, i)] = v;
            }
        }
        (out, labels)
    }

    /// [`GaussianMixture::sample`] with a `StdRng` seeded by `seed`: the same
    /// seed gives the same rows.
    pub fn sample_seeded(&self, n: usize, seed: u64) -> Mat<f64> {
        self.sample(n, &mut StdRng::seed_from_u64(seed))
    }

    /// The marginal mixture on `dims` (zero-based, distinct, in the order
    /// given): same weights, the means' and covariances' sub-blocks.
    pub fn marginal(&self, dims: &[usize]) -> Result<GaussianMixture, GmmError> {
        let d = self.dim();
        if dims.is_empty() {
            return Err(GmmError::InvalidConfig(
                "a marginal needs at least one dimension".into(),
            ));
        }
        for (i, &a) in dims.iter().enumerate() {
            if a >= d {
                return Err(GmmError::InvalidConfig(format!(
                    "dimension {a} out of range for a {d}-dimensional model"
                )));
            }
            if dims[..i].contains(&a) {
                return Err(GmmError::InvalidConfig(format!(
                    "dimension {a} listed twice"
                )));
            }
        }
        let means = self
            .means()
            .iter()
            .map(|m| dims.iter().map(|&a| m[a]).collect())
            .collect();
        let covs = self
            .covariances()
            .iter()
            .map(|c| Mat::from_fn(dims.len(), dims.len(), |i, j| c[(dims[i], dims[j])]))
            .collect();
        GaussianMixture::new(self.weights().to_vec(), means, covs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    fn model() -> GaussianMixture {
        GaussianMixture::new(
            vec![0.2, 0.8],
            vec![vec![-5.0, 0.0, 1.0], vec![5.0, 2.0, -1.0]],
            vec![
                mat![[1.0, 0.5, 0.0], [0.5, 2.0, 0.3], [0.0, 0.3, 0.5]],
                mat![[0.5, 0.0, 0.1], [0.0, 1.0, 0.0], [0.1, 0.0, 3.0]],
            ],
        )
        .unwrap()
    }

    #[test]
    fn samples_have_the_mixture_moments() {
        let m = model();
        let n = 200_000;
        let x = m.sample_seeded(n, 7);
        assert_eq!(x, m.sample_seeded(n, 7));
        let share = (0..n).filter(|&r| x[(r, 0)] < 0.0).count() as f64 / n as f64;
        assert!((share - 0.2).abs() < 0.005, "{share}");
        let mean1 = (0..n).map(|r| x[(r, 1)]).sum::<f64>() / n as f64;
        assert!((mean1 - 1.6).abs() < 0.02, "{mean1}");
        // Covariance of dims 0 and 1 within component 0.
        let rows: Vec<usize> = (0..n).filter(|&r| x[(r, 0)] < 0.0).collect();
        let nn = rows.len() as f64;
        let m0 = rows.iter().map(|&r| x[(r, 0)]).sum::<f64>() / nn;
        let m1 = rows.iter().map(|&r| x[(r, 1)]).sum::<f64>() / nn;
        let c01 = rows
            .iter()
            .map(|&r| (x[(r, 0)] - m0) * (x[(r, 1)] - m1))
            .sum::<f64>()
            / nn;
        assert!((c01 - 0.5).abs() < 0.03, "{c01}");
    }

    #[test]
    fn marginal_picks_blocks() {
        let m = model();
        let g = m.marginal(&[2, 0]).unwrap();
        assert_eq!(g.dim(), 2);
        assert_eq!(g.mean(1), &[-1.0, 5.0]);
        assert_eq!(g.covariance(1)[(0, 1)], 0.1);
        assert_eq!(g.covariance(0)[(0, 0)], 0.5);
        assert!(m.marginal(&[]).is_err());
        assert!(m.marginal(&[3]).is_err());
        assert!(m.marginal(&[1, 1]).is_err());
    }
}
