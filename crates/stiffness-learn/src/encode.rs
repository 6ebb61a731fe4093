//! Stage 3: rows [t, s, theta_x, theta_y, theta_z, dL] of all demos on the
//! training grid, standardised column by column, encoded by a GMM (EM, by
//! default from the deterministic time-based initialisation, plus
//! `n_init - 1` k-means++ restarts; the highest log-likelihood is kept).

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

/// Result of stage 3: the kept start's mixture and how EM ran for it, and
/// every start ([`GmmSettings::n_init`]).
pub(crate) struct Encoded {
    pub std: Standardisation,
    pub gmm: gmm_em::GaussianMixture,
    pub iterations: usize,
    pub converged: bool,
    pub avg_log_likelihood: f64,
    /// Average log-likelihood at each iteration's E-step.
    pub history: Vec<f64>,
    /// Every EM start, in the order run (the kept one included).
    pub starts: Vec<StartRun>,
    /// Index of the kept start in `starts`.
    pub kept: usize,
}

/// One EM start: how it began and ended, and its mixture.
pub(crate) struct StartRun {
    pub start: EmStart,
    pub gmm: gmm_em::GaussianMixture,
}

/// One EM start of stage 3 as the summary reports it (`em_starts`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EmStart {
    /// `time` (the deterministic start of [`GmmInit::Time`]), `kmeans`
    /// (k-means++ from `seed`, then k-means) or `bic` (the fit of the
    /// chosen K in the choice of K, warm-started from K + 1).
    pub init: &'static str,
    /// The seed of a k-means++ start (`None`, left out of the summary, for
    /// a deterministic one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Average log-likelihood of the training rows (standardised columns)
    /// under the start's final model.
    pub avg_log_likelihood: f64,
    /// EM iterations.
    pub iterations: usize,
    /// Whether EM met its tolerance.
    pub converged: bool,
    /// The distal contrast of kp_t_norm the start's model gives
    /// (`kp_t_contrast_distal` of the summary had it been kept; left out
    /// when undefined).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp_t_contrast_distal: Option<f64>,
    /// Whether this start's model was kept (the highest log-likelihood;
    /// the first of equals).
    pub kept: bool,
}

/// The seed of the `i`-th k-means++ restart (`i` >= 1): `seed + i`
/// (wrapping), so every start is reproducible on its own.
pub fn restart_seed(seed: u64, i: usize) -> u64 {
    seed.wrapping_add(i as u64)
}

fn gmm_error(rows: usize, k: usize) -> impl FnOnce(gmm_em::GmmError) -> LearnError {
    move |source| LearnError::Gmm {
        stage: Stage::Gmm,
        context: format!("{rows} rows, {k} components"),
        source,
    }
}

/// Adds the restarts of `gmm.n_init` (starts 1.. n_init - 1: k-means++ from
/// [`restart_seed`]) to a first fit, and keeps the start of the highest
/// average log-likelihood, as scikit-learn's `n_init`.
pub(crate) fn with_restarts(
    std: Standardisation,
    x: faer::MatRef<'_, f64>,
    k: usize,
    gmm: &GmmSettings,
    first: (EmStart, gmm_em::FitResult),
) -> Result<Encoded, LearnError> {
    let mut fits = vec![first];
    for i in 1..gmm.n_init.max(1) {
        let seed = restart_seed(gmm.seed, i);
        let cfg = gmm_em::EmConfig {
            init: gmm_em::Init::KMeans,
            n_init: 1,
            seed,
            ..em_config(k, gmm)
        };
        let fit = gmm_em::fit(x, &cfg).map_err(gmm_error(x.nrows(), k))?;
        fits.push((
            EmStart {
                init: "kmeans",
                seed: Some(seed),
                ..EmStart::of(&fit)
            },
            fit,
        ));
    }
    let mut kept = 0;
    for (i, (_, f)) in fits.iter().enumerate() {
        if f.avg_log_likelihood > fits[kept].1.avg_log_likelihood {
            kept = i;
        }
    }
    let mut starts = Vec::with_capacity(fits.len());
    let mut best = None;
    for (i, (mut start, fit)) in fits.into_iter().enumerate() {
        start.kept = i == kept;
        if i == kept {
            best = Some((
                fit.iterations,
                fit.converged,
                fit.avg_log_likelihood,
                fit.history,
            ));
        }
        starts.push(StartRun {
            start,
            gmm: fit.model,
        });
    }
    let (iterations, converged, avg_log_likelihood, history) =
        best.unwrap_or((0, false, f64::NAN, Vec::new()));
    Ok(Encoded {
        std,
        gmm: starts[kept].gmm.clone(),
        iterations,
        converged,
        avg_log_likelihood,
        history,
        starts,
        kept,
    })
}

impl EmStart {
    /// The start of `fit`, not yet labelled (init `time`, no seed, no contrast).
    pub(crate) fn of(fit: &gmm_em::FitResult) -> Self {
        Self {
            init: "time",
            seed: None,
            avg_log_likelihood: fit.avg_log_likelihood,
            iterations: fit.iterations,
            converged: fit.converged,
            kp_t_contrast_distal: None,
            kept: false,
        }
    }

    /// The label of the first start under `gmm`'s initialisation.
    pub(crate) fn first(fit: &gmm_em::FitResult, gmm: &GmmSettings) -> Self {
        match gmm.init {
            GmmInit::Time => Self::of(fit),
            GmmInit::KMeans => Self {
                init: "kmeans",
                seed: Some(gmm.seed),
                ..Self::of(fit)
            },
        }
    }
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

/// The training rows with their mirror images across the borders of the
/// (t, s) square added ([`GmmSettings::boundary_band`]): every row within
/// `band` of t = 0 is repeated at -t, within `band` of t = 1 at 2 - t, and
/// the same along s (corners both ways). The joint variables are kept: an
/// even extension, so the mixture sees data on both sides of every border
/// and its components there are not pulled inwards (which inflates the GMR
/// covariance at the borders and softens the stiffness where the
/// demonstrations hold still). Rows exactly on a border are not repeated.
/// `band <= 0` returns the rows unchanged.
pub(crate) fn with_reflections(mut rows: Vec<Row>, band: f64) -> Vec<Row> {
    if band <= 0.0 {
        return rows;
    }
    let mirror = |v: f64| -> Option<f64> {
        if v > 0.0 && v <= band {
            Some(-v)
        } else if v < 1.0 && v >= 1.0 - band {
            Some(2.0 - v)
        } else {
            None
        }
    };
    let mut extra = Vec::new();
    for r in &rows {
        let (mt, ms) = (mirror(r[0]), mirror(r[1]));
        if let Some(t) = mt {
            extra.push([t, r[1], r[2], r[3], r[4], r[5]]);
        }
        if let Some(s) = ms {
            extra.push([r[0], s, r[2], r[3], r[4], r[5]]);
        }
        if let (Some(t), Some(s)) = (mt, ms) {
            extra.push([t, s, r[2], r[3], r[4], r[5]]);
        }
    }
    rows.extend(extra);
    rows
}

/// The standardisation of the training rows (before any reflection) and
/// the standardised rows the mixture is fitted to (with the reflections of
/// [`GmmSettings::boundary_band`]).
pub(crate) fn prepared(rows: Vec<Row>, gmm: &GmmSettings) -> (Standardisation, Vec<Row>) {
    let std = Standardisation::from_rows(&rows);
    let mut rows = with_reflections(rows, gmm.boundary_band);
    std.apply(&mut rows);
    (std, rows)
}

/// Standardises the rows and fits the mixture with `k` components (the
/// caller caps it with [`effective_components`]).
pub(crate) fn encode(rows: Vec<Row>, k: usize, gmm: &GmmSettings) -> Result<Encoded, LearnError> {
    let (std, rows) = prepared(rows, gmm);
    let x = faer::Mat::from_fn(rows.len(), COLUMNS.len(), |i, j| rows[i][j]);
    let cfg = em_config(k, gmm);
    let fit = gmm_em::fit(x.as_ref(), &cfg).map_err(gmm_error(rows.len(), k))?;
    let first = (EmStart::first(&fit, gmm), fit);
    with_restarts(std, x.as_ref(), k, gmm, first)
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
    fn reflections_mirror_the_border_rows_only() {
        let rows: Vec<Row> = vec![
            [0.0, 0.5, 1.0, 2.0, 3.0, 4.0],
            [0.05, 0.5, 1.0, 2.0, 3.0, 4.0],
            [0.5, 0.5, 1.0, 2.0, 3.0, 4.0],
            [0.97, 0.98, 1.0, 2.0, 3.0, 4.0],
        ];
        assert_eq!(with_reflections(rows.clone(), 0.0), rows);
        let r = with_reflections(rows.clone(), 0.1);
        assert_eq!(&r[..4], &rows[..]);
        let added: Vec<[f64; 2]> = r[4..].iter().map(|x| [x[0], x[1]]).collect();
        assert_eq!(
            added,
            vec![[-0.05, 0.5], [1.03, 0.98], [0.97, 1.02], [1.03, 1.02]]
        );
        assert!(r.iter().all(|x| x[2..] == [1.0, 2.0, 3.0, 4.0]));
    }

    #[test]
    fn component_cap() {
        assert_eq!(effective_components(25, 100_000, 100), 25);
        assert_eq!(effective_components(25, 600, 100), 10);
        assert_eq!(effective_components(25, 10, 100), 1);
        assert_eq!(effective_components(80, 100_000, 100), 50);
    }
}
