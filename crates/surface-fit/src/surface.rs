//! The two traits every smoother and every fitted surface implement, and the
//! grid evaluation result.

use faer::MatRef;
use ts_grid::Grid;

use crate::SurfaceError;

/// Values and partial derivatives of every value column on a tensor grid:
/// one [`Grid`] per value column, each `ts.len() x ss.len()` (row `i` at
/// `ts[i]`, column `j` at `ss[j]`).
#[derive(Debug, Clone, PartialEq)]
pub struct GridValues {
    values: Vec<Grid<f64>>,
    d_dt: Vec<Grid<f64>>,
    d_ds: Vec<Grid<f64>>,
}

impl GridValues {
    /// Number of value columns.
    pub fn n_values(&self) -> usize {
        self.values.len()
    }

    /// `(nt, ns)`: the number of t and s grid values.
    pub fn shape(&self) -> (usize, usize) {
        self.values.first().map_or((0, 0), Grid::shape)
    }

    /// Surface values of column `k`, or `None` if there is no such column.
    pub fn values(&self, k: usize) -> Option<&Grid<f64>> {
        self.values.get(k)
    }

    /// Partial derivatives along t of column `k`.
    pub fn d_dt(&self, k: usize) -> Option<&Grid<f64>> {
        self.d_dt.get(k)
    }

    /// Partial derivatives along s of column `k`.
    pub fn d_ds(&self, k: usize) -> Option<&Grid<f64>> {
        self.d_ds.get(k)
    }
}

/// A fitted set of surfaces (one per value column) over (t, s).
///
/// Evaluation outside the fitted domain is allowed: polynomials extrapolate,
/// B-splines continue their end pieces (see [`Surface::domain`]).
pub trait Surface: Send + Sync + std::fmt::Debug {
    /// Number of value columns.
    fn n_values(&self) -> usize;
    /// Root mean square residual of each value column over the fitted rows.
    fn rmse(&self) -> &[f64];
    /// The fitted domain (the data's bounding box).
    fn domain(&self) -> crate::Domain;
    /// Values, d/dt and d/ds of every value column at (t, s): each slice has
    /// [`Surface::n_values`] entries.
    fn eval_with_derivatives(
        &self,
        t: f64,
        s: f64,
        value: &mut [f64],
        d_dt: &mut [f64],
        d_ds: &mut [f64],
    ) -> Result<(), SurfaceError>;
    /// Values of every value column at (t, s) (`value` has `n_values` entries).
    fn eval(&self, t: f64, s: f64, value: &mut [f64]) -> Result<(), SurfaceError>;
    /// Evaluates on the tensor grid `ts x ss`, with both partial derivatives.
    fn eval_grid(&self, ts: &[f64], ss: &[f64]) -> Result<GridValues, SurfaceError> {
        eval_grid_pointwise(self, ts, ss)
    }
    /// A serialisable copy of this surface.
    fn to_fitted(&self) -> crate::FittedSurface;
}

/// Fits surfaces to scattered or gridded data.
pub trait Smoother: Send + Sync {
    /// Scattered data: t, s (n points), values n x m (one column per value).
    fn fit(
        &self,
        t: &[f64],
        s: &[f64],
        values: MatRef<'_, f64>,
    ) -> Result<Box<dyn Surface>, SurfaceError>;
    /// Data on a full grid: `values` row-major `[i_t][j_s][value]` for
    /// `ts.len() x ss.len()` points. Gives the same answer as [`Smoother::fit`]
    /// on the flattened grid (to round-off); may be much faster.
    fn fit_grid(
        &self,
        ts: &[f64],
        ss: &[f64],
        values: &[f64],
        n_values: usize,
    ) -> Result<Box<dyn Surface>, SurfaceError>;
}

/// Checks an output slice length.
pub(crate) fn check_len(
    what: &'static str,
    got: usize,
    expected: usize,
) -> Result<(), SurfaceError> {
    if got == expected {
        Ok(())
    } else {
        Err(SurfaceError::OutputLength {
            what,
            got,
            expected,
        })
    }
}

/// Checks that an evaluation point is finite.
pub(crate) fn check_point(t: f64, s: f64) -> Result<(), SurfaceError> {
    if t.is_finite() && s.is_finite() {
        Ok(())
    } else {
        Err(SurfaceError::NonFinitePoint { t, s })
    }
}

/// Grid evaluation point by point (each type may do better).
pub(crate) fn eval_grid_pointwise<S: Surface + ?Sized>(
    surface: &S,
    ts: &[f64],
    ss: &[f64],
) -> Result<GridValues, SurfaceError> {
    let m = surface.n_values();
    if m == 0 {
        return Ok(GridValues {
            values: Vec::new(),
            d_dt: Vec::new(),
            d_ds: Vec::new(),
        });
    }
    let cells = ts.len() * ss.len();
    let columns = || vec![Vec::with_capacity(cells); m];
    let (mut values, mut d_dt, mut d_ds) = (columns(), columns(), columns());
    let (mut v, mut dt, mut ds) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    for &t in ts {
        for &s in ss {
            surface.eval_with_derivatives(t, s, &mut v, &mut dt, &mut ds)?;
            for k in 0..m {
                values[k].push(v[k]);
                d_dt[k].push(dt[k]);
                d_ds[k].push(ds[k]);
            }
        }
    }
    let grids = |cols: Vec<Vec<f64>>| -> Result<Vec<Grid<f64>>, SurfaceError> {
        cols.into_iter()
            .map(|c| {
                Grid::new(ts.len(), ss.len(), c).map_err(|e| SurfaceError::Numerical(e.to_string()))
            })
            .collect()
    };
    Ok(GridValues {
        values: grids(values)?,
        d_dt: grids(d_dt)?,
        d_ds: grids(d_ds)?,
    })
}

/// Scattered form of gridded data: t, s and the `(nt * ns) x m` values.
pub(crate) type Flattened = (Vec<f64>, Vec<f64>, faer::Mat<f64>);

/// Validates gridded input and flattens it into scattered form
/// (t, s, and an `(nt * ns) x m` value matrix).
pub(crate) fn flatten_grid(
    ts: &[f64],
    ss: &[f64],
    values: &[f64],
    n_values: usize,
) -> Result<Flattened, SurfaceError> {
    check_grid(ts, ss, values, n_values)?;
    let n = ts.len() * ss.len();
    let t: Vec<f64> = (0..n).map(|p| ts[p / ss.len()]).collect();
    let s: Vec<f64> = (0..n).map(|p| ss[p % ss.len()]).collect();
    let y = faer::Mat::from_fn(n, n_values, |p, k| values[p * n_values + k]);
    Ok((t, s, y))
}

/// Validates the shape and finiteness of gridded input.
pub(crate) fn check_grid(
    ts: &[f64],
    ss: &[f64],
    values: &[f64],
    n_values: usize,
) -> Result<(), SurfaceError> {
    if n_values == 0 {
        return Err(SurfaceError::NoValues);
    }
    if ts.is_empty() || ss.is_empty() {
        return Err(SurfaceError::Empty);
    }
    let expected = ts.len() * ss.len() * n_values;
    if values.len() != expected {
        return Err(SurfaceError::Shape(format!(
            "grid values have {} entries, expected {} x {} x {} = {expected}",
            values.len(),
            ts.len(),
            ss.len(),
            n_values
        )));
    }
    for (row, &v) in ts.iter().enumerate() {
        crate::domain::check_finite("t grid", row, v)?;
    }
    for (row, &v) in ss.iter().enumerate() {
        crate::domain::check_finite("s grid", row, v)?;
    }
    for (idx, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(SurfaceError::NonFinite {
                what: format!("value column {}", idx % n_values),
                row: idx / n_values,
                value: v,
            });
        }
    }
    Ok(())
}

/// Validates scattered input: equal lengths, finite numbers, at least one
/// point and one value column.
pub(crate) fn check_scattered(
    t: &[f64],
    s: &[f64],
    values: MatRef<'_, f64>,
) -> Result<crate::Domain, SurfaceError> {
    if values.ncols() == 0 {
        return Err(SurfaceError::NoValues);
    }
    if values.nrows() != t.len() {
        return Err(SurfaceError::Shape(format!(
            "{} points in t but {} rows of values",
            t.len(),
            values.nrows()
        )));
    }
    let domain = crate::Domain::bounding_box(t, s)?;
    for k in 0..values.ncols() {
        for (row, &v) in values.col(k).iter().enumerate() {
            if !v.is_finite() {
                return Err(SurfaceError::NonFinite {
                    what: format!("value column {k}"),
                    row,
                    value: v,
                });
            }
        }
    }
    Ok(domain)
}

/// Counts distinct (t, s) points, stopping as soon as `enough` are found.
pub(crate) fn distinct_points_up_to(t: &[f64], s: &[f64], enough: usize) -> usize {
    let mut seen = std::collections::HashSet::with_capacity(enough.min(t.len()));
    for (&a, &b) in t.iter().zip(s) {
        // +0.0 folds -0.0 into 0.0 so equal numbers have equal bits.
        seen.insert(((a + 0.0).to_bits(), (b + 0.0).to_bits()));
        if seen.len() >= enough {
            break;
        }
    }
    seen.len()
}
