//! Stage 5: minimal-intervention gains (eq. 5-7) of the two dynamical systems,
//! and the scalars the stiffness maps show.
//!
//! The covariances and gains are `Matrix4` grids; each sequence (one s column
//! along t, one t row along s) is converted to faer once for riccati and back.

use nalgebra::Matrix4;
use rayon::prelude::*;
use riccati::double_integrator::{GainSettings, min_intervention_gains};
use serde::{Deserialize, Serialize};
use ts_grid::Grid;

use crate::error::Stage;
use crate::{LearnError, LqrSettings, NormKind};

/// Kp and Kv of one dynamical system over the grid (4 x 4, in standardised
/// joint variables theta_x, theta_y, theta_z, dL), and the step of its
/// independent variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainField {
    #[serde(with = "crate::model::matrices")]
    kp: Grid<Matrix4<f64>>,
    #[serde(with = "crate::model::matrices")]
    kv: Grid<Matrix4<f64>>,
    step: f64,
}

impl GainField {
    /// Stiffness Kp at every grid point.
    pub fn kp(&self) -> &Grid<Matrix4<f64>> {
        &self.kp
    }

    /// Damping Kv at every grid point.
    pub fn kv(&self) -> &Grid<Matrix4<f64>> {
        &self.kv
    }

    /// Step of the system's independent variable: seconds along t, arm index along s.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The scalar `kind` of Kp at every grid point.
    pub fn kp_scalar(&self, kind: NormKind) -> Grid<f64> {
        self.kp.map(|k| matrix_scalar(k, kind))
    }

    /// The largest scalar `kind` of Kp (0 for an empty grid).
    pub fn max_kp_scalar(&self, kind: NormKind) -> f64 {
        self.kp
            .iter()
            .map(|k| matrix_scalar(k, kind))
            .fold(0.0, f64::max)
    }

    /// Whether the shape is `shape`, every entry finite and the step positive.
    pub(crate) fn is_consistent(&self, shape: (usize, usize)) -> bool {
        self.kp.shape() == shape
            && self.kv.shape() == shape
            && self.step.is_finite()
            && self.step > 0.0
            && self
                .kp
                .iter()
                .chain(self.kv.iter())
                .all(|m| m.iter().all(|v| v.is_finite()))
    }
}

/// Kp and Kv along one sequence.
type GainSeq = (Vec<Matrix4<f64>>, Vec<Matrix4<f64>>);

/// The gains of one sequence of covariances.
fn sequence(
    sigmas: impl Iterator<Item = Matrix4<f64>>,
    step: f64,
    lqr: &LqrSettings,
) -> Result<GainSeq, riccati::RiccatiError> {
    let mats: Vec<faer::Mat<f64>> = sigmas
        .map(|s| faer::Mat::from_fn(4, 4, |i, j| s[(i, j)]))
        .collect();
    let settings = GainSettings {
        dt: step,
        r: lqr.r,
        horizon: lqr.horizon,
        terminal: lqr.terminal,
    };
    let g = min_intervention_gains(&mats, &settings)?;
    let back = |m: &faer::Mat<f64>| Matrix4::from_fn(|i, j| m[(i, j)]);
    Ok((
        g.kp.iter().map(back).collect(),
        g.kv.iter().map(back).collect(),
    ))
}

fn riccati_error(
    stage: Stage,
    context: String,
) -> impl FnOnce(riccati::RiccatiError) -> LearnError {
    move |source| LearnError::Riccati {
        stage,
        context,
        source,
    }
}

fn grid_error(stage: Stage) -> impl Fn(ts_grid::GridError) -> LearnError {
    move |e| LearnError::NonFinite {
        stage,
        what: format!("gains do not fill the grid: {e}"),
    }
}

/// Time-directed system: for each s, the gains along t with step `dt` seconds.
pub(crate) fn along_t(
    cov: &Grid<Matrix4<f64>>,
    dt: f64,
    lqr: &LqrSettings,
) -> Result<GainField, LearnError> {
    let cols = (0..cov.ns())
        .into_par_iter()
        .map(|j| {
            sequence(cov.col(j).copied(), dt, lqr)
                .map_err(riccati_error(Stage::GainsAlongT, format!("s index {j}")))
        })
        .collect::<Result<Vec<_>, LearnError>>()?;
    let (kp, kv): (Vec<_>, Vec<_>) = cols.into_iter().unzip();
    Ok(GainField {
        kp: Grid::from_cols(kp).map_err(grid_error(Stage::GainsAlongT))?,
        kv: Grid::from_cols(kv).map_err(grid_error(Stage::GainsAlongT))?,
        step: dt,
    })
}

/// Arm-index-directed system: for each t, the gains along s with step `ds`.
pub(crate) fn along_s(
    cov: &Grid<Matrix4<f64>>,
    ds: f64,
    lqr: &LqrSettings,
) -> Result<GainField, LearnError> {
    let rows = (0..cov.nt())
        .into_par_iter()
        .map(|i| {
            sequence(cov.row(i).iter().copied(), ds, lqr)
                .map_err(riccati_error(Stage::GainsAlongS, format!("t index {i}")))
        })
        .collect::<Result<Vec<_>, LearnError>>()?;
    let (kp, kv): (Vec<_>, Vec<_>) = rows.into_iter().unzip();
    Ok(GainField {
        kp: Grid::from_rows(kp).map_err(grid_error(Stage::GainsAlongS))?,
        kv: Grid::from_rows(kv).map_err(grid_error(Stage::GainsAlongS))?,
        step: ds,
    })
}

/// The scalar of a 4 x 4 gain matrix chosen by `kind`.
pub fn matrix_scalar(m: &Matrix4<f64>, kind: NormKind) -> f64 {
    match kind {
        // sqrt of the largest eigenvalue of the Gram matrix MᵀM: the largest
        // singular value to round-off (an eigenvalue solver is backward stable,
        // so the error is ~eps * sigma_max^2 on sigma_max^2), about 1.5x
        // faster than a full 4 x 4 SVD.
        NormKind::Spectral => (m.transpose() * m)
            .symmetric_eigenvalues()
            .max()
            .max(0.0)
            .sqrt(),
        NormKind::Trace => m.trace(),
        NormKind::DetRoot => m.determinant().max(0.0).powf(0.25),
        NormKind::MaxEig => {
            let s = (m + m.transpose()) * 0.5;
            s.symmetric_eigenvalues().max()
        }
    }
}

/// The variability of a GMR covariance `cov` (standardised joint
/// variables) that the scalar `kind` of the stiffness follows, as a
/// standard deviation (standardised units): Kp grows with Q = Σ̂⁻¹, so
///
/// * `spectral`, `max-eig`: the square root of the *smallest* eigenvalue
///   of Σ̂ (the stiffest direction sets the largest singular value);
/// * `trace`: the harmonic mean of the eigenvalues, `sqrt(4 / Σ 1/λ_i)`
///   (the trace of Q);
/// * `det`: the geometric mean of the standard deviations, `(Π λ_i)^(1/8)`.
///
/// Eigenvalues are floored at 0; never NaN for a finite `cov`.
pub fn variability(cov: &Matrix4<f64>, kind: NormKind) -> f64 {
    let sym = (cov + cov.transpose()) * 0.5;
    let ev = sym.symmetric_eigenvalues().map(|l| l.max(0.0));
    match kind {
        NormKind::Spectral | NormKind::MaxEig => ev.min().sqrt(),
        NormKind::Trace => {
            let inv: f64 = ev.iter().map(|&l| 1.0 / l).sum();
            if inv.is_finite() && inv > 0.0 {
                (4.0 / inv).sqrt()
            } else {
                0.0
            }
        }
        NormKind::DetRoot => ev.iter().product::<f64>().powf(0.125),
    }
}

/// Mean of `values` over the window `t in [t0, t1]`, `s in [s0, s1]` of the
/// grid with axes `grid_t`, `grid_s` (ends included, with 1e-12 slack);
/// `None` when the window holds no grid point.
pub fn window_mean(
    values: &Grid<f64>,
    grid_t: &[f64],
    grid_s: &[f64],
    t: (f64, f64),
    s: (f64, f64),
) -> Option<f64> {
    let mut sum = 0.0;
    let mut n = 0usize;
    for (i, &ti) in grid_t.iter().enumerate() {
        if ti < t.0 - 1e-12 || ti > t.1 + 1e-12 {
            continue;
        }
        for (j, &sj) in grid_s.iter().enumerate() {
            if sj < s.0 - 1e-12 || sj > s.1 + 1e-12 {
                continue;
            }
            if let Some(v) = values.get(i, j) {
                sum += v;
                n += 1;
            }
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// Ratio of the mean over (t >= 0.8, s in `s`) to the mean over
/// (t <= explore_end, s in `s`); `None` when a window is empty or the
/// exploration mean is zero.
pub fn contrast(
    values: &Grid<f64>,
    grid_t: &[f64],
    grid_s: &[f64],
    explore_end: f64,
    s: (f64, f64),
) -> Option<f64> {
    let fin = window_mean(values, grid_t, grid_s, (0.8, 1.0), s)?;
    let exp = window_mean(values, grid_t, grid_s, (0.0, explore_end), s)?;
    (exp > 0.0).then(|| fin / exp)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector4;
    use riccati::double_integrator::{Horizon, Terminal};

    fn diag(d: [f64; 4]) -> Matrix4<f64> {
        Matrix4::from_diagonal(&Vector4::from(d))
    }

    fn lqr(r: f64, horizon: Horizon, terminal: Terminal) -> LqrSettings {
        LqrSettings {
            horizon,
            r,
            terminal,
        }
    }

    #[test]
    fn scalars_of_a_diagonal_matrix() {
        let m = diag([1.0, 4.0, 9.0, 16.0]);
        assert!((matrix_scalar(&m, NormKind::Spectral) - 16.0).abs() < 1e-12);
        assert!((matrix_scalar(&m, NormKind::Trace) - 30.0).abs() < 1e-12);
        assert!((matrix_scalar(&m, NormKind::DetRoot) - 576f64.powf(0.25)).abs() < 1e-9);
        assert!((matrix_scalar(&m, NormKind::MaxEig) - 16.0).abs() < 1e-12);
    }

    proptest::proptest! {
        /// The spectral norm is the largest singular value (nalgebra's SVD) to
        /// round-off, for gains of any shape and scale, non-normal included.
        #[test]
        fn spectral_norm_is_the_largest_singular_value(
            entries in proptest::collection::vec(-1.0f64..1.0, 16),
            exp in -6i32..6,
        ) {
            let m = Matrix4::from_column_slice(&entries) * 10f64.powi(exp);
            let svd = m.singular_values().max();
            let ours = matrix_scalar(&m, NormKind::Spectral);
            proptest::prop_assert!((ours - svd).abs() <= 1e-12 * svd.max(1e-300), "{ours} vs {svd}");
        }
    }

    #[test]
    fn infinite_horizon_matches_closed_form() {
        // Sigma = diag(var): Kp = sqrt(1 / (r var)), Kv = sqrt(2 Kp).
        let var = [0.5, 0.1, 2.0, 0.01];
        let r = 1e-2;
        let cov = Grid::from_fn(2, 1, |_, _| diag(var));
        for terminal in [Terminal::Zero, Terminal::Stationary] {
            let g = along_t(&cov, 0.01, &lqr(r, Horizon::Infinite, terminal)).unwrap();
            for (i, v) in var.iter().enumerate() {
                let kp = (1.0 / (r * v)).sqrt();
                assert!((g.kp().at(0, 0)[(i, i)] - kp).abs() < 1e-9 * kp);
                assert!((g.kv().at(1, 0)[(i, i)] - (2.0 * kp).sqrt()).abs() < 1e-9 * kp);
            }
        }
    }

    #[test]
    fn finite_horizon_is_stiffer_where_variance_is_small() {
        let nt = 60;
        let cov = Grid::from_fn(nt, 1, |i, _| diag([if i < 30 { 1.0 } else { 0.01 }; 4]));
        let zero = along_t(
            &cov,
            0.05,
            &lqr(1e-3, Horizon::FiniteDiscrete, Terminal::Zero),
        )
        .unwrap();
        let n: Vec<f64> = zero.kp_scalar(NormKind::Spectral).col(0).copied().collect();
        assert!(n[45] > 3.0 * n[10], "{} vs {}", n[45], n[10]);
        assert_eq!(
            n[nt - 1],
            0.0,
            "zero terminal cost: no gain at the last step"
        );
        // The stationary terminal cost keeps the final phase's stiffness to the end.
        let stat = along_t(
            &cov,
            0.05,
            &lqr(1e-3, Horizon::FiniteDiscrete, Terminal::Stationary),
        )
        .unwrap();
        let m: Vec<f64> = stat.kp_scalar(NormKind::Spectral).col(0).copied().collect();
        assert!(
            (m[nt - 1] - m[45]).abs() < 1e-6 * m[45],
            "{} vs {}",
            m[nt - 1],
            m[45]
        );
    }

    #[test]
    fn both_directions_see_the_same_covariances() {
        // A grid whose covariance depends on s only: along t every column is
        // constant, along s every row is the same sequence.
        let cov = Grid::from_fn(5, 4, |_, j| diag([1.0 + j as f64; 4]));
        let l = lqr(1e-2, Horizon::FiniteDiscrete, Terminal::Stationary);
        let t = along_t(&cov, 0.1, &l).unwrap();
        let s = along_s(&cov, 1.0 / 3.0, &l).unwrap();
        assert_eq!((t.kp().shape(), s.kp().shape()), ((5, 4), (5, 4)));
        for j in 0..4 {
            let first = t.kp().at(0, j);
            assert!(
                t.kp()
                    .col(j)
                    .all(|k| (k - first).norm() < 1e-8 * first.norm())
            );
        }
        for i in 1..5 {
            assert_eq!(s.kp().row(i), s.kp().row(0));
        }
        assert!(t.is_consistent((5, 4)) && !t.is_consistent((4, 5)));
    }

    #[test]
    fn contrast_of_a_step() {
        let grid_t: Vec<f64> = (0..11).map(|i| i as f64 / 10.0).collect();
        let grid_s = vec![0.25, 0.75];
        let v = Grid::from_fn(11, 2, |i, j| match (grid_t[i] >= 0.8, j) {
            (_, 0) => 1.0,
            (true, _) => 6.0,
            (false, _) => 2.0,
        });
        assert!((contrast(&v, &grid_t, &grid_s, 0.45, (0.5, 1.0)).unwrap() - 3.0).abs() < 1e-12);
        assert!((contrast(&v, &grid_t, &grid_s, 0.45, (0.0, 0.5)).unwrap() - 1.0).abs() < 1e-12);
        assert!(contrast(&v, &grid_t, &grid_s, 0.45, (2.0, 3.0)).is_none());
    }
}
