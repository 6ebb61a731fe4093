//! Stage 4: GMR on (t, s) over the grid: the mean joint variables and their
//! 4 x 4 covariance (moment-matched conditional of eq. 1-4) everywhere.

use gmm_em::GaussianMixture;
use nalgebra::{Matrix4, Vector4};
use ts_grid::Grid;

use crate::error::Stage;
use crate::{LearnError, Standardisation};

/// GMR over the grid, in standardised joint variables.
pub(crate) struct Regressed {
    pub mean: Grid<Vector4<f64>>,
    pub cov: Grid<Matrix4<f64>>,
}

/// Conditions the fitted mixture on (t, s) once and predicts at every grid point.
pub(crate) fn regress(
    gmm: &GaussianMixture,
    std: &Standardisation,
    grid_t: &[f64],
    grid_s: &[f64],
) -> Result<Regressed, LearnError> {
    let (c, sc) = (std.centre(), std.scale());
    let mut q = Vec::with_capacity(grid_t.len() * grid_s.len() * 2);
    for &t in grid_t {
        for &s in grid_s {
            q.push((t - c[0]) / sc[0]);
            q.push((s - c[1]) / sc[1]);
        }
    }
    let gmr_error = |context: &str| {
        let context = context.to_string();
        move |source| LearnError::Gmr {
            stage: Stage::Gmr,
            context,
            source,
        }
    };
    let cond = gmr::Conditioner::new(gmm, &[0, 1]).map_err(gmr_error("conditioning on (t, s)"))?;
    let p = cond
        .predict_batch(&q)
        .map_err(gmr_error("prediction on the grid"))?;
    if let Some(i) = p.means.iter().chain(&p.covs).position(|v| !v.is_finite()) {
        return Err(LearnError::NonFinite {
            stage: Stage::Gmr,
            what: format!("non-finite prediction (entry {i})"),
        });
    }
    let (nt, ns) = (grid_t.len(), grid_s.len());
    let grid_error = |e: ts_grid::GridError| LearnError::NonFinite {
        stage: Stage::Gmr,
        what: format!("prediction does not fill the grid: {e}"),
    };
    let mean = Grid::new(
        nt,
        ns,
        p.means
            .chunks_exact(4)
            .map(Vector4::from_column_slice)
            .collect(),
    )
    .map_err(grid_error)?;
    let cov = Grid::new(
        nt,
        ns,
        p.covs
            .chunks_exact(16)
            .map(Matrix4::from_row_slice)
            .collect(),
    )
    .map_err(grid_error)?;
    Ok(Regressed { mean, cov })
}
