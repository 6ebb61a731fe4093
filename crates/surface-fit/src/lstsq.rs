//! Dense least squares for a tall design A (N x T, T small) and many value
//! columns: Cholesky of the column-scaled Gram matrix with one step of
//! iterative refinement (the corrected semi-normal equations), falling back to
//! a column-pivoted Householder QR when the Gram matrix is not well
//! conditioned. Optional ridge: minimises ||A x - y||^2 + ridge ||x||^2.

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::{Solve, SolveLstsq};
use faer::{Accum, Mat, MatRef, Par, Side};

/// Condition number of the scaled Gram matrix up to which the semi-normal
/// equations (plus refinement) are used; beyond it, QR on A itself.
const GRAM_COND_LIMIT: f64 = 1e10;
/// Smallest |R_jj| / |R_11| of the pivoted QR accepted as full rank.
const QR_RANK_TOL: f64 = 1e-12;

/// Why a least-squares problem was refused.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum LstsqFailure {
    /// The design has (numerically) dependent columns; the text says how badly.
    RankDeficient(String),
}

/// Rows per block of the design: a block (here at most 2048 x 441) stays in
/// cache while its Gram contribution is formed.
pub(crate) const BLOCK_ROWS: usize = 2048;

/// A tall design matrix produced block by block (rows `start..end`), so that
/// it never has to be stored whole and blocks can be formed in parallel.
pub(crate) trait BlockDesign: Sync {
    /// Number of rows N.
    fn nrows(&self) -> usize;
    /// Number of columns T.
    fn ncols(&self) -> usize;
    /// Rows `start..end` of the design.
    fn block(&self, start: usize, end: usize) -> Mat<f64>;
}

/// Applies `f` to every row block in parallel and sums the results in block
/// order (deterministic whatever the thread count).
pub(crate) fn sum_blocks<D, F>(design: &D, rows: usize, cols: usize, f: F) -> Mat<f64>
where
    D: BlockDesign + ?Sized,
    F: Fn(usize, usize, MatRef<'_, f64>) -> Mat<f64> + Sync,
{
    use rayon::prelude::*;
    let n = design.nrows();
    let parts: Vec<Mat<f64>> = (0..n.div_ceil(BLOCK_ROWS))
        .into_par_iter()
        .map(|b| {
            let (start, end) = (b * BLOCK_ROWS, ((b + 1) * BLOCK_ROWS).min(n));
            let block = design.block(start, end);
            f(start, end, block.as_ref())
        })
        .collect();
    let mut total = Mat::<f64>::zeros(rows, cols);
    for p in &parts {
        total += p;
    }
    total
}

/// Solves min ||A X - Y||^2 + ridge ||X||^2 column by column; returns X (T x m).
pub(crate) fn solve<D: BlockDesign + ?Sized>(
    a: &D,
    y: MatRef<'_, f64>,
    ridge: f64,
) -> Result<Mat<f64>, LstsqFailure> {
    let (nt, m) = (a.ncols(), y.ncols());
    let par = Par::Seq;
    // One pass: [A^T A | A^T Y] block by block.
    let both = sum_blocks(a, nt, nt + m, |start, end, blk| {
        let mut out = Mat::<f64>::zeros(nt, nt + m);
        let (g, b) = out.as_mut().split_at_col_mut(nt);
        matmul(g, Accum::Replace, blk.transpose(), blk, 1.0, par);
        let yb = y.subrows(start, end - start);
        matmul(b, Accum::Replace, blk.transpose(), yb, 1.0, par);
        out
    });
    let mut gram = both.subcols(0, nt).to_owned();
    let aty = both.subcols(nt, m).to_owned();
    for j in 0..nt {
        gram[(j, j)] += ridge;
    }
    // Jacobi scaling: unit diagonal, so the condition estimate is meaningful.
    let mut scale = vec![0.0; nt];
    for (j, sc) in scale.iter_mut().enumerate() {
        let d = gram[(j, j)];
        if d.is_nan() || d <= 0.0 {
            return Err(LstsqFailure::RankDeficient(format!(
                "basis function {j} is zero at every data point"
            )));
        }
        *sc = 1.0 / d.sqrt();
    }
    let gs = Mat::from_fn(nt, nt, |i, j| gram[(i, j)] * scale[i] * scale[j]);
    let eig = gs
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|e| LstsqFailure::RankDeficient(format!("eigenvalues failed: {e:?}")))?;
    let (lo, hi) = (
        eig.first().copied().unwrap_or(0.0),
        eig.last().copied().unwrap_or(0.0),
    );
    let cond = if lo > 0.0 { hi / lo } else { f64::INFINITY };
    if cond <= GRAM_COND_LIMIT
        && let Ok(llt) = gs.llt(Side::Lower)
    {
        return Ok(semi_normal(a, y, aty, ridge, &llt, &scale));
    }
    let whole = a.block(0, a.nrows());
    qr_path(whole.as_ref(), y, ridge, &scale)
}

/// Corrected semi-normal equations: x0 = G^-1 A^T y, then one refinement
/// x = x0 + G^-1 (A^T (y - A x0) - ridge x0).
fn semi_normal<D: BlockDesign + ?Sized>(
    a: &D,
    y: MatRef<'_, f64>,
    aty: Mat<f64>,
    ridge: f64,
    llt: &faer::linalg::solvers::Llt<f64>,
    scale: &[f64],
) -> Mat<f64> {
    let par = Par::Seq;
    let (nt, m) = (a.ncols(), y.ncols());
    let solve_scaled = |rhs: &Mat<f64>| -> Mat<f64> {
        let scaled = Mat::from_fn(nt, m, |i, k| rhs[(i, k)] * scale[i]);
        let z = llt.solve(&scaled);
        Mat::from_fn(nt, m, |i, k| z[(i, k)] * scale[i])
    };
    let mut x = solve_scaled(&aty);
    let mut g = sum_blocks(a, nt, m, |start, end, blk| {
        let mut r = y.subrows(start, end - start).to_owned();
        matmul(r.as_mut(), Accum::Add, blk, x.as_ref(), -1.0, par);
        let mut out = Mat::<f64>::zeros(nt, m);
        matmul(
            out.as_mut(),
            Accum::Replace,
            blk.transpose(),
            r.as_ref(),
            1.0,
            par,
        );
        out
    });
    if ridge != 0.0 {
        for k in 0..m {
            for i in 0..nt {
                g[(i, k)] -= ridge * x[(i, k)];
            }
        }
    }
    let dx = solve_scaled(&g);
    x += &dx;
    x
}

/// Column-pivoted QR on the scaled (and, with a ridge, augmented) design.
fn qr_path(
    a: MatRef<'_, f64>,
    y: MatRef<'_, f64>,
    ridge: f64,
    scale: &[f64],
) -> Result<Mat<f64>, LstsqFailure> {
    let (n, nt, m) = (a.nrows(), a.ncols(), y.ncols());
    let extra = if ridge > 0.0 { nt } else { 0 };
    let root = ridge.max(0.0).sqrt();
    let aug = Mat::from_fn(n + extra, nt, |i, j| {
        if i < n {
            a[(i, j)] * scale[j]
        } else if i - n == j {
            root * scale[j]
        } else {
            0.0
        }
    });
    let rhs = Mat::from_fn(n + extra, m, |i, k| if i < n { y[(i, k)] } else { 0.0 });
    let qr = aug.col_piv_qr();
    let r = qr.thin_R();
    let diag = (0..nt.min(r.nrows())).map(|j| r[(j, j)].abs());
    let (rmax, rmin) = diag.fold((0.0f64, f64::INFINITY), |(hi, lo), d| {
        (hi.max(d), lo.min(d))
    });
    let full_rank = rmin > QR_RANK_TOL * rmax;
    if r.nrows() < nt || !full_rank {
        return Err(LstsqFailure::RankDeficient(format!(
            "smallest/largest pivot of the QR factor {:.1e}",
            if rmax > 0.0 { rmin / rmax } else { 0.0 }
        )));
    }
    let xs = qr.solve_lstsq(&rhs);
    Ok(Mat::from_fn(nt, m, |i, k| xs[(i, k)] * scale[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Dense(Mat<f64>);
    impl BlockDesign for Dense {
        fn nrows(&self) -> usize {
            self.0.nrows()
        }
        fn ncols(&self) -> usize {
            self.0.ncols()
        }
        fn block(&self, start: usize, end: usize) -> Mat<f64> {
            self.0.subrows(start, end - start).to_owned()
        }
    }

    fn vander(x: &[f64], deg: usize) -> Dense {
        Dense(Mat::from_fn(x.len(), deg + 1, |i, j| x[i].powi(j as i32)))
    }

    #[test]
    fn recovers_exact_coefficients_on_both_paths() {
        let x: Vec<f64> = (0..5000).map(|i| (i % 50) as f64 / 49.0).collect();
        // Monomials on [0, 1], degree 3: well conditioned enough for CSNE.
        let a = vander(&x, 3);
        let y = Mat::from_fn(5000, 1, |i, _| 1.0 - 2.0 * x[i] + 0.5 * x[i].powi(3));
        let c = solve(&a, y.as_ref(), 0.0).unwrap();
        for (got, want) in [c[(0, 0)], c[(1, 0)], c[(2, 0)], c[(3, 0)]]
            .iter()
            .zip([1.0, -2.0, 0.0, 0.5])
        {
            assert!((got - want).abs() < 1e-10, "{got} vs {want}");
        }
        // Degree 12 monomials on [0, 1]: badly conditioned, takes the QR path.
        let a = vander(&x, 12);
        let y = Mat::from_fn(5000, 1, |i, _| x[i].powi(7));
        let c = solve(&a, y.as_ref(), 0.0).unwrap();
        let fit: f64 = (0..13).map(|j| c[(j, 0)] * 0.3f64.powi(j as i32)).sum();
        assert!((fit - 0.3f64.powi(7)).abs() < 1e-8);
    }

    #[test]
    fn rank_deficiency_is_refused_and_ridge_cures_it() {
        let a = Dense(Mat::from_fn(10, 2, |i, _| i as f64)); // two equal columns
        let y = Mat::from_fn(10, 1, |i, _| 2.0 * i as f64);
        assert!(matches!(
            solve(&a, y.as_ref(), 0.0),
            Err(LstsqFailure::RankDeficient(_))
        ));
        let c = solve(&a, y.as_ref(), 1e-6).unwrap();
        assert!((c[(0, 0)] - 1.0).abs() < 1e-6 && (c[(1, 0)] - 1.0).abs() < 1e-6);
    }
}
