//! Stage 2: one smooth surface per demo and joint variable over (t, s), sampled
//! on the regular grid, and the fit error in marker space (fit_rmse).

use rayon::prelude::*;

use crate::backend::{self, ChainSpec, Joint};
use crate::prepare::DemoJoints;
use crate::{LearnError, SmootherKind};

/// A demo's smoothed joint variables on the grid: `values[(i_t * ns + j_s) * 4 + v]`
/// and their t-derivatives (per unit normalised time), same layout.
#[derive(Debug, Clone)]
pub(crate) struct DemoSurface {
    pub values: Vec<f64>,
    pub d_dt: Vec<f64>,
    /// Sum of squared marker errors over the demo's samples and the count.
    pub sq_err: f64,
    pub n_err: usize,
}

/// Fits every demo's surfaces, samples them on `grid_t` x `grid_s`, and
/// rebuilds the demo's markers at its own sample times for the fit error.
pub(crate) fn smooth_all(
    demos: &[DemoJoints],
    markers: &[&[Vec<nalgebra::Point3<f64>>]],
    chain: &ChainSpec,
    kind: SmootherKind,
    grid_t: &[f64],
    grid_s: &[f64],
) -> Result<Vec<DemoSurface>, LearnError> {
    demos
        .par_iter()
        .zip(markers.par_iter())
        .enumerate()
        .map(|(idx, (d, recorded))| smooth_one(idx, d, recorded, chain, kind, grid_t, grid_s))
        .collect()
}

fn smooth_one(
    idx: usize,
    d: &DemoJoints,
    recorded: &[Vec<nalgebra::Point3<f64>>],
    chain: &ChainSpec,
    kind: SmootherKind,
    grid_t: &[f64],
    grid_s: &[f64],
) -> Result<DemoSurface, LearnError> {
    let n = chain.n_links;
    let ss: Vec<f64> = (0..n).map(|i| backend::link_s(i, n)).collect();
    let mut values = Vec::with_capacity(d.t.len() * n * 4);
    for sample in &d.joints {
        for j in sample {
            values.extend_from_slice(j);
        }
    }
    let surface = backend::fit_surface(kind, &d.t, &ss, &values, 4)
        .map_err(|e| LearnError::stage("smoothing", format!("demo #{idx}: {e}")))?;
    let grid = surface.eval_grid(grid_t, grid_s)?;
    let own = surface.eval_grid(&d.t, &ss)?;
    let mut sq_err = 0.0;
    let mut n_err = 0;
    let mut joints: Vec<Joint> = vec![[0.0; 4]; n];
    for (k, rec) in recorded.iter().enumerate() {
        for (i, j) in joints.iter_mut().enumerate() {
            let o = (k * n + i) * 4;
            j.copy_from_slice(&own.values[o..o + 4]);
        }
        let pts = backend::forward(chain, &joints)?;
        for (m, p) in rec.iter().enumerate() {
            let frac = d.fracs[k].get(m).copied().unwrap_or(0.0);
            let q = backend::point_at_fraction(&pts, frac);
            sq_err += (q - p).norm_squared();
            n_err += 1;
        }
    }
    Ok(DemoSurface {
        values: grid.values,
        d_dt: grid.d_dt,
        sq_err,
        n_err,
    })
}

/// Root mean square marker error over all demos (metres).
pub(crate) fn fit_rmse(surfaces: &[DemoSurface]) -> f64 {
    let (s, n) = surfaces
        .iter()
        .fold((0.0, 0usize), |(s, n), d| (s + d.sq_err, n + d.n_err));
    if n == 0 { 0.0 } else { (s / n as f64).sqrt() }
}
