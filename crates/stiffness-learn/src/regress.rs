//! Stage 4: GMR on (t, s) over the grid: the mean joint variables and their
//! 4 x 4 covariance (moment-matched conditional of eq. 1-4) everywhere.

use crate::LearnError;
use crate::backend::{self, MixtureParams};
use crate::encode::Standardisation;

/// GMR over the grid, in standardised joint variables.
pub(crate) struct Regressed {
    /// `mean[(i_t * ns + j_s) * 4 + v]`, standardised.
    pub mean: Vec<f64>,
    /// `cov[(i_t * ns + j_s) * 16 + 4 a + b]`, standardised.
    pub cov: Vec<f64>,
}

/// Conditions the mixture on (t, s) at every grid point.
pub(crate) fn regress(
    gmm: &MixtureParams,
    std: &Standardisation,
    grid_t: &[f64],
    grid_s: &[f64],
) -> Result<Regressed, LearnError> {
    let mut q = Vec::with_capacity(grid_t.len() * grid_s.len() * 2);
    for &t in grid_t {
        for &s in grid_s {
            q.push((t - std.centre[0]) / std.scale[0]);
            q.push((s - std.centre[1]) / std.scale[1]);
        }
    }
    let (mean, cov) = backend::gmr_batch(gmm, &[0, 1], &q)?;
    if let Some(i) = mean.iter().chain(&cov).position(|v| !v.is_finite()) {
        return Err(LearnError::stage("GMR", format!("non-finite prediction (entry {i})")));
    }
    Ok(Regressed { mean, cov })
}
