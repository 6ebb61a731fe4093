//! Stage 3: rows [t, s, theta_x, theta_y, theta_z, dL] of all demos on the
//! training grid, standardised column by column, encoded by a GMM (EM, by
//! default from the deterministic time-based initialisation).

use serde::{Deserialize, Serialize};

use crate::error::Stage;
use crate::{GmmInit, GmmSettings, LearnError};

/// Column names of the GMM's space.
pub const COLUMNS: [&str; 6] = ["t", "s", "theta_x", "theta_y", "theta_z", "dl"];

/// One training row: t, s, theta_x, theta_y, theta_z, dL.
pub(crate) type Row = [f64; 6];

/// Per-column centre and scale: standardised = (x - centre) / scale.
///
/// The scale is the column's standard deviation over all rows; a column whose
/// standard deviation is zero (or below 1e-12 of its magnitude) keeps scale 1,
/// so that it stays a constant rather than a division by zero.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Standardisation {
    centre: [f64; 6],
    scale: [f64; 6],
}

impl Standardisation {
    /// From the rows (each column's mean and standard deviation).
    pub(crate) fn from_rows(rows: &[Row]) -> Self {
        let n = rows.len();
        let mut centre = [0.0; 6];
        let mut scale = [1.0; 6];
        if n == 0 {
            return Self { centre, scale };
        }
        for (j, c) in centre.iter_mut().enumerate() {
            *c = rows.iter().map(|r| r[j]).sum::<f64>() / n as f64;
        }
        for (j, s) in scale.iter_mut().enumerate() {
            let var = rows.iter().map(|r| (r[j] - centre[j]).powi(2)).sum::<f64>() / n as f64;
            let sd = var.sqrt();
            let mag = centre[j].abs().max(1e-300);
            if sd.is_finite() && sd > 1e-12 * mag && sd > 1e-300 {
                *s = sd;
            }
        }
        Self { centre, scale }
    }

    /// Column means, in [`COLUMNS`] order.
    pub fn centre(&self) -> &[f64; 6] {
        &self.centre
    }

    /// Column standard deviations (1 for a constant column), in [`COLUMNS`] order.
    pub fn scale(&self) -> &[f64; 6] {
        &self.scale
    }

    /// Standardises rows in place.
    pub(crate) fn apply(&self, rows: &mut [Row]) {
        for row in rows {
            for (j, x) in row.iter_mut().enumerate() {
                *x = (*x - self.centre[j]) / self.scale[j];
            }
        }
    }

    /// Whether every number is finite and every scale positive.
    pub(crate) fn is_valid(&self) -> bool {
        self.centre.iter().all(|c| c.is_finite())
            && self.scale.iter().all(|s| s.is_finite() && *s > 0.0)
    }
}

/// The component count actually used: the request capped so that every
/// component has at least 60 rows on average and at most one per two grid
/// times (more would split the grid's own steps), and at least 1.
pub fn effective_components(requested: usize, rows: usize, grid_t: usize) -> usize {
    requested.min(rows / 60).min(grid_t / 2).max(1)
}

/// Result of stage 3.
pub(crate) struct Encoded {
    pub std: Standardisation,
    pub gmm: gmm_em::GaussianMixture,
    pub iterations: usize,
    pub converged: bool,
    pub avg_log_likelihood: f64,
    /// Average log-likelihood at each iteration's E-step.
    pub history: Vec<f64>,
}

/// EM settings of the mixture with `k` components.
pub(crate) fn em_config(k: usize, gmm: &GmmSettings) -> gmm_em::EmConfig {
    gmm_em::EmConfig {
        components: k,
        max_iter: gmm.max_iter,
        tol: gmm.tol,
        reg: gmm.reg,
        init: match gmm.init {
            GmmInit::Time => gmm_em::Init::Time { column: 0 },
            GmmInit::KMeans => gmm_em::Init::KMeans,
        },
        n_init: 1,
        seed: gmm.seed,
    }
}

/// Standardises the rows and fits the mixture with `k` components (the
/// caller caps it with [`effective_components`]).
pub(crate) fn encode(
    mut rows: Vec<Row>,
    k: usize,
    gmm: &GmmSettings,
) -> Result<Encoded, LearnError> {
    let std = Standardisation::from_rows(&rows);
    std.apply(&mut rows);
    let x = faer::Mat::from_fn(rows.len(), COLUMNS.len(), |i, j| rows[i][j]);
    let cfg = em_config(k, gmm);
    let fit = gmm_em::fit(x.as_ref(), &cfg).map_err(|source| LearnError::Gmm {
        stage: Stage::Gmm,
        context: format!("{} rows, {k} components", rows.len()),
        source,
    })?;
    Ok(Encoded {
        std,
        gmm: fit.model,
        iterations: fit.iterations,
        converged: fit.converged,
        avg_log_likelihood: fit.avg_log_likelihood,
        history: fit.history,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standardised_columns_have_zero_mean_unit_std() {
        let mut data: Vec<Row> = (0..50)
            .map(|i| {
                let x = i as f64;
                [x, 3.0, 1e-3 * x.sin(), -x, 2.0 * x, 0.5]
            })
            .collect();
        let s = Standardisation::from_rows(&data);
        assert_eq!(s.scale()[1], 1.0, "a constant column keeps scale 1");
        assert!(s.is_valid());
        s.apply(&mut data);
        for j in [0, 2, 3, 4] {
            let col: Vec<f64> = data.iter().map(|r| r[j]).collect();
            let m = col.iter().sum::<f64>() / 50.0;
            let v = col.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / 50.0;
            assert!(m.abs() < 1e-12 && (v - 1.0).abs() < 1e-12);
        }
        assert!(data.iter().all(|r| r[1] == 0.0 && r[5] == 0.0));
    }

    #[test]
    fn component_cap() {
        assert_eq!(effective_components(25, 100_000, 100), 25);
        assert_eq!(effective_components(25, 600, 100), 10);
        assert_eq!(effective_components(25, 10, 100), 1);
        assert_eq!(effective_components(80, 100_000, 100), 50);
    }
}
