//! Input checks shared by every solver. Each returns the first problem found,
//! naming the matrix (and the entry) at fault.

use faer::MatRef;

use crate::RiccatiError;
use crate::kernels::{Chol, max_abs};

/// Relative tolerance of the symmetry test: `|M_ij - M_ji| <= SYM_TOL * max|M|`.
pub(crate) const SYM_TOL: f64 = 1e-10;
/// Relative shift of the semi-definiteness test: `M + PSD_SHIFT * max|M| * I`
/// must admit a Cholesky factor.
pub(crate) const PSD_SHIFT: f64 = 1e-10;

/// `m` must be non-empty, square, and finite; returns its order.
pub(crate) fn square(name: &str, m: MatRef<'_, f64>) -> Result<usize, RiccatiError> {
    nonempty(name, m)?;
    if m.nrows() != m.ncols() {
        return Err(RiccatiError::shape(
            name,
            m.nrows(),
            m.ncols(),
            "a square matrix".into(),
        ));
    }
    finite(name, m)?;
    Ok(m.nrows())
}

/// `m` must be `rows x cols` and finite; `why` explains the expectation.
pub(crate) fn shape(
    name: &str,
    m: MatRef<'_, f64>,
    rows: usize,
    cols: usize,
    why: &str,
) -> Result<(), RiccatiError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(RiccatiError::shape(
            name,
            m.nrows(),
            m.ncols(),
            format!("{rows}x{cols} ({why})"),
        ));
    }
    finite(name, m)
}

fn nonempty(name: &str, m: MatRef<'_, f64>) -> Result<(), RiccatiError> {
    if m.nrows() == 0 || m.ncols() == 0 {
        return Err(RiccatiError::Empty {
            name: name.to_string(),
        });
    }
    Ok(())
}

/// Every entry finite (the first offender in row-major order is named).
pub(crate) fn finite(name: &str, m: MatRef<'_, f64>) -> Result<(), RiccatiError> {
    if max_abs(m).is_finite() {
        return Ok(());
    }
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            let value = m[(i, j)];
            if !value.is_finite() {
                return Err(RiccatiError::NonFinite {
                    name: name.to_string(),
                    row: i,
                    col: j,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// Symmetric within [`SYM_TOL`] relative to the largest entry.
pub(crate) fn symmetric(name: &str, m: MatRef<'_, f64>) -> Result<(), RiccatiError> {
    symmetric_at_scale(name, m, max_abs(m))
}

/// [`symmetric`] with `scale = max|m|` already known.
fn symmetric_at_scale(name: &str, m: MatRef<'_, f64>, scale: f64) -> Result<(), RiccatiError> {
    let tol = SYM_TOL * scale;
    if let Some(c) = m.try_as_col_major()
        && m.nrows() == m.ncols()
    {
        let col = |j: usize| c.col(j).as_slice();
        let ok = (0..m.ncols()).all(|j| {
            let cj = col(j);
            ((j + 1)..m.nrows()).all(|i| (cj[i] - col(i)[j]).abs() <= tol)
        });
        if ok {
            return Ok(());
        }
    }
    for j in 0..m.ncols() {
        for i in (j + 1)..m.nrows() {
            let (a, b) = (m[(i, j)], m[(j, i)]);
            if (a - b).abs() > tol {
                return Err(RiccatiError::NotSymmetric {
                    name: name.to_string(),
                    row: i,
                    col: j,
                    a,
                    b,
                });
            }
        }
    }
    Ok(())
}

/// Symmetric positive semi-definite: symmetric, and `m + PSD_SHIFT max|m| I`
/// has a Cholesky factor (eigenvalues below about `-1e-10 max|m|` fail).
pub(crate) fn psd(name: &str, m: MatRef<'_, f64>, chol: &mut Chol) -> Result<(), RiccatiError> {
    let scale = max_abs(m);
    symmetric_at_scale(name, m, scale)?;
    if scale == 0.0 {
        return Ok(());
    }
    if chol.factor_shifted(m, PSD_SHIFT * scale) {
        Ok(())
    } else {
        Err(RiccatiError::NotPositiveSemiDefinite {
            name: name.to_string(),
        })
    }
}

/// Whether `m` would pass `shape(.., n, n, ..)` and [`psd`]: one pass for
/// the largest entry, the symmetry test and the factorisation, and no error
/// message built (the callers rerun the named checks only when this fails).
pub(crate) fn is_weight(m: MatRef<'_, f64>, n: usize, chol: &mut Chol) -> bool {
    if m.nrows() != n || m.ncols() != n {
        return false;
    }
    let scale = max_abs(m);
    if !scale.is_finite() || symmetric_at_scale("", m, scale).is_err() {
        return false;
    }
    scale == 0.0 || chol.factor_shifted(m, PSD_SHIFT * scale)
}

/// Symmetric positive definite: symmetric and has a Cholesky factor; `chol`
/// holds the factor afterwards.
pub(crate) fn pd(name: &str, m: MatRef<'_, f64>, chol: &mut Chol) -> Result<(), RiccatiError> {
    symmetric(name, m)?;
    if chol.factor(m) {
        Ok(())
    } else {
        Err(RiccatiError::NotPositiveDefinite {
            name: name.to_string(),
        })
    }
}

/// Checks `(A, B, R)` of any LQR problem: A square, B with A's rows, R square
/// of B's columns and positive definite. Returns `(n, m)`.
pub(crate) fn system(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    chol_r: &mut Chol,
) -> Result<(usize, usize), RiccatiError> {
    let n = square("A", a)?;
    nonempty("B", b)?;
    let m = b.ncols();
    shape("B", b, n, m, "A's rows by the number of controls")?;
    shape("R", r, m, m, "square, one row per column of B")?;
    pd("R", r, chol_r)?;
    Ok((n, m))
}

/// A finite, strictly positive scalar.
pub(crate) fn positive(name: &str, v: f64) -> Result<(), RiccatiError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(RiccatiError::invalid(name, v, "must be finite and > 0"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn detects_each_problem() {
        let mut c = Chol::new(2);
        let a = mat![[1.0, 2.0], [3.0, 4.0]];
        assert!(matches!(
            symmetric("Q", a.as_ref()),
            Err(RiccatiError::NotSymmetric { row: 1, col: 0, .. })
        ));
        let indefinite = mat![[1.0, 0.0], [0.0, -1e-3]];
        assert!(matches!(
            psd("Q", indefinite.as_ref(), &mut c),
            Err(RiccatiError::NotPositiveSemiDefinite { .. })
        ));
        let singular = mat![[1.0, 1.0], [1.0, 1.0]];
        assert!(psd("Q", singular.as_ref(), &mut c).is_ok());
        assert!(psd("Q", mat![[0.0, 0.0], [0.0, 0.0]].as_ref(), &mut c).is_ok());
        assert!(pd("R", singular.as_ref(), &mut c).is_err());
        let nan = mat![[1.0, f64::NAN]];
        assert!(matches!(
            finite("B", nan.as_ref()),
            Err(RiccatiError::NonFinite { row: 0, col: 1, .. })
        ));
        assert!(positive("dt", 0.0).is_err());
        assert!(positive("dt", f64::NAN).is_err());
        assert!(positive("dt", 1e-3).is_ok());
    }

    #[test]
    fn system_shapes() {
        let mut c = Chol::new(1);
        let a = mat![[0.9, 0.0, 0.0], [0.0, 0.9, 0.0], [0.0, 0.0, 0.9]];
        let b = mat![[1.0], [1.0]];
        let r = mat![[1.0]];
        let e = system(a.as_ref(), b.as_ref(), r.as_ref(), &mut c).unwrap_err();
        assert_eq!(
            e.to_string(),
            "B is 2x1, expected 3x1 (A's rows by the number of controls)"
        );
    }
}
