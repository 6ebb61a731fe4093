//! Why an algebraic Riccati equation has no stabilising solution: PBH
//! (Popov–Belevitch–Hautus) rank tests on the eigenvalues of A.
//!
//! Run only after the solver failed (an eigen-decomposition costs more than
//! a whole solve). A mode λ of A is
//! * uncontrollable when `[A − λI, B]` loses rank: fatal if λ is unstable
//!   (Re λ ≥ 0 for CARE, |λ| ≥ 1 for DARE);
//! * unobservable when `[A − λI; Q]` loses rank: fatal if λ is on the
//!   boundary (Re λ = 0, or |λ| = 1), since the Hamiltonian (symplectic pencil)
//!   then has an eigenvalue on the boundary.
//!
//! Ranks are read from the smallest singular value of the real 2x2-block
//! representation `[[X, −Y], [Y, X]]` of the complex matrix `X + iY`.

use faer::Mat;

use crate::RiccatiError;

/// Relative tolerance of the rank and boundary tests.
const RANK_TOL: f64 = 1e-7;

/// Continuous (CARE) or discrete (DARE) time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Time {
    Continuous,
    Discrete,
}

/// The first PBH obstruction found, if any.
pub(crate) fn obstruction(
    a: &Mat<f64>,
    b: &Mat<f64>,
    q: &Mat<f64>,
    time: Time,
) -> Option<RiccatiError> {
    let n = a.nrows();
    let eig = a.eigenvalues().ok()?;
    let scale = a.norm_l2() + b.norm_l2() + q.norm_l2();
    for lam in eig {
        let (re, im) = (lam.re, lam.im);
        let (unstable, boundary) = match time {
            Time::Continuous => {
                let tol = RANK_TOL * (1.0 + lam.norm());
                (re >= -tol, re.abs() <= tol)
            }
            Time::Discrete => {
                let r = lam.norm();
                (r >= 1.0 - RANK_TOL, (r - 1.0).abs() <= RANK_TOL)
            }
        };
        if !unstable {
            continue;
        }
        let tol = RANK_TOL * (scale + lam.norm());
        // [A − λI, B] (n x (n+m)), realified.
        let m = b.ncols();
        let mut x = Mat::<f64>::zeros(n, n + m);
        let mut y = Mat::<f64>::zeros(n, n + m);
        x.as_mut().subcols_mut(0, n).copy_from(a);
        x.as_mut().subcols_mut(n, m).copy_from(b);
        for i in 0..n {
            x[(i, i)] -= re;
            y[(i, i)] = -im;
        }
        if smallest_singular(&x, &y).is_some_and(|s| s <= tol) {
            return Some(RiccatiError::NotStabilisable { re, im });
        }
        if boundary {
            // [A − λI; Q] ((2n) x n), realified.
            let mut x = Mat::<f64>::zeros(2 * n, n);
            let mut y = Mat::<f64>::zeros(2 * n, n);
            x.as_mut().subrows_mut(0, n).copy_from(a);
            x.as_mut().subrows_mut(n, n).copy_from(q);
            for i in 0..n {
                x[(i, i)] -= re;
                y[(i, i)] = -im;
            }
            if smallest_singular(&x, &y).is_some_and(|s| s <= tol) {
                return Some(RiccatiError::NotDetectable { re, im });
            }
        }
    }
    None
}

/// Smallest of the min(rows, cols) singular values of `X + iY`.
fn smallest_singular(x: &Mat<f64>, y: &Mat<f64>) -> Option<f64> {
    let (p, q) = (x.nrows(), x.ncols());
    let mut r = Mat::<f64>::zeros(2 * p, 2 * q);
    r.as_mut().submatrix_mut(0, 0, p, q).copy_from(x);
    r.as_mut().submatrix_mut(p, q, p, q).copy_from(x);
    r.as_mut().submatrix_mut(p, 0, p, q).copy_from(y);
    r.as_mut().submatrix_mut(0, q, p, q).copy_from(-y);
    let s = r.singular_values().ok()?;
    s.into_iter().fold(None, |acc: Option<f64>, v| {
        Some(acc.map_or(v, |a| a.min(v)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn finds_uncontrollable_unstable_mode() {
        let a = mat![[0.5, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -2.0]];
        let b = mat![[0.0], [1.0], [1.0]];
        let q = Mat::<f64>::identity(3, 3);
        let e = obstruction(&a, &b, &q, Time::Continuous).unwrap();
        assert!(matches!(e, RiccatiError::NotStabilisable { re, .. } if (re - 0.5).abs() < 1e-12));
        assert!(obstruction(&(&a * 0.1), &b, &q, Time::Discrete).is_none());
    }

    #[test]
    fn finds_unobservable_oscillator() {
        // Undamped oscillator, no state weight: eigenvalues ±i unobservable.
        let a = mat![[0.0, 1.0], [-1.0, 0.0]];
        let b = mat![[0.0], [1.0]];
        let q = Mat::<f64>::zeros(2, 2);
        let e = obstruction(&a, &b, &q, Time::Continuous).unwrap();
        assert!(matches!(e, RiccatiError::NotDetectable { .. }));
    }
}
