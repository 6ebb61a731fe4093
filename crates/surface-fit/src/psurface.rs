//! The fitted tensor-product B-spline surfaces and their evaluation.

use crate::bspline::Basis1d;
#[cfg(feature = "serde")]
use crate::bspline::MAX_SPLINE_DEGREE;
use crate::surface::{check_len, check_point};
use crate::{Domain, FittedSurface, Surface, SurfaceError};

/// The penalty used for one value column.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ColumnPenalty {
    /// Weight of the t-direction difference penalty.
    pub lambda_t: f64,
    /// Weight of the s-direction difference penalty.
    pub lambda_s: f64,
    /// Effective degrees of freedom (trace of the hat matrix), when known
    /// (always with GCV; with fixed weights only for gridded data).
    pub edf: Option<f64>,
    /// GCV score at the chosen weights (GCV only).
    pub gcv: Option<f64>,
}

/// Fitted P-spline surfaces: coefficients of the tensor B-spline basis on the
/// normalised domain, one set per value column.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "PSplineSurfaceData", into = "PSplineSurfaceData")
)]
pub struct PSplineSurface {
    pub(crate) domain: Domain,
    pub(crate) bt: Basis1d,
    pub(crate) bs: Basis1d,
    pub(crate) n_values: usize,
    /// Row-major `[a][b][value]`, a over t basis functions, b over s.
    pub(crate) coefficients: Vec<f64>,
    pub(crate) rmse: Vec<f64>,
    pub(crate) penalties: Vec<ColumnPenalty>,
}

/// Stored form of a [`PSplineSurface`] (validated when read back).
#[cfg(feature = "serde")]
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct PSplineSurfaceData {
    domain: Domain,
    segments_t: usize,
    segments_s: usize,
    spline_degree: usize,
    n_values: usize,
    coefficients: Vec<f64>,
    rmse: Vec<f64>,
    penalties: Vec<ColumnPenalty>,
}

#[cfg(feature = "serde")]
impl From<PSplineSurface> for PSplineSurfaceData {
    fn from(p: PSplineSurface) -> Self {
        Self {
            domain: p.domain,
            segments_t: p.bt.segments,
            segments_s: p.bs.segments,
            spline_degree: p.bt.degree,
            n_values: p.n_values,
            coefficients: p.coefficients,
            rmse: p.rmse,
            penalties: p.penalties,
        }
    }
}

#[cfg(feature = "serde")]
impl TryFrom<PSplineSurfaceData> for PSplineSurface {
    type Error = SurfaceError;
    fn try_from(d: PSplineSurfaceData) -> Result<Self, SurfaceError> {
        d.domain.validate()?;
        let ok_shape = d.segments_t >= 1
            && d.segments_s >= 1
            && (1..=MAX_SPLINE_DEGREE).contains(&d.spline_degree)
            && d.n_values >= 1;
        if !ok_shape {
            return Err(SurfaceError::InvalidModel(format!(
                "segments {} x {}, degree {}, {} value columns",
                d.segments_t, d.segments_s, d.spline_degree, d.n_values
            )));
        }
        let bt = Basis1d {
            segments: d.segments_t,
            degree: d.spline_degree,
        };
        let bs = Basis1d {
            segments: d.segments_s,
            degree: d.spline_degree,
        };
        let want = bt
            .len()
            .checked_mul(bs.len())
            .and_then(|k| k.checked_mul(d.n_values));
        if want != Some(d.coefficients.len())
            || d.rmse.len() != d.n_values
            || d.penalties.len() != d.n_values
        {
            return Err(SurfaceError::InvalidModel(format!(
                "{} coefficients, {} rmse, {} penalties for {} x {} basis functions x {} columns",
                d.coefficients.len(),
                d.rmse.len(),
                d.penalties.len(),
                bt.len(),
                bs.len(),
                d.n_values
            )));
        }
        if !d.coefficients.iter().all(|c| c.is_finite()) {
            return Err(SurfaceError::InvalidModel("non-finite coefficient".into()));
        }
        Ok(Self {
            domain: d.domain,
            bt,
            bs,
            n_values: d.n_values,
            coefficients: d.coefficients,
            rmse: d.rmse,
            penalties: d.penalties,
        })
    }
}

impl PSplineSurface {
    /// Number of segments along t and along s.
    pub fn segments(&self) -> (usize, usize) {
        (self.bt.segments, self.bs.segments)
    }

    /// Spline degree (3: cubic).
    pub fn spline_degree(&self) -> usize {
        self.bt.degree
    }

    /// Number of basis functions along t and along s.
    pub fn basis_len(&self) -> (usize, usize) {
        (self.bt.len(), self.bs.len())
    }

    /// Coefficients, row-major `[a][b][value]` over the t and s basis functions.
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
    }

    /// The penalty weights (and GCV diagnostics) of each value column.
    pub fn penalties(&self) -> &[ColumnPenalty] {
        &self.penalties
    }

    /// The `n_values` coefficients of t basis function `a` and s basis
    /// function `b`: cell (a, b) of the row-major kt x ks coefficient grid
    /// (the one place that knows the layout of [`Self::coefficients`]).
    fn cell(&self, a: usize, b: usize) -> Option<&[f64]> {
        let m = self.n_values;
        if b >= self.bs.len() {
            return None;
        }
        let start = a
            .checked_mul(self.bs.len())?
            .checked_add(b)?
            .checked_mul(m)?;
        self.coefficients.get(start..start.checked_add(m)?)
    }

    fn eval_impl(
        &self,
        t: f64,
        s: f64,
        value: &mut [f64],
        mut derivs: Option<(&mut [f64], &mut [f64])>,
    ) -> Result<(), SurfaceError> {
        check_point(t, s)?;
        let m = self.n_values;
        check_len("value", value.len(), m)?;
        if let Some((dt, ds)) = derivs.as_ref() {
            check_len("d_dt", dt.len(), m)?;
            check_len("d_ds", ds.len(), m)?;
        }
        let (u, du) = self.domain.map_t(t);
        let (v, dv) = self.domain.map_s(s);
        let (lt, ls) = (self.bt.local(u), self.bs.local(v));
        value.fill(0.0);
        if let Some((dt, ds)) = derivs.as_mut() {
            dt.fill(0.0);
            ds.fill(0.0);
        }
        for a in 0..=self.bt.degree {
            for b in 0..=self.bs.degree {
                let Some(c) = self.cell(lt.first + a, ls.first + b) else {
                    continue; // unreachable: local indices stay inside the basis
                };
                let w = lt.value[a] * ls.value[b];
                for (o, &ck) in value.iter_mut().zip(c) {
                    *o += w * ck;
                }
                if let Some((dt, ds)) = derivs.as_mut() {
                    let wt = lt.deriv[a] * ls.value[b] * du;
                    let ws = lt.value[a] * ls.deriv[b] * dv;
                    for ((ot, os), &ck) in dt.iter_mut().zip(ds.iter_mut()).zip(c) {
                        *ot += wt * ck;
                        *os += ws * ck;
                    }
                }
            }
        }
        Ok(())
    }
}

impl Surface for PSplineSurface {
    fn n_values(&self) -> usize {
        self.n_values
    }

    fn rmse(&self) -> &[f64] {
        &self.rmse
    }

    fn domain(&self) -> Domain {
        self.domain
    }

    fn eval_with_derivatives(
        &self,
        t: f64,
        s: f64,
        value: &mut [f64],
        d_dt: &mut [f64],
        d_ds: &mut [f64],
    ) -> Result<(), SurfaceError> {
        self.eval_impl(t, s, value, Some((d_dt, d_ds)))
    }

    fn eval(&self, t: f64, s: f64, value: &mut [f64]) -> Result<(), SurfaceError> {
        self.eval_impl(t, s, value, None)
    }

    fn to_fitted(&self) -> FittedSurface {
        FittedSurface::PSpline(self.clone())
    }
}
