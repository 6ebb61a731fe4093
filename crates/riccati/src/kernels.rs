//! Small dense kernels over faer with preallocated workspaces: matrix products
//! into existing storage, LU and Cholesky factorisations that reuse their
//! buffers, symmetrisation and norms. Nothing here allocates after `new`.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt;
use faer::linalg::lu::partial_pivoting as plu;
use faer::linalg::matmul::matmul;
use faer::perm::PermRef;
use faer::{Accum, Mat, MatMut, MatRef, Par};

/// `dst = a * b`.
#[inline]
pub(crate) fn mm(dst: MatMut<'_, f64>, a: MatRef<'_, f64>, b: MatRef<'_, f64>) {
    matmul(dst, Accum::Replace, a, b, 1.0, Par::Seq);
}

/// `dst += alpha * a * b`.
#[inline]
pub(crate) fn mm_add(dst: MatMut<'_, f64>, a: MatRef<'_, f64>, b: MatRef<'_, f64>, alpha: f64) {
    matmul(dst, Accum::Add, a, b, alpha, Par::Seq);
}

/// Replaces a square matrix by its symmetric part `(M + Mᵀ) / 2`.
pub(crate) fn symmetrize(mut m: MatMut<'_, f64>) {
    let n = m.nrows().min(m.ncols());
    for j in 0..n {
        for i in (j + 1)..n {
            let v = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
}

/// Largest absolute entry (0 for an empty matrix, NaN if any entry is NaN).
pub(crate) fn max_abs(m: MatRef<'_, f64>) -> f64 {
    let mut r = 0.0_f64;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let v = m[(i, j)].abs();
            if v.is_nan() {
                return f64::NAN;
            }
            r = r.max(v);
        }
    }
    r
}

/// Frobenius norm.
pub(crate) fn fro(m: MatRef<'_, f64>) -> f64 {
    m.norm_l2()
}

/// Whether every entry is finite.
pub(crate) fn all_finite(m: MatRef<'_, f64>) -> bool {
    (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m[(i, j)].is_finite()))
}

/// Reusable LU factorisation with partial pivoting of an `n x n` matrix.
pub(crate) struct Lu {
    lu: Mat<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    buf: MemBuffer,
}

impl Lu {
    /// Workspace for `n x n` matrices and right-hand sides of up to `max_rhs` columns.
    pub(crate) fn new(n: usize, max_rhs: usize) -> Self {
        let req = StackReq::any_of(&[
            plu::factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default()),
            plu::solve::solve_in_place_scratch::<usize, f64>(n, max_rhs.max(1), Par::Seq),
            plu::solve::solve_transpose_in_place_scratch::<usize, f64>(n, max_rhs.max(1), Par::Seq),
        ]);
        Self {
            lu: Mat::zeros(n, n),
            perm: vec![0; n],
            perm_inv: vec![0; n],
            buf: MemBuffer::new(req),
        }
    }

    /// Factors `a`. Returns the ratio of the smallest to the largest pivot
    /// magnitude (a cheap singularity indicator), or `None` when a pivot is zero
    /// or not finite.
    pub(crate) fn factor(&mut self, a: MatRef<'_, f64>) -> Option<f64> {
        self.lu.copy_from(a);
        let stack = MemStack::new(&mut self.buf);
        let _ = plu::factor::lu_in_place(
            self.lu.as_mut(),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            stack,
            Default::default(),
        );
        let n = self.lu.nrows();
        let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
        for i in 0..n {
            let u = self.lu[(i, i)].abs();
            if !u.is_finite() {
                return None;
            }
            lo = lo.min(u);
            hi = hi.max(u);
        }
        if n == 0 {
            return Some(1.0);
        }
        if lo == 0.0 { None } else { Some(lo / hi) }
    }

    /// Natural log of |det| of the last factored matrix.
    pub(crate) fn log_abs_det(&self) -> f64 {
        (0..self.lu.nrows())
            .map(|i| self.lu[(i, i)].abs().ln())
            .sum()
    }

    /// `rhs = A⁻¹ rhs` with the last factored `A`.
    pub(crate) fn solve_in_place(&mut self, rhs: MatMut<'_, f64>) {
        let stack = MemStack::new(&mut self.buf);
        let perm = PermRef::new_checked(&self.perm, &self.perm_inv, self.lu.nrows());
        plu::solve::solve_in_place(
            self.lu.as_ref(),
            self.lu.as_ref(),
            perm,
            rhs,
            Par::Seq,
            stack,
        );
    }

    /// `rhs = A⁻ᵀ rhs` with the last factored `A`.
    pub(crate) fn solve_transpose_in_place(&mut self, rhs: MatMut<'_, f64>) {
        let stack = MemStack::new(&mut self.buf);
        let perm = PermRef::new_checked(&self.perm, &self.perm_inv, self.lu.nrows());
        plu::solve::solve_transpose_in_place(
            self.lu.as_ref(),
            self.lu.as_ref(),
            perm,
            rhs,
            Par::Seq,
            stack,
        );
    }
}

/// Reusable Cholesky factorisation `A = L Lᵀ` of a symmetric positive definite matrix.
pub(crate) struct Chol {
    l: Mat<f64>,
    buf: MemBuffer,
}

impl Chol {
    /// Workspace for `n x n` matrices.
    pub(crate) fn new(n: usize) -> Self {
        let req = llt::factor::cholesky_in_place_scratch::<f64>(n, Par::Seq, Default::default());
        Self {
            l: Mat::zeros(n, n),
            buf: MemBuffer::new(req),
        }
    }

    /// Factors `a` (reads its lower triangle). `false` when `a` is not
    /// numerically positive definite.
    pub(crate) fn factor(&mut self, a: MatRef<'_, f64>) -> bool {
        self.l.copy_from(a);
        self.factor_stored()
    }

    /// Factors `a + shift I`.
    pub(crate) fn factor_shifted(&mut self, a: MatRef<'_, f64>, shift: f64) -> bool {
        self.l.copy_from(a);
        for i in 0..self.l.nrows() {
            self.l[(i, i)] += shift;
        }
        self.factor_stored()
    }

    fn factor_stored(&mut self) -> bool {
        let stack = MemStack::new(&mut self.buf);
        let ok = llt::factor::cholesky_in_place(
            self.l.as_mut(),
            Default::default(),
            Par::Seq,
            stack,
            Default::default(),
        )
        .is_ok();
        ok && (0..self.l.nrows()).all(|i| self.l[(i, i)].is_finite() && self.l[(i, i)] > 0.0)
    }

    /// `rhs = A⁻¹ rhs` with the last factored `A`.
    pub(crate) fn solve_in_place(&mut self, rhs: MatMut<'_, f64>) {
        let stack = MemStack::new(&mut self.buf);
        llt::solve::solve_in_place(self.l.as_ref(), rhs, Par::Seq, stack);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn lu_solves_and_detects_singular() {
        let a = mat![[4.0, 1.0, 0.5], [2.0, -3.0, 1.0], [0.0, 1.0, 2.0]];
        let mut lu = Lu::new(3, 2);
        assert!(lu.factor(a.as_ref()).is_some());
        let b = mat![[1.0, 0.0], [2.0, 1.0], [3.0, -1.0]];
        let mut x = b.clone();
        lu.solve_in_place(x.as_mut());
        assert!((&a * &x - &b).norm_max() < 1e-14);
        let mut y = b.clone();
        lu.solve_transpose_in_place(y.as_mut());
        assert!((a.transpose() * &y - &b).norm_max() < 1e-14);
        let det = a.determinant().abs().ln();
        assert!((lu.log_abs_det() - det).abs() < 1e-12);
        let s = mat![[1.0, 2.0], [2.0, 4.0]];
        let mut lu2 = Lu::new(2, 1);
        assert!(lu2.factor(s.as_ref()).is_none());
    }

    #[test]
    fn chol_solves_and_rejects_indefinite() {
        let a = mat![[4.0, 1.0], [1.0, 3.0]];
        let mut c = Chol::new(2);
        assert!(c.factor(a.as_ref()));
        let b = mat![[1.0], [2.0]];
        let mut x = b.clone();
        c.solve_in_place(x.as_mut());
        assert!((&a * &x - &b).norm_max() < 1e-14);
        let bad = mat![[1.0, 2.0], [2.0, 1.0]];
        assert!(!c.factor(bad.as_ref()));
        assert!(c.factor_shifted(mat![[0.0, 0.0], [0.0, 1.0]].as_ref(), 1e-10));
    }
}
