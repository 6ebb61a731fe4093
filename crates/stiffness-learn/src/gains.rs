//! Stage 5: minimal-intervention gains (eq. 5-7) of the two dynamical systems,
//! and the scalars the stiffness maps show.

use nalgebra::Matrix4;
use rayon::prelude::*;

use crate::backend;
use crate::{HorizonKind, LearnError, NormKind};

/// Kp and Kv of one system over the grid, `[(i_t * ns + j_s)]`, row-major 4 x 4,
/// in standardised joint variables.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct GainMaps {
    pub kp: Vec<[f64; 16]>,
    pub kv: Vec<[f64; 16]>,
}

fn cov16(cov: &[f64], idx: usize) -> [f64; 16] {
    let mut o = [0.0; 16];
    o.copy_from_slice(&cov[idx * 16..idx * 16 + 16]);
    o
}

/// Time-directed system: for each s, the gains along t with step `dt` seconds.
pub(crate) fn along_t(cov: &[f64], nt: usize, ns: usize, dt: f64, r: f64, horizon: HorizonKind) -> Result<GainMaps, LearnError> {
    let cols: Result<Vec<_>, LearnError> = (0..ns)
        .into_par_iter()
        .map(|j| {
            let sig: Vec<[f64; 16]> = (0..nt).map(|i| cov16(cov, i * ns + j)).collect();
            backend::gains(&sig, dt, r, horizon)
                .map_err(|e| LearnError::stage("gains along t", format!("s index {j}: {e}")))
        })
        .collect();
    let cols = cols?;
    let mut kp = vec![[0.0; 16]; nt * ns];
    let mut kv = vec![[0.0; 16]; nt * ns];
    for (j, (p, v)) in cols.into_iter().enumerate() {
        for i in 0..nt {
            kp[i * ns + j] = p[i];
            kv[i * ns + j] = v[i];
        }
    }
    Ok(GainMaps { kp, kv })
}

/// Arm-index-directed system: for each t, the gains along s with step `ds`.
pub(crate) fn along_s(cov: &[f64], nt: usize, ns: usize, ds: f64, r: f64, horizon: HorizonKind) -> Result<GainMaps, LearnError> {
    let rows: Result<Vec<_>, LearnError> = (0..nt)
        .into_par_iter()
        .map(|i| {
            let sig: Vec<[f64; 16]> = (0..ns).map(|j| cov16(cov, i * ns + j)).collect();
            backend::gains(&sig, ds, r, horizon)
                .map_err(|e| LearnError::stage("gains along s", format!("t index {i}: {e}")))
        })
        .collect();
    let mut kp = Vec::with_capacity(nt * ns);
    let mut kv = Vec::with_capacity(nt * ns);
    for (p, v) in rows? {
        kp.extend(p);
        kv.extend(v);
    }
    Ok(GainMaps { kp, kv })
}

/// The scalar of a 4 x 4 gain matrix chosen by `kind`.
pub fn matrix_scalar(m: &[f64; 16], kind: NormKind) -> f64 {
    let a = Matrix4::from_row_slice(m);
    match kind {
        NormKind::Spectral => a.singular_values().max(),
        NormKind::Trace => a.trace(),
        NormKind::DetRoot => a.determinant().max(0.0).powf(0.25),
        NormKind::MaxEig => {
            let s = (a + a.transpose()) * 0.5;
            s.symmetric_eigenvalues().max()
        }
    }
}

/// Mean of `values` (grid `nt x ns`) over the window `t in [t0, t1]`, `s in [s0, s1]`.
pub fn window_mean(values: &[f64], grid_t: &[f64], grid_s: &[f64], t: (f64, f64), s: (f64, f64)) -> Option<f64> {
    let ns = grid_s.len();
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
            if let Some(v) = values.get(i * ns + j) {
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
pub fn contrast(values: &[f64], grid_t: &[f64], grid_s: &[f64], explore_end: f64, s: (f64, f64)) -> Option<f64> {
    let fin = window_mean(values, grid_t, grid_s, (0.8, 1.0), s)?;
    let exp = window_mean(values, grid_t, grid_s, (0.0, explore_end), s)?;
    (exp > 0.0).then(|| fin / exp)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diag(d: [f64; 4]) -> [f64; 16] {
        let mut m = [0.0; 16];
        for i in 0..4 {
            m[i * 5] = d[i];
        }
        m
    }

    #[test]
    fn scalars_of_a_diagonal_matrix() {
        let m = diag([1.0, 4.0, 9.0, 16.0]);
        assert!((matrix_scalar(&m, NormKind::Spectral) - 16.0).abs() < 1e-12);
        assert!((matrix_scalar(&m, NormKind::Trace) - 30.0).abs() < 1e-12);
        assert!((matrix_scalar(&m, NormKind::DetRoot) - 576f64.powf(0.25)).abs() < 1e-9);
        assert!((matrix_scalar(&m, NormKind::MaxEig) - 16.0).abs() < 1e-12);
    }

    #[test]
    fn infinite_horizon_matches_closed_form() {
        // Sigma = diag(var): Kp = sqrt(1 / (r var)), Kv = sqrt(2 Kp).
        let var = [0.5, 0.1, 2.0, 0.01];
        let r = 1e-2;
        let sig = diag(var);
        let cov: Vec<f64> = sig.iter().copied().chain(sig.iter().copied()).collect();
        let g = along_t(&cov, 2, 1, 0.01, r, HorizonKind::Infinite).unwrap();
        for i in 0..4 {
            let kp = (1.0 / (r * var[i])).sqrt();
            assert!((g.kp[0][i * 5] - kp).abs() < 1e-9 * kp);
            assert!((g.kv[0][i * 5] - (2.0 * kp).sqrt()).abs() < 1e-9 * kp);
        }
    }

    #[test]
    fn finite_horizon_is_stiffer_where_variance_is_small() {
        let nt = 60;
        let mut cov = Vec::new();
        for i in 0..nt {
            let v = if i < 30 { 1.0 } else { 0.01 };
            cov.extend(diag([v; 4]));
        }
        let g = along_t(&cov, nt, 1, 0.05, 1e-3, HorizonKind::Finite).unwrap();
        let n: Vec<f64> = g.kp.iter().map(|k| matrix_scalar(k, NormKind::Spectral)).collect();
        assert!(n[45] > 3.0 * n[10], "{} vs {}", n[45], n[10]);
        assert_eq!(n[nt - 1], 0.0, "zero terminal cost: no gain at the last step");
    }

    #[test]
    fn contrast_of_a_step() {
        let grid_t: Vec<f64> = (0..11).map(|i| i as f64 / 10.0).collect();
        let grid_s = vec![0.25, 0.75];
        let v: Vec<f64> = grid_t.iter().flat_map(|&t| if t >= 0.8 { [1.0, 6.0] } else { [1.0, 2.0] }).collect();
        assert!((contrast(&v, &grid_t, &grid_s, 0.45, (0.5, 1.0)).unwrap() - 3.0).abs() < 1e-12);
        assert!((contrast(&v, &grid_t, &grid_s, 0.45, (0.0, 0.5)).unwrap() - 1.0).abs() < 1e-12);
        assert!(contrast(&v, &grid_t, &grid_s, 0.45, (2.0, 3.0)).is_none());
    }
}
