//! P-splines: tensor-product B-spline least squares with a difference
//! penalty on the coefficients, the penalty weight chosen by GCV.
//!
//! Coefficients C (kt x ks, row a over the t basis, column b over s) minimise
//!
//! ```text
//! ||y - B c||^2 + lambda_t c^T (P_t (x) W_s) c + lambda_s c^T (W_t (x) P_s) c
//! ```
//!
//! with P = D^T D (D the difference matrix of `penalty_order`) and W_t, W_s
//! the mean marginal Gram matrices of the data (W_s = (1/N) sum b_s b_s^T),
//! i.e. the t-roughness of the coefficient slices averaged over the data's
//! distribution in s, and vice versa. On a grid W_t = G_t / n_t and
//! W_s = G_s / n_s, so with B = B_t (x) B_s the whole system diagonalises with
//! the 1-D generalised eigenvectors of (P_t, G_t) and (P_s, G_s).

use crate::accumulate::{CHUNK, accumulate};
use crate::bspline::{Basis1d, MAX_SPLINE_DEGREE, difference_penalty};
use crate::gcv::Criterion;
use crate::psurface::{ColumnPenalty, PSplineSurface};
use crate::surface::{check_grid, check_scattered, distinct_points_up_to};
use crate::{Domain, Smoother, Surface, SurfaceError};
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{Accum, Mat, MatRef, Par, Side};
use ts_grid::Grid;

/// Relative size of the ridge added to Gram matrices so that segments without
/// data (whose basis functions vanish at every point) leave them invertible.
pub const GUARD_RIDGE: f64 = 1e-12;
/// Largest number of segments per direction.
pub const MAX_SEGMENTS: usize = 1000;

/// How the penalty weights are chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Lambda {
    /// Per value column by generalised cross-validation over one weight
    /// lambda, with lambda_s = ratio * lambda_t fixed by
    /// [`PSplineSmoother::isotropic_ratio`].
    Gcv,
    /// The same given weights for every value column (each >= 0).
    Fixed {
        /// Weight of the t-direction penalty.
        t: f64,
        /// Weight of the s-direction penalty.
        s: f64,
    },
}

/// Tensor-product P-spline smoother.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PSplineSmoother {
    /// Segments (knot intervals) along t, 1..=1000.
    pub segments_t: usize,
    /// Segments along s, 1..=1000.
    pub segments_s: usize,
    /// B-spline degree, 1..=5 (3: cubic).
    pub spline_degree: usize,
    /// Order of the coefficient differences penalised, 1..=4 (2: the usual).
    pub penalty_order: usize,
    /// Penalty weights.
    pub lambda: Lambda,
}

impl Default for PSplineSmoother {
    /// 35 x 9 segments, cubic, second differences, GCV (the defaults measured in docs/surface-fit.md).
    fn default() -> Self {
        Self::new(35, 9)
    }
}

/// The fixed parts of a fit: bases and penalty matrices.
pub(crate) struct Setup {
    pub(crate) bt: Basis1d,
    pub(crate) bs: Basis1d,
    pub(crate) pt: Mat<f64>,
    pub(crate) ps: Mat<f64>,
}

impl PSplineSmoother {
    /// Cubic P-splines with second-order penalty and GCV.
    pub fn new(segments_t: usize, segments_s: usize) -> Self {
        Self {
            segments_t,
            segments_s,
            spline_degree: 3,
            penalty_order: 2,
            lambda: Lambda::Gcv,
        }
    }

    /// lambda_s / lambda_t used with [`Lambda::Gcv`]: (n_s / n_t)^(2d - 1)
    /// for n segments and penalty order d. A d-th difference of coefficients
    /// approximates h^d times the d-th derivative (h the segment width on
    /// [-1, 1]), so sum (D c)^2 ~ h^(2d-1) * integral of (d^d f)^2: this ratio
    /// makes the penalty the isotropic roughness
    /// integral (f_uu^2 + f_vv^2) on the normalised square (for d = 2).
    pub fn isotropic_ratio(&self) -> f64 {
        let e = 2 * self.penalty_order as i32 - 1;
        (self.segments_s as f64 / self.segments_t as f64).powi(e)
    }

    fn setup(&self) -> Result<Setup, SurfaceError> {
        let bad = |name, reason: String| Err(SurfaceError::InvalidOption { name, reason });
        for (name, n) in [
            ("segments_t", self.segments_t),
            ("segments_s", self.segments_s),
        ] {
            if !(1..=MAX_SEGMENTS).contains(&n) {
                return bad(name, format!("{n} is not in 1..={MAX_SEGMENTS}"));
            }
        }
        if !(1..=MAX_SPLINE_DEGREE).contains(&self.spline_degree) {
            return bad(
                "spline_degree",
                format!("{} is not in 1..={MAX_SPLINE_DEGREE}", self.spline_degree),
            );
        }
        let bt = Basis1d {
            segments: self.segments_t,
            degree: self.spline_degree,
        };
        let bs = Basis1d {
            segments: self.segments_s,
            degree: self.spline_degree,
        };
        let d = self.penalty_order;
        if !(1..=4).contains(&d) || d >= bt.len().min(bs.len()) {
            return bad(
                "penalty_order",
                format!(
                    "{d} must be in 1..=4 and below the number of basis functions ({} x {})",
                    bt.len(),
                    bs.len()
                ),
            );
        }
        if let Lambda::Fixed { t, s } = self.lambda
            && !(t.is_finite() && s.is_finite() && t >= 0.0 && s >= 0.0)
        {
            return bad("lambda", format!("({t}, {s}) must be finite and >= 0"));
        }
        Ok(Setup {
            pt: difference_penalty(bt.len(), d),
            ps: difference_penalty(bs.len(), d),
            bt,
            bs,
        })
    }

    /// Distinct points needed: the penalty's null space (d^2 functions) when
    /// both directions are penalised, otherwise every coefficient.
    fn needed_points(&self, setup: &Setup) -> usize {
        match self.lambda {
            Lambda::Fixed { t, s } if t == 0.0 || s == 0.0 => setup.bt.len() * setup.bs.len(),
            _ => self.penalty_order * self.penalty_order,
        }
    }

    /// Fits scattered data: t, s (N points), values N x m.
    pub fn fit_surface(
        &self,
        t: &[f64],
        s: &[f64],
        values: MatRef<'_, f64>,
    ) -> Result<PSplineSurface, SurfaceError> {
        let setup = self.setup()?;
        let domain = check_scattered(t, s, values)?;
        let needed = self.needed_points(&setup);
        let distinct = distinct_points_up_to(t, s, needed);
        if distinct < needed {
            return Err(SurfaceError::Underdetermined {
                distinct,
                terms: needed,
            });
        }
        let (n, m) = (t.len(), values.ncols());
        let (kt, ks) = (setup.bt.len(), setup.bs.len());
        let k = kt * ks;
        let mean: Vec<f64> = (0..m).map(|c| values.col(c).sum() / n as f64).collect();
        let acc = accumulate(&setup, &domain, t, s, values, &mean);
        let mut g = Mat::from_fn(k, k, |i, j| acc.gram[i + j * k]);
        guard(&mut g);
        let mut wt = Mat::from_fn(kt, kt, |i, j| acc.wt[i + j * kt] / n as f64);
        let mut ws = Mat::from_fn(ks, ks, |i, j| acc.ws[i + j * ks] / n as f64);
        guard(&mut wt);
        guard(&mut ws);
        let bty = Mat::from_fn(k, m, |i, c| acc.bty[i * m + c]);
        let kron = |a: MatRef<'_, f64>, b: MatRef<'_, f64>| {
            let mut out = Mat::<f64>::zeros(a.nrows() * b.nrows(), a.ncols() * b.ncols());
            faer::linalg::kron::kron(out.as_mut(), a, b);
            out
        };
        let pen_t = kron(setup.pt.as_ref(), ws.as_ref());
        let pen_s = kron(wt.as_ref(), setup.ps.as_ref());
        let (coef, penalties) = match self.lambda {
            Lambda::Fixed { t: lt, s: ls } => {
                let a = Mat::from_fn(k, k, |i, j| {
                    g[(i, j)] + lt * pen_t[(i, j)] + ls * pen_s[(i, j)]
                });
                let llt = a
                    .llt(Side::Lower)
                    .map_err(|e| SurfaceError::Numerical(format!("Cholesky failed: {e:?}")))?;
                let pen = ColumnPenalty {
                    lambda_t: lt,
                    lambda_s: ls,
                    edf: None,
                    gcv: None,
                };
                (llt.solve(&bty), vec![pen; m])
            }
            Lambda::Gcv => {
                let ratio = self.isotropic_ratio();
                let pen = Mat::from_fn(k, k, |i, j| pen_t[(i, j)] + ratio * pen_s[(i, j)]);
                let (kappa, u) = generalised_eigen(g.as_ref(), pen.as_ref())?;
                let mut z = Mat::<f64>::zeros(k, m);
                matmul(
                    z.as_mut(),
                    Accum::Replace,
                    u.transpose(),
                    bty.as_ref(),
                    1.0,
                    Par::Seq,
                );
                let mut penalties = Vec::with_capacity(m);
                for c in 0..m {
                    let z2: Vec<f64> = z.col(c).iter().map(|v| v * v).collect();
                    let rss0 = (acc.yy[c] - z2.iter().sum::<f64>()).max(0.0);
                    let crit = Criterion {
                        kappa: &kappa,
                        z2: &z2,
                        rss0,
                        n: n as f64,
                    };
                    let choice = crit.minimise();
                    for (i, &kap) in kappa.iter().enumerate() {
                        z[(i, c)] /= 1.0 + choice.lambda * kap;
                    }
                    penalties.push(ColumnPenalty {
                        lambda_t: choice.lambda,
                        lambda_s: ratio * choice.lambda,
                        edf: Some(choice.edf),
                        gcv: Some(choice.score),
                    });
                }
                let mut coef = Mat::<f64>::zeros(k, m);
                matmul(
                    coef.as_mut(),
                    Accum::Replace,
                    u.as_ref(),
                    z.as_ref(),
                    1.0,
                    Par::Seq,
                );
                (coef, penalties)
            }
        };
        let coefficients: Vec<f64> = (0..k)
            .flat_map(|i| (0..m).map(move |c| (i, c)))
            .map(|(i, c)| coef[(i, c)] + mean[c])
            .collect();
        let mut surface = PSplineSurface {
            domain,
            bt: setup.bt,
            bs: setup.bs,
            n_values: m,
            coefficients,
            rmse: vec![0.0; m],
            penalties,
        };
        surface.rmse = scattered_rmse(&surface, t, s, values)?;
        Ok(surface)
    }

    /// Fits gridded data (see [`Smoother::fit_grid`]) through the Kronecker
    /// structure: O(n_t k_t^2 + n_s k_s^2 + k_t^3 + k_s^3) set-up, then
    /// O(k_t k_s) per trial penalty and value column.
    pub fn fit_grid_surface(
        &self,
        ts: &[f64],
        ss: &[f64],
        values: &[f64],
        n_values: usize,
    ) -> Result<PSplineSurface, SurfaceError> {
        let setup = self.setup()?;
        check_grid(ts, ss, values, n_values)?;
        let bounds = |x: &[f64]| {
            x.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                })
        };
        let ((t_min, t_max), (s_min, s_max)) = (bounds(ts), bounds(ss));
        let domain = Domain {
            t_min,
            t_max,
            s_min,
            s_max,
        };
        let needed = self.needed_points(&setup);
        let distinct = distinct_count(ts).saturating_mul(distinct_count(ss));
        if distinct < needed {
            return Err(SurfaceError::Underdetermined {
                distinct,
                terms: needed,
            });
        }
        let (nt, ns, m) = (ts.len(), ss.len(), n_values);
        // The data as a (t, s) grid: each point holds its `m` values.
        let cells = Grid::new(nt, ns, values.chunks_exact(m).collect::<Vec<&[f64]>>())
            .map_err(|e| SurfaceError::Shape(format!("grid values: {e}")))?;
        let (kt, ks) = (setup.bt.len(), setup.bs.len());
        let u: Vec<f64> = ts.iter().map(|&x| domain.map_t(x).0).collect();
        let v: Vec<f64> = ss.iter().map(|&x| domain.map_s(x).0).collect();
        let bt = setup.bt.design(&u);
        let bs = setup.bs.design(&v);
        let gram = |b: &Mat<f64>| {
            let mut g = Mat::<f64>::zeros(b.ncols(), b.ncols());
            matmul(
                g.as_mut(),
                Accum::Replace,
                b.transpose(),
                b.as_ref(),
                1.0,
                Par::Seq,
            );
            guard(&mut g);
            g
        };
        let (gt, gs) = (gram(&bt), gram(&bs));
        let (at, ut) = generalised_eigen(gt.as_ref(), setup.pt.as_ref())?;
        let (as_, us) = generalised_eigen(gs.as_ref(), setup.ps.as_ref())?;
        let ft = &bt * &ut; // nt x kt
        let fs = &bs * &us; // ns x ks
        // Penalty eigenvalues: lambda_t a_i / n_s + lambda_s b_j / n_t.
        let et: Vec<f64> = at.iter().map(|a| a / ns as f64).collect();
        let es: Vec<f64> = as_.iter().map(|b| b / nt as f64).collect();
        let ratio = self.isotropic_ratio();
        // Eigenvalues of the penalty on the kt x ks coefficient grid.
        let kappa = Grid::from_fn(kt, ks, |a, b| et[a] + ratio * es[b]);
        // Per value column: its centred coefficient matrix and its mean.
        let mut centred: Vec<(Mat<f64>, f64)> = Vec::with_capacity(m);
        let mut penalties = Vec::with_capacity(m);
        let mut rmse = Vec::with_capacity(m);
        for c in 0..m {
            let mean = cells.iter().map(|v| v[c]).sum::<f64>() / cells.len() as f64;
            let y = Mat::from_fn(nt, ns, |i, j| cells.at(i, j)[c] - mean);
            let yy = y.squared_norm_l2();
            let z = ft.transpose() * &y * &fs; // kt x ks
            let (den, pen) = match self.lambda {
                Lambda::Fixed { t: lt, s: ls } => {
                    let den = Mat::from_fn(kt, ks, |i, j| 1.0 + lt * et[i] + ls * es[j]);
                    let edf = den
                        .col_iter()
                        .flat_map(|col| col.iter().map(|d| 1.0 / d).collect::<Vec<_>>())
                        .sum();
                    let pen = ColumnPenalty {
                        lambda_t: lt,
                        lambda_s: ls,
                        edf: Some(edf),
                        gcv: None,
                    };
                    (den, pen)
                }
                Lambda::Gcv => {
                    let z2 = Grid::from_fn(kt, ks, |a, b| z[(a, b)] * z[(a, b)]);
                    let rss0 = (yy - z2.iter().sum::<f64>()).max(0.0);
                    let crit = Criterion {
                        kappa: kappa.as_slice(),
                        z2: z2.as_slice(),
                        rss0,
                        n: cells.len() as f64,
                    };
                    let ch = crit.minimise();
                    let den = Mat::from_fn(kt, ks, |a, b| 1.0 + ch.lambda * kappa[(a, b)]);
                    let pen = ColumnPenalty {
                        lambda_t: ch.lambda,
                        lambda_s: ratio * ch.lambda,
                        edf: Some(ch.edf),
                        gcv: Some(ch.score),
                    };
                    (den, pen)
                }
            };
            let w = Mat::from_fn(kt, ks, |i, j| z[(i, j)] / den[(i, j)]);
            let cm = &ut * &w * us.transpose(); // kt x ks, centred
            let fitted = &bt * &cm * bs.transpose(); // nt x ns
            let mut rss = 0.0;
            for j in 0..ns {
                for i in 0..nt {
                    let r = y[(i, j)] - fitted[(i, j)];
                    rss += r * r;
                }
            }
            rmse.push((rss / cells.len() as f64).sqrt());
            centred.push((cm, mean));
            penalties.push(pen);
        }
        // Stored row-major over the coefficient grid, the m values of a cell
        // together ([`PSplineSurface::coefficients`]).
        let coefficient_grid = Grid::from_fn(kt, ks, |a, b| (a, b));
        let coefficients: Vec<f64> = coefficient_grid
            .iter()
            .flat_map(|&(a, b)| centred.iter().map(move |(cm, mean)| cm[(a, b)] + mean))
            .collect();
        Ok(PSplineSurface {
            domain,
            bt: setup.bt,
            bs: setup.bs,
            n_values: m,
            coefficients,
            rmse,
            penalties,
        })
    }
}

impl Smoother for PSplineSmoother {
    fn fit(
        &self,
        t: &[f64],
        s: &[f64],
        values: MatRef<'_, f64>,
    ) -> Result<Box<dyn Surface>, SurfaceError> {
        Ok(Box::new(self.fit_surface(t, s, values)?))
    }

    fn fit_grid(
        &self,
        ts: &[f64],
        ss: &[f64],
        values: &[f64],
        n_values: usize,
    ) -> Result<Box<dyn Surface>, SurfaceError> {
        Ok(Box::new(self.fit_grid_surface(ts, ss, values, n_values)?))
    }
}

/// Adds GUARD_RIDGE times the largest diagonal entry to the diagonal.
fn guard(g: &mut Mat<f64>) {
    let top = (0..g.nrows()).map(|i| g[(i, i)]).fold(0.0f64, f64::max);
    let eps = if top > 0.0 {
        GUARD_RIDGE * top
    } else {
        GUARD_RIDGE
    };
    for i in 0..g.nrows() {
        g[(i, i)] += eps;
    }
}

/// Generalised symmetric eigenproblem P u = kappa G u with G positive
/// definite: returns kappa (nondecreasing, clamped at 0) and U with
/// U^T G U = I, U^T P U = diag(kappa).
fn generalised_eigen(
    g: MatRef<'_, f64>,
    p: MatRef<'_, f64>,
) -> Result<(Vec<f64>, Mat<f64>), SurfaceError> {
    let llt = g.llt(Side::Lower).map_err(|e| {
        SurfaceError::Numerical(format!("Gram matrix not positive definite: {e:?}"))
    })?;
    let l = llt.L();
    let mut x = p.to_owned();
    l.solve_lower_triangular_in_place(x.as_mut()); // L^-1 P
    let mut mt = x.transpose().to_owned(); // P L^-T
    l.solve_lower_triangular_in_place(mt.as_mut()); // L^-1 P L^-T
    let n = mt.nrows();
    let sym = Mat::from_fn(n, n, |i, j| 0.5 * (mt[(i, j)] + mt[(j, i)]));
    let evd = sym
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| SurfaceError::Numerical(format!("eigen-decomposition failed: {e:?}")))?;
    let kappa: Vec<f64> = evd
        .S()
        .column_vector()
        .iter()
        .map(|&k| k.max(0.0))
        .collect();
    let mut u = evd.U().to_owned();
    l.transpose().solve_upper_triangular_in_place(u.as_mut()); // L^-T V
    Ok((kappa, u))
}

/// Number of distinct values.
fn distinct_count(x: &[f64]) -> usize {
    let mut v: Vec<u64> = x.iter().map(|&a| (a + 0.0).to_bits()).collect();
    v.sort_unstable();
    v.dedup();
    v.len()
}

/// RMSE of each value column over the data rows.
fn scattered_rmse(
    surface: &PSplineSurface,
    t: &[f64],
    s: &[f64],
    values: MatRef<'_, f64>,
) -> Result<Vec<f64>, SurfaceError> {
    use rayon::prelude::*;
    let (n, m) = (t.len(), values.ncols());
    let parts: Vec<Result<Vec<f64>, SurfaceError>> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut fit = vec![0.0; m];
            let mut ss = vec![0.0; m];
            for r in c * CHUNK..((c + 1) * CHUNK).min(n) {
                surface.eval(t[r], s[r], &mut fit)?;
                for (k, (acc, &f)) in ss.iter_mut().zip(&fit).enumerate() {
                    let d = values[(r, k)] - f;
                    *acc += d * d;
                }
            }
            Ok(ss)
        })
        .collect();
    let mut total = vec![0.0; m];
    for p in parts {
        for (a, b) in total.iter_mut().zip(p?) {
            *a += b;
        }
    }
    Ok(total.iter().map(|v| (v / n as f64).sqrt()).collect())
}

#[cfg(all(test, feature = "serde"))]
mod tests {
    use super::*;

    /// 23 x 9 points (s unevenly spaced) with 3 value columns: smooth
    /// surfaces plus a deterministic ripple.
    fn gridded() -> (Vec<f64>, Vec<f64>, Vec<f64>, usize) {
        let (nt, ns, m) = (23usize, 9usize, 3usize);
        let ts: Vec<f64> = (0..nt).map(|i| i as f64 / (nt - 1) as f64).collect();
        let ss: Vec<f64> = (0..ns)
            .map(|j| (j as f64 / (ns - 1) as f64).powf(1.3))
            .collect();
        let mut values = Vec::with_capacity(nt * ns * m);
        for (i, &t) in ts.iter().enumerate() {
            for (j, &s) in ss.iter().enumerate() {
                for c in 0..m {
                    let wobble = (((i * 31 + j * 17 + c * 7) % 13) as f64 - 6.0) * 1e-3;
                    values.push(
                        (3.0 * t + c as f64).sin() * (1.0 + s * s)
                            + 0.2 * c as f64 * t * s
                            + wobble,
                    );
                }
            }
        }
        (ts, ss, values, m)
    }

    /// The grid fit is bit for bit what it was before its input and output
    /// were indexed through `ts_grid::Grid`: the stored fits (fixed weights,
    /// and GCV) were written by the previous code, with flat `i * ns + j`
    /// indexing, from the same data, as `serde_json::to_value` of each fit.
    /// The comparison is on that text: serde_json writes the shortest
    /// decimal that reads back to the same f64 (so equal text is equal bits),
    /// but its default reader may miss by one unit in the last place, so the
    /// stored numbers are not read back as floats.
    #[test]
    fn grid_fit_matches_the_stored_fits_bit_for_bit() {
        let stored = include_str!("../tests/data/pspline_grid_fits.json").trim_end();
        let (ts, ss, values, m) = gridded();
        let mut fixed = PSplineSmoother::new(7, 4);
        fixed.lambda = Lambda::Fixed { t: 0.3, s: 0.05 };
        let fits: Vec<serde_json::Value> = [fixed, PSplineSmoother::new(9, 3)]
            .iter()
            .map(|sm| {
                let fit = sm.fit_grid_surface(&ts, &ss, &values, m).expect("fit");
                serde_json::to_value(fit.to_fitted()).expect("serialise")
            })
            .collect();
        let text = serde_json::to_string(&fits).expect("serialise");
        assert!(text == stored, "the fits differ from the stored ones");
    }
}
