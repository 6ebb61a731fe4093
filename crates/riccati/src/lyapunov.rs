//! Lyapunov and Stein equations for the Newton refinement steps, without a
//! Schur decomposition (faer 0.24 has no public one).
//!
//! * Stein `X = Mᵀ X M + F` with `ρ(M) < 1`: squared Smith iteration
//!   `X ← X + M_kᵀ X M_k`, `M_k+1 = M_k²`, so after k steps X sums 2^k terms.
//! * Lyapunov `Aᵀ X + X A + F = 0` with A stable: the Cayley transform
//!   `M = (A + γI)(A − γI)⁻¹`, `F̃ = 2γ (A − γI)⁻ᵀ F (A − γI)⁻¹` turns it into the
//!   Stein equation `X = Mᵀ X M + F̃`; γ = |det A|^(1/n), the geometric mean of
//!   the eigenvalue magnitudes, balances the contraction of fast and slow modes.

use faer::Mat;

use crate::kernels::{Lu, all_finite, max_abs, mm, symmetrize};

const MAX_SMITH: usize = 64;

/// Solves `X = Mᵀ X M + F`; `None` when `M` is not a contraction.
pub(crate) fn stein(m: &Mat<f64>, f: &Mat<f64>) -> Option<Mat<f64>> {
    let n = m.nrows();
    let mut x = f.clone();
    let mut mk = m.clone();
    let mut t = Mat::<f64>::zeros(n, n);
    let mut dx = Mat::<f64>::zeros(n, n);
    for _ in 0..MAX_SMITH {
        mm(t.as_mut(), x.as_ref(), mk.as_ref());
        mm(dx.as_mut(), mk.transpose(), t.as_ref());
        x += &dx;
        mm(t.as_mut(), mk.as_ref(), mk.as_ref());
        std::mem::swap(&mut mk, &mut t);
        if !all_finite(x.as_ref()) || !all_finite(mk.as_ref()) {
            return None;
        }
        let xn = max_abs(x.as_ref());
        if max_abs(dx.as_ref()) <= 1e-17 * xn || xn == 0.0 {
            symmetrize(x.as_mut());
            return Some(x);
        }
        if max_abs(mk.as_ref()) < 1e-30 {
            symmetrize(x.as_mut());
            return Some(x);
        }
    }
    None
}

/// Solves `Aᵀ X + X A + F = 0` for stable `A`; `None` when `A` is not stable
/// (the Smith iteration on the Cayley transform does not contract) or singular.
pub(crate) fn lyapunov(a: &Mat<f64>, f: &Mat<f64>) -> Option<Mat<f64>> {
    let n = a.nrows();
    let mut lu = Lu::new(n, n);
    lu.factor(a.as_ref())?;
    let mut gamma = (lu.log_abs_det() / n as f64).exp();
    if !(gamma.is_finite() && gamma > 0.0) {
        gamma = a.norm_l2() / (n as f64).sqrt();
    }
    let mut shifted = a.clone();
    for _ in 0..4 {
        shifted.copy_from(a);
        for i in 0..n {
            shifted[(i, i)] -= gamma;
        }
        if lu.factor(shifted.as_ref()).is_some_and(|r| r > 1e-12) {
            break;
        }
        gamma *= 1.37;
    }
    // Mᵀ = (A − γI)⁻ᵀ (A + γI)ᵀ
    let mut mt = a.transpose().to_owned();
    for i in 0..n {
        mt[(i, i)] += gamma;
    }
    lu.solve_transpose_in_place(mt.as_mut());
    let m = mt.transpose().to_owned();
    // F̃ = 2γ (A − γI)⁻ᵀ F (A − γI)⁻¹ = 2γ [(A − γI)⁻ᵀ ((A − γI)⁻ᵀ F)ᵀ]ᵀ
    let mut t = f.clone();
    lu.solve_transpose_in_place(t.as_mut());
    let mut u = t.transpose().to_owned();
    lu.solve_transpose_in_place(u.as_mut());
    let mut ft = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        for i in 0..n {
            ft[(i, j)] = 2.0 * gamma * u[(j, i)];
        }
    }
    symmetrize(ft.as_mut());
    stein(&m, &ft)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn stein_and_lyapunov_residuals() {
        let a = mat![[-1.0, 2.0, 0.0], [0.0, -3.0, 1.0], [0.5, 0.0, -1.2]];
        let f = mat![[2.0, 0.3, 0.0], [0.3, 1.0, 0.1], [0.0, 0.1, 0.5]];
        let x = lyapunov(&a, &f).unwrap();
        let res = a.transpose() * &x + &x * &a + &f;
        assert!(res.norm_max() < 1e-12 * x.norm_max());
        let m = &a * 0.3;
        let y = stein(&m, &f).unwrap();
        let res = m.transpose() * &y * &m + &f - &y;
        assert!(res.norm_max() < 1e-13 * y.norm_max());
    }

    #[test]
    fn unstable_is_rejected() {
        let a = mat![[1.0, 0.0], [0.0, -1.0]];
        let f = mat![[1.0, 0.0], [0.0, 1.0]];
        assert!(stein(&(&a * 2.0), &f).is_none());
        assert!(lyapunov(&a, &f).is_none());
    }
}
