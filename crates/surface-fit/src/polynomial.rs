//! Least-squares polynomial surfaces in a Legendre basis on the normalised
//! domain: total degree (i + j <= d) or tensor degree (i, j <= d).

use std::str::FromStr;

use crate::legendre::{self, MAX_DEGREE};
use crate::lstsq::{self, BlockDesign, LstsqFailure};
use crate::surface::{
    check_len, check_point, check_scattered, distinct_points_up_to, flatten_grid,
};
use crate::{Domain, FittedSurface, Smoother, Surface, SurfaceError};
use faer::{Mat, MatRef};

/// Which products P_i(u) P_j(v) span the surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Basis {
    /// i + j <= degree: (d + 1)(d + 2) / 2 terms.
    Total,
    /// i <= degree and j <= degree: (d + 1)^2 terms.
    Tensor,
}

impl Basis {
    /// Number of terms at this degree.
    pub fn terms(self, degree: usize) -> usize {
        match self {
            Basis::Total => (degree + 1) * (degree + 2) / 2,
            Basis::Tensor => (degree + 1) * (degree + 1),
        }
    }

    /// The exponent pairs (i in t, j in s), i outer, j inner.
    pub fn exponents(self, degree: usize) -> Vec<(usize, usize)> {
        (0..=degree)
            .flat_map(|i| {
                let top = match self {
                    Basis::Total => degree - i,
                    Basis::Tensor => degree,
                };
                (0..=top).map(move |j| (i, j))
            })
            .collect()
    }
}

impl FromStr for Basis {
    type Err = SurfaceError;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "total" => Ok(Basis::Total),
            "tensor" => Ok(Basis::Tensor),
            other => Err(SurfaceError::InvalidOption {
                name: "basis",
                reason: format!("'{other}' is neither 'total' nor 'tensor'"),
            }),
        }
    }
}

/// Least-squares polynomial smoother (the paper's: degree 7, total basis).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PolynomialSmoother {
    /// Polynomial degree, 0..=20.
    pub degree: usize,
    /// Total or tensor degree.
    pub basis: Basis,
    /// Ridge r >= 0: minimises (1/N) sum of squared residuals + r ||c||^2 over
    /// the Legendre coefficients c (0: plain least squares).
    pub ridge: f64,
}

impl PolynomialSmoother {
    /// A plain least-squares smoother (no ridge).
    pub fn new(degree: usize, basis: Basis) -> Self {
        Self {
            degree,
            basis,
            ridge: 0.0,
        }
    }

    /// Number of terms (unknowns per value column).
    pub fn terms(&self) -> usize {
        self.basis.terms(self.degree)
    }

    fn validate(&self) -> Result<(), SurfaceError> {
        if self.degree > MAX_DEGREE {
            return Err(SurfaceError::InvalidOption {
                name: "degree",
                reason: format!("{} is above the maximum {MAX_DEGREE}", self.degree),
            });
        }
        if !(self.ridge.is_finite() && self.ridge >= 0.0) {
            return Err(SurfaceError::InvalidOption {
                name: "ridge",
                reason: format!("{} is not a finite number >= 0", self.ridge),
            });
        }
        Ok(())
    }

    /// Fits one surface per column of `values` (N x m) at the points (t, s).
    ///
    /// Errors: non-finite input, mismatched lengths, no point or no column,
    /// fewer distinct points than terms ([`SurfaceError::Underdetermined`]),
    /// and, without a ridge, points that cannot separate the terms
    /// ([`SurfaceError::RankDeficient`]).
    pub fn fit_surface(
        &self,
        t: &[f64],
        s: &[f64],
        values: MatRef<'_, f64>,
    ) -> Result<PolynomialSurface, SurfaceError> {
        self.validate()?;
        let domain = check_scattered(t, s, values)?;
        let terms = self.terms();
        let distinct = distinct_points_up_to(t, s, terms);
        if distinct < terms {
            return Err(SurfaceError::Underdetermined { distinct, terms });
        }
        let exponents = self.basis.exponents(self.degree);
        let design = LegendreDesign {
            domain,
            t,
            s,
            degree: self.degree,
            exponents: &exponents,
        };
        let n = t.len();
        let coef = lstsq::solve(&design, values, self.ridge * n as f64).map_err(
            |LstsqFailure::RankDeficient(detail)| SurfaceError::RankDeficient { terms, detail },
        )?;
        let m = values.ncols();
        let ss = lstsq::sum_blocks(&design, 1, m, |start, end, blk| {
            let mut r = values.subrows(start, end - start).to_owned();
            faer::linalg::matmul::matmul(
                r.as_mut(),
                faer::Accum::Add,
                blk,
                coef.as_ref(),
                -1.0,
                faer::Par::Seq,
            );
            Mat::from_fn(1, m, |_, k| r.col(k).squared_norm_l2())
        });
        let rmse = (0..m).map(|k| (ss[(0, k)] / n as f64).sqrt()).collect();
        let coefficients = (0..terms)
            .flat_map(|q| (0..m).map(move |k| (q, k)))
            .map(|(q, k)| coef[(q, k)])
            .collect();
        Ok(PolynomialSurface {
            degree: self.degree,
            basis: self.basis,
            domain,
            n_values: m,
            coefficients,
            rmse,
            exponents,
        })
    }
}

/// The N x T Legendre design, row block by row block: column q holds
/// P_i(u) P_j(v) for term q = (i, j).
struct LegendreDesign<'a> {
    domain: Domain,
    t: &'a [f64],
    s: &'a [f64],
    degree: usize,
    exponents: &'a [(usize, usize)],
}

impl BlockDesign for LegendreDesign<'_> {
    fn nrows(&self) -> usize {
        self.t.len()
    }

    fn ncols(&self) -> usize {
        self.exponents.len()
    }

    fn block(&self, start: usize, end: usize) -> Mat<f64> {
        let (t, s) = (&self.t[start..end], &self.s[start..end]);
        let u: Vec<f64> = t.iter().map(|&x| self.domain.map_t(x).0).collect();
        let v: Vec<f64> = s.iter().map(|&x| self.domain.map_s(x).0).collect();
        let pu = legendre::columns(&u, self.degree);
        let pv = legendre::columns(&v, self.degree);
        let mut a = Mat::<f64>::zeros(t.len(), self.exponents.len());
        for (q, &(i, j)) in self.exponents.iter().enumerate() {
            for ((dst, &x), &y) in a.col_mut(q).iter_mut().zip(&pu[i]).zip(&pv[j]) {
                *dst = x * y;
            }
        }
        a
    }
}

impl Smoother for PolynomialSmoother {
    fn fit(
        &self,
        t: &[f64],
        s: &[f64],
        values: MatRef<'_, f64>,
    ) -> Result<Box<dyn Surface>, SurfaceError> {
        Ok(Box::new(self.fit_surface(t, s, values)?))
    }

    /// Flattens the grid and fits it as scattered data (the design is small
    /// next to the data, so the grid structure buys little here).
    fn fit_grid(
        &self,
        ts: &[f64],
        ss: &[f64],
        values: &[f64],
        n_values: usize,
    ) -> Result<Box<dyn Surface>, SurfaceError> {
        let (t, s, y) = flatten_grid(ts, ss, values, n_values)?;
        Ok(Box::new(self.fit_surface(&t, &s, y.as_ref())?))
    }
}

/// Fitted polynomial surfaces: Legendre coefficients on the normalised domain.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "PolynomialSurfaceData", into = "PolynomialSurfaceData")
)]
pub struct PolynomialSurface {
    degree: usize,
    basis: Basis,
    domain: Domain,
    n_values: usize,
    coefficients: Vec<f64>,
    rmse: Vec<f64>,
    exponents: Vec<(usize, usize)>,
}

/// The stored form of a [`PolynomialSurface`] (validated when read back).
#[cfg(feature = "serde")]
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct PolynomialSurfaceData {
    degree: usize,
    basis: Basis,
    domain: Domain,
    n_values: usize,
    /// Row-major `[term][value]`, terms in [`Basis::exponents`] order.
    coefficients: Vec<f64>,
    rmse: Vec<f64>,
}

#[cfg(feature = "serde")]
impl From<PolynomialSurface> for PolynomialSurfaceData {
    fn from(p: PolynomialSurface) -> Self {
        Self {
            degree: p.degree,
            basis: p.basis,
            domain: p.domain,
            n_values: p.n_values,
            coefficients: p.coefficients,
            rmse: p.rmse,
        }
    }
}

#[cfg(feature = "serde")]
impl TryFrom<PolynomialSurfaceData> for PolynomialSurface {
    type Error = SurfaceError;
    fn try_from(d: PolynomialSurfaceData) -> Result<Self, SurfaceError> {
        d.domain.validate()?;
        if d.degree > MAX_DEGREE || d.n_values == 0 {
            return Err(SurfaceError::InvalidModel(format!(
                "degree {} / {} value columns",
                d.degree, d.n_values
            )));
        }
        let terms = d.basis.terms(d.degree);
        if d.coefficients.len() != terms * d.n_values || d.rmse.len() != d.n_values {
            return Err(SurfaceError::InvalidModel(format!(
                "{} coefficients and {} rmse for {terms} terms x {} columns",
                d.coefficients.len(),
                d.rmse.len(),
                d.n_values
            )));
        }
        if !d.coefficients.iter().all(|c| c.is_finite()) {
            return Err(SurfaceError::InvalidModel("non-finite coefficient".into()));
        }
        Ok(Self {
            exponents: d.basis.exponents(d.degree),
            degree: d.degree,
            basis: d.basis,
            domain: d.domain,
            n_values: d.n_values,
            coefficients: d.coefficients,
            rmse: d.rmse,
        })
    }
}

impl PolynomialSurface {
    /// Polynomial degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Total or tensor basis.
    pub fn basis(&self) -> Basis {
        self.basis
    }

    /// Number of terms.
    pub fn terms(&self) -> usize {
        self.exponents.len()
    }

    /// Legendre coefficients, row-major `[term][value]`, terms in
    /// [`Basis::exponents`] order (P_i(u) P_j(v) on the normalised domain).
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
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
        let n = self.degree + 1;
        let (u, du) = self.domain.map_t(t);
        let (v, dv) = self.domain.map_s(s);
        let (mut pu, mut dpu, mut pv, mut dpv) = (
            [0.0; MAX_DEGREE + 1],
            [0.0; MAX_DEGREE + 1],
            [0.0; MAX_DEGREE + 1],
            [0.0; MAX_DEGREE + 1],
        );
        legendre::values_and_derivatives(u, &mut pu[..n], &mut dpu[..n]);
        legendre::values_and_derivatives(v, &mut pv[..n], &mut dpv[..n]);
        value.fill(0.0);
        if let Some((dt, ds)) = derivs.as_mut() {
            dt.fill(0.0);
            ds.fill(0.0);
        }
        for (&(i, j), c) in self.exponents.iter().zip(self.coefficients.chunks_exact(m)) {
            let b = pu[i] * pv[j];
            for (out, &ck) in value.iter_mut().zip(c) {
                *out += ck * b;
            }
            if let Some((dt, ds)) = derivs.as_mut() {
                let (bt, bs) = (dpu[i] * pv[j] * du, pu[i] * dpv[j] * dv);
                for ((ot, os), &ck) in dt.iter_mut().zip(ds.iter_mut()).zip(c) {
                    *ot += ck * bt;
                    *os += ck * bs;
                }
            }
        }
        Ok(())
    }
}

impl Surface for PolynomialSurface {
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
        FittedSurface::Polynomial(self.clone())
    }
}
