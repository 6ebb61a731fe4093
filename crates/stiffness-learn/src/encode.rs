//! Stage 3: rows [t, s, theta_x, theta_y, theta_z, dL] of all demos on the
//! training grid, standardised column by column, encoded by a GMM (EM with the
//! deterministic time-based initialisation).

use serde::{Deserialize, Serialize};

use crate::LearnError;
use crate::backend::{self, MixtureParams};

/// Column names of the GMM's space.
pub const COLUMNS: [&str; 6] = ["t", "s", "theta_x", "theta_y", "theta_z", "dl"];

/// Per-column centre and scale: standardised = (x - centre) / scale.
///
/// The scale is the column's standard deviation over all rows; a column whose
/// standard deviation is zero (or below 1e-12 of its magnitude) keeps scale 1,
/// so that it stays a constant rather than a division by zero.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Standardisation {
    /// Column means.
    pub centre: Vec<f64>,
    /// Column standard deviations (1 for a constant column).
    pub scale: Vec<f64>,
}

impl Standardisation {
    /// From row-major `n x d` data.
    pub fn from_rows(data: &[f64], d: usize) -> Self {
        let n = data.len().checked_div(d).unwrap_or(0);
        let mut centre = vec![0.0; d];
        let mut scale = vec![1.0; d];
        if n == 0 {
            return Self { centre, scale };
        }
        for (j, c) in centre.iter_mut().enumerate() {
            *c = (0..n).map(|i| data[i * d + j]).sum::<f64>() / n as f64;
        }
        for (j, s) in scale.iter_mut().enumerate() {
            let var = (0..n)
                .map(|i| (data[i * d + j] - centre[j]).powi(2))
                .sum::<f64>()
                / n as f64;
            let sd = var.sqrt();
            let mag = centre[j].abs().max(1e-300);
            if sd.is_finite() && sd > 1e-12 * mag && sd > 1e-300 {
                *s = sd;
            }
        }
        Self { centre, scale }
    }

    /// Standardises row-major data in place.
    pub fn apply(&self, data: &mut [f64]) {
        let d = self.centre.len();
        for row in data.chunks_exact_mut(d.max(1)) {
            for (j, x) in row.iter_mut().enumerate() {
                *x = (*x - self.centre[j]) / self.scale[j];
            }
        }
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
    pub gmm: MixtureParams,
    pub iterations: usize,
    pub converged: bool,
    pub avg_log_likelihood: f64,
}

/// Builds the rows, standardises them and fits the mixture.
pub(crate) fn encode(
    mut rows: Vec<f64>,
    components: usize,
    max_iter: usize,
    tol: f64,
    reg: f64,
    seed: u64,
) -> Result<Encoded, LearnError> {
    let d = COLUMNS.len();
    let n = rows.len() / d;
    let std = Standardisation::from_rows(&rows, d);
    std.apply(&mut rows);
    let fit = backend::fit_gmm(&rows, n, d, components, max_iter, tol, reg, seed)?;
    Ok(Encoded {
        std,
        gmm: fit.model,
        iterations: fit.iterations,
        converged: fit.converged,
        avg_log_likelihood: fit.avg_log_likelihood,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standardised_columns_have_zero_mean_unit_std() {
        let mut data: Vec<f64> = (0..50)
            .flat_map(|i| [i as f64, 3.0, 1e-3 * (i as f64).sin()])
            .collect();
        let s = Standardisation::from_rows(&data, 3);
        assert_eq!(s.scale[1], 1.0, "a constant column keeps scale 1");
        s.apply(&mut data);
        for j in [0, 2] {
            let col: Vec<f64> = data.chunks(3).map(|r| r[j]).collect();
            let m = col.iter().sum::<f64>() / 50.0;
            let v = col.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / 50.0;
            assert!(m.abs() < 1e-12 && (v - 1.0).abs() < 1e-12);
        }
        assert!(data.chunks(3).all(|r| r[1] == 0.0));
    }

    #[test]
    fn component_cap() {
        assert_eq!(effective_components(25, 100_000, 100), 25);
        assert_eq!(effective_components(25, 600, 100), 10);
        assert_eq!(effective_components(25, 10, 100), 1);
        assert_eq!(effective_components(80, 100_000, 100), 50);
    }
}
