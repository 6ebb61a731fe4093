//! Least-squares surfaces over (t, s): the smoothing stage of the method.
//!
//! PAPER.md (section on the continuum arm, before Fig. 2) smooths the joint
//! variables theta_x, theta_y, theta_z and dL, sampled over task time t and
//! arm index s, "through a two-dimensional polynomial fitting (surface
//! fitting) with a 7-degree polynomial". The paper numbers no equation for
//! this step; this crate implements it and a better default:
//!
//! * [`PolynomialSmoother`]: least squares in the products P_i(u) P_j(v) of
//!   Legendre polynomials on the data's bounding box mapped to [-1, 1]^2,
//!   total degree (i + j <= d) or tensor degree (i, j <= d), optional ridge.
//!   Solved by the corrected semi-normal equations (Cholesky of the
//!   well-conditioned Legendre Gram matrix plus one refinement step, which is
//!   as accurate as QR there) with a column-pivoted QR fallback; one
//!   factorisation serves every value column.
//! * [`PSplineSmoother`]: tensor-product B-splines with a difference penalty on
//!   the coefficients (P-splines), the penalty chosen per value column by
//!   generalised cross-validation; gridded data use the Kronecker structure
//!   so every trial penalty costs O(coefficients).
//!
//! Both are [`Smoother`]s that return a [`Surface`] evaluable with its partial
//! derivatives d/dt and d/ds (velocities along t and along s); every surface
//! converts to a serialisable [`FittedSurface`].
//!
//! ```
//! use faer::Mat;
//! use surface_fit::{Basis, PolynomialSmoother, Smoother};
//!
//! // z = 1 + 2 t s - s^2 sampled on a 6 x 6 grid of [0, 1]^2.
//! let (mut t, mut s) = (Vec::new(), Vec::new());
//! for i in 0..6 {
//!     for j in 0..6 {
//!         t.push(i as f64 / 5.0);
//!         s.push(j as f64 / 5.0);
//!     }
//! }
//! let z = Mat::from_fn(36, 1, |r, _| 1.0 + 2.0 * t[r] * s[r] - s[r] * s[r]);
//! let fit = PolynomialSmoother::new(2, Basis::Total).fit(&t, &s, z.as_ref())?;
//! let (mut v, mut dt, mut ds) = ([0.0], [0.0], [0.0]);
//! fit.eval_with_derivatives(0.5, 0.25, &mut v, &mut dt, &mut ds)?;
//! assert!((v[0] - (1.0 + 0.25 - 0.0625)).abs() < 1e-12);
//! assert!((dt[0] - 0.5).abs() < 1e-12 && (ds[0] - (1.0 - 0.5)).abs() < 1e-12);
//! # Ok::<(), surface_fit::SurfaceError>(())
//! ```

mod accumulate;
mod bspline;
mod domain;
mod error;
mod gcv;
pub mod legendre;
mod lstsq;
mod polynomial;
mod pspline;
mod psurface;
mod surface;

use serde::{Deserialize, Serialize};

pub use bspline::MAX_SPLINE_DEGREE;
pub use domain::Domain;
pub use error::SurfaceError;
pub use polynomial::{Basis, PolynomialSmoother, PolynomialSurface};
pub use pspline::{GUARD_RIDGE, Lambda, MAX_SEGMENTS, PSplineSmoother};
pub use psurface::{ColumnPenalty, PSplineSurface};
pub use surface::{GridValues, Smoother, Surface};
pub use ts_grid::Grid;

/// Any fitted surface of this crate, in a serialisable form
/// (`{"kind": "polynomial", ...}` or `{"kind": "pspline", ...}`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum FittedSurface {
    /// A Legendre polynomial surface.
    Polynomial(PolynomialSurface),
    /// A tensor-product P-spline surface.
    PSpline(PSplineSurface),
}

impl FittedSurface {
    /// The surface behind the trait object.
    pub fn as_surface(&self) -> &dyn Surface {
        match self {
            FittedSurface::Polynomial(p) => p,
            FittedSurface::PSpline(p) => p,
        }
    }

    /// Boxes it as a trait object.
    pub fn into_boxed(self) -> Box<dyn Surface> {
        match self {
            FittedSurface::Polynomial(p) => Box::new(p),
            FittedSurface::PSpline(p) => Box::new(p),
        }
    }
}

impl Surface for FittedSurface {
    fn n_values(&self) -> usize {
        self.as_surface().n_values()
    }
    fn rmse(&self) -> &[f64] {
        self.as_surface().rmse()
    }
    fn domain(&self) -> Domain {
        self.as_surface().domain()
    }
    fn eval_with_derivatives(
        &self,
        t: f64,
        s: f64,
        value: &mut [f64],
        d_dt: &mut [f64],
        d_ds: &mut [f64],
    ) -> Result<(), SurfaceError> {
        self.as_surface()
            .eval_with_derivatives(t, s, value, d_dt, d_ds)
    }
    fn eval(&self, t: f64, s: f64, value: &mut [f64]) -> Result<(), SurfaceError> {
        self.as_surface().eval(t, s, value)
    }
    fn eval_grid(&self, ts: &[f64], ss: &[f64]) -> Result<GridValues, SurfaceError> {
        self.as_surface().eval_grid(ts, ss)
    }
    fn to_fitted(&self) -> FittedSurface {
        self.clone()
    }
}
