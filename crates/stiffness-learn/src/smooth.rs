//! Stage 2: one smooth surface per demo and joint variable over (t, s), sampled
//! on the regular grid, and the fit error in marker space (fit_rmse).

use continuum_kinematics::Chain;
use nalgebra::{Point3, Vector4};
use rayon::prelude::*;
use surface_fit::{GridValues, Smoother, Surface, SurfaceError};
use ts_grid::Grid;

use crate::error::Stage;
use crate::kinematics::{self, Joint};
use crate::prepare::DemoJoints;
use crate::{LearnError, SmootherKind};

/// A demo's smoothed joint variables on the grid (rad, m) and their
/// t-derivatives (per unit normalised time).
#[derive(Debug, Clone)]
pub(crate) struct DemoSurface {
    pub values: Grid<Joint>,
    pub d_dt: Grid<Joint>,
    /// Sum of squared marker errors over the demo's samples and the count.
    pub sq_err: f64,
    pub n_err: usize,
}

/// What every demo's smoothing shares.
pub(crate) struct SmoothingJob<'a> {
    pub chain: &'a Chain,
    pub smoother: SmootherKind,
    pub grid_t: &'a [f64],
    pub grid_s: &'a [f64],
}

/// Fits every demo's surfaces, samples them on the grid, and rebuilds each
/// demo's markers at its own sample times for the fit error.
pub(crate) fn smooth_all(
    job: &SmoothingJob<'_>,
    demos: &[DemoJoints],
    markers: &[&[Vec<Point3<f64>>]],
) -> Result<Vec<DemoSurface>, LearnError> {
    demos
        .par_iter()
        .zip(markers.par_iter())
        .enumerate()
        .map(|(idx, (d, recorded))| smooth_one(job, idx, d, recorded))
        .collect()
}

fn fit(
    kind: SmootherKind,
    ts: &[f64],
    ss: &[f64],
    values: &[f64],
) -> Result<Box<dyn Surface>, SurfaceError> {
    match kind {
        SmootherKind::Polynomial(p) => {
            surface_fit::PolynomialSmoother::new(p.degree, surface_fit::Basis::Total)
                .fit_grid(ts, ss, values, 4)
        }
        SmootherKind::PSpline(p) => surface_fit::PSplineSmoother::new(p.segments_t, p.segments_s)
            .fit_grid(ts, ss, values, 4),
    }
}

/// The four value columns of a grid evaluation as one grid of joints.
fn joints_of(g: &GridValues, part: fn(&GridValues, usize) -> Option<&Grid<f64>>) -> Grid<Joint> {
    let cols: [Option<&Grid<f64>>; 4] = std::array::from_fn(|v| part(g, v));
    let (nt, ns) = g.shape();
    Grid::from_fn(nt, ns, |i, j| {
        Vector4::from_fn(|v, _| {
            cols[v]
                .and_then(|c| c.get(i, j))
                .copied()
                .unwrap_or(f64::NAN)
        })
    })
}

fn smooth_one(
    job: &SmoothingJob<'_>,
    idx: usize,
    d: &DemoJoints,
    recorded: &[Vec<Point3<f64>>],
) -> Result<DemoSurface, LearnError> {
    let surface_error = |what: &str| {
        let context = format!("demo #{idx}: {what}");
        move |source| LearnError::Surface {
            stage: Stage::Smoothing,
            context,
            source,
        }
    };
    let n = job.chain.n_links();
    let ss: Vec<f64> = (0..n).map(|i| continuum_kinematics::link_s(i, n)).collect();
    let mut values = Vec::with_capacity(d.t.len() * n * 4);
    for sample in &d.joints {
        for j in sample {
            values.extend_from_slice(j.as_slice());
        }
    }
    let surface = fit(job.smoother, &d.t, &ss, &values).map_err(surface_error("fit"))?;
    let grid = surface
        .eval_grid(job.grid_t, job.grid_s)
        .map_err(surface_error("evaluation on the grid"))?;
    let own = surface
        .eval_grid(&d.t, &ss)
        .map_err(surface_error("evaluation at the samples"))?;
    let own = joints_of(&own, GridValues::values);
    let mut sq_err = 0.0;
    let mut n_err = 0;
    for (k, (rec, joints)) in recorded.iter().zip(own.rows()).enumerate() {
        let pts = kinematics::forward(job.chain, joints, Stage::Smoothing, || {
            format!("demo #{idx}, sample {k}: the smoothed shape")
        })?;
        for (m, p) in rec.iter().enumerate() {
            let frac = d.fracs[k].get(m).copied().unwrap_or(0.0);
            let q = kinematics::point_at_fraction(&pts, frac);
            sq_err += (q - p).norm_squared();
            n_err += 1;
        }
    }
    Ok(DemoSurface {
        values: joints_of(&grid, GridValues::values),
        d_dt: joints_of(&grid, GridValues::d_dt),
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
