#![doc = include_str!("../README.md")]
//!
//! ## API
//!
//! * [`PolynomialSmoother`] ([`Basis::Total`] or [`Basis::Tensor`]) fits a
//!   [`PolynomialSurface`]; [`PSplineSmoother`] ([`Lambda::Gcv`] or
//!   [`Lambda::Fixed`]) fits a [`PSplineSurface`], with the chosen
//!   [`ColumnPenalty`] per value column.
//! * Both are [`Smoother`]s (scattered data with [`Smoother::fit`], full
//!   grids with [`Smoother::fit_grid`]) returning a [`Surface`]: values and
//!   d/dt, d/ds at a point or on a grid, the RMSE per column, the fitted
//!   [`Domain`]; every surface converts to a [`FittedSurface`].
//! * Option ranges: [`MAX_POLYNOMIAL_DEGREE`], [`MAX_SPLINE_DEGREE`],
//!   [`MAX_SEGMENTS`]. Every failure is a [`SurfaceError`] that says what and
//!   where.

#![deny(missing_docs)]

mod accumulate;
mod bspline;
mod domain;
mod error;
mod gcv;
mod legendre;
mod lstsq;
mod polynomial;
mod pspline;
mod psurface;
mod surface;

pub use bspline::MAX_SPLINE_DEGREE;
pub use domain::Domain;
pub use error::SurfaceError;
pub use legendre::MAX_DEGREE as MAX_POLYNOMIAL_DEGREE;
pub use polynomial::{Basis, PolynomialSmoother, PolynomialSurface};
pub use pspline::{GUARD_RIDGE, Lambda, MAX_SEGMENTS, PSplineSmoother};
pub use psurface::{ColumnPenalty, PSplineSurface};
pub use surface::{GridValues, Smoother, Surface};
pub use ts_grid::Grid;

/// Any fitted surface of this crate as one value; with the `serde` feature it
/// serialises as `{"kind": "polynomial", ...}` or `{"kind": "pspline", ...}`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "lowercase"))]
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
