//! Small dense kernels with preallocated workspaces: faer matrix products into
//! existing storage, hand-written LU and Cholesky factorisations for the small
//! orders of LQR problems that reuse their buffers, symmetrisation and norms.
//! Nothing here allocates after `new`.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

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

/// Reusable LU factorisation with partial pivoting of an `n x n` matrix
/// (hand-written for the small orders of LQR problems: faer's general LU
/// costs about 1.4 µs at n = 8, this one a fraction of that).
pub(crate) struct Lu {
    n: usize,
    lu: Vec<f64>,
    piv: Vec<usize>,
    col: Vec<f64>,
}

impl Lu {
    /// Workspace for `n x n` matrices (any number of right-hand sides).
    pub(crate) fn new(n: usize, _max_rhs: usize) -> Self {
        Self {
            n,
            lu: vec![0.0; n * n],
            piv: vec![0; n],
            col: vec![0.0; n],
        }
    }

    /// Factors `a` (`n x n`). Returns the ratio of the smallest to the largest
    /// pivot magnitude (a cheap singularity indicator), or `None` when a pivot
    /// is zero or not finite.
    pub(crate) fn factor(&mut self, a: MatRef<'_, f64>) -> Option<f64> {
        let n = self.n;
        if a.nrows() != n || a.ncols() != n {
            return None;
        }
        for (j, col) in self.lu.chunks_exact_mut(n.max(1)).enumerate().take(n) {
            for (i, x) in col.iter_mut().enumerate() {
                *x = a[(i, j)];
            }
        }
        let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
        for k in 0..n {
            let (mut p, mut best) = (k, -1.0);
            for i in k..n {
                let v = self.lu[i + k * n].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if !(best.is_finite() && best > 0.0) {
                return None;
            }
            self.piv[k] = p;
            if p != k {
                for j in 0..n {
                    self.lu.swap(k + j * n, p + j * n);
                }
            }
            let pivot = self.lu[k + k * n];
            lo = lo.min(best);
            hi = hi.max(best);
            for i in (k + 1)..n {
                self.lu[i + k * n] /= pivot;
            }
            let (left, right) = self.lu.split_at_mut((k + 1) * n);
            let lcol = &left[k * n..(k + 1) * n];
            for rcol in right.chunks_exact_mut(n) {
                let f = rcol[k];
                if f != 0.0 {
                    for i in (k + 1)..n {
                        rcol[i] -= lcol[i] * f;
                    }
                }
            }
        }
        if n == 0 { Some(1.0) } else { Some(lo / hi) }
    }

    /// Natural log of |det| of the last factored matrix.
    pub(crate) fn log_abs_det(&self) -> f64 {
        (0..self.n)
            .map(|k| self.lu[k + k * self.n].abs().ln())
            .sum()
    }

    /// `rhs = A⁻¹ rhs` with the last factored `A`.
    pub(crate) fn solve_in_place(&mut self, mut rhs: MatMut<'_, f64>) {
        let n = self.n;
        let lu = &self.lu;
        let x = &mut self.col;
        for c in 0..rhs.ncols() {
            for (i, xi) in x.iter_mut().enumerate() {
                *xi = rhs[(i, c)];
            }
            for k in 0..n {
                x.swap(k, self.piv[k]);
            }
            for k in 0..n {
                let xk = x[k];
                if xk != 0.0 {
                    for i in (k + 1)..n {
                        x[i] -= lu[i + k * n] * xk;
                    }
                }
            }
            for k in (0..n).rev() {
                x[k] /= lu[k + k * n];
                let xk = x[k];
                for i in 0..k {
                    x[i] -= lu[i + k * n] * xk;
                }
            }
            for (i, xi) in x.iter().enumerate() {
                rhs[(i, c)] = *xi;
            }
        }
    }

    /// `rhs = A⁻ᵀ rhs` with the last factored `A`.
    pub(crate) fn solve_transpose_in_place(&mut self, mut rhs: MatMut<'_, f64>) {
        let n = self.n;
        let lu = &self.lu;
        let x = &mut self.col;
        for c in 0..rhs.ncols() {
            for (i, xi) in x.iter_mut().enumerate() {
                *xi = rhs[(i, c)];
            }
            // Uᵀ y = b
            for k in 0..n {
                let mut s = x[k];
                for i in 0..k {
                    s -= lu[i + k * n] * x[i];
                }
                x[k] = s / lu[k + k * n];
            }
            // Lᵀ z = y
            for k in (0..n).rev() {
                let mut s = x[k];
                for i in (k + 1)..n {
                    s -= lu[i + k * n] * x[i];
                }
                x[k] = s;
            }
            for k in (0..n).rev() {
                x.swap(k, self.piv[k]);
            }
            for (i, xi) in x.iter().enumerate() {
                rhs[(i, c)] = *xi;
            }
        }
    }
}

/// Reusable Cholesky factorisation `A = L Lᵀ` of a symmetric positive
/// definite matrix (hand-written, for small orders).
pub(crate) struct Chol {
    n: usize,
    l: Vec<f64>,
    col: Vec<f64>,
}

impl Chol {
    /// Workspace for `n x n` matrices.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            l: vec![0.0; n * n],
            col: vec![0.0; n],
        }
    }

    /// Factors `a` (reads its lower triangle). `false` when `a` is not
    /// numerically positive definite (or not `n x n`).
    pub(crate) fn factor(&mut self, a: MatRef<'_, f64>) -> bool {
        self.factor_shifted(a, 0.0)
    }

    /// Factors `a + shift I`.
    pub(crate) fn factor_shifted(&mut self, a: MatRef<'_, f64>, shift: f64) -> bool {
        let n = self.n;
        if a.nrows() != n || a.ncols() != n {
            return false;
        }
        for j in 0..n {
            for i in j..n {
                self.l[i + j * n] = a[(i, j)];
            }
            self.l[j + j * n] += shift;
        }
        // Left-looking, column by column.
        for j in 0..n {
            for k in 0..j {
                let f = self.l[j + k * n];
                if f != 0.0 {
                    for i in j..n {
                        self.l[i + j * n] -= self.l[i + k * n] * f;
                    }
                }
            }
            let d = self.l[j + j * n];
            if !(d.is_finite() && d > 0.0) {
                return false;
            }
            let s = d.sqrt();
            for i in j..n {
                self.l[i + j * n] /= s;
            }
        }
        true
    }

    /// `rhs = A⁻¹ rhs` with the last factored `A`.
    pub(crate) fn solve_in_place(&mut self, mut rhs: MatMut<'_, f64>) {
        let n = self.n;
        let l = &self.l;
        let x = &mut self.col;
        for c in 0..rhs.ncols() {
            for (i, xi) in x.iter_mut().enumerate() {
                *xi = rhs[(i, c)];
            }
            for k in 0..n {
                x[k] /= l[k + k * n];
                let xk = x[k];
                for i in (k + 1)..n {
                    x[i] -= l[i + k * n] * xk;
                }
            }
            for k in (0..n).rev() {
                let mut s = x[k];
                for i in (k + 1)..n {
                    s -= l[i + k * n] * x[i];
                }
                x[k] = s / l[k + k * n];
            }
            for (i, xi) in x.iter().enumerate() {
                rhs[(i, c)] = *xi;
            }
        }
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
