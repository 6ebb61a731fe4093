//! Lyapunov and Stein equations for the Newton refinement steps, without a
//! Schur decomposition (faer 0.24 has no public one).
//!
//! * Stein `X = Mᵀ X M + F` with `ρ(M) < 1`: squared Smith iteration
//!   `X ← X + M_kᵀ X M_k`, `M_k+1 = M_k²`, so after k steps X sums 2^k terms.
//! * Lyapunov `Aᵀ X + X A + F = 0` with A stable: the Cayley transform
//!   `M = (A + γI)(A − γI)⁻¹`, `F̃ = 2γ (A − γI)⁻ᵀ F (A − γI)⁻¹` turns it into the
//!   Stein equation `X = Mᵀ X M + F̃`; γ = |det A|^(1/n), the geometric mean of
//!   the eigenvalue magnitudes, balances the contraction of fast and slow modes.

use crate::kernels::{Dense, Lu, mm};

const MAX_SMITH: usize = 64;

/// Solves `X = Mᵀ X M + F`; `None` when `M` is not a contraction.
pub(crate) fn stein(m: &Dense, f: &Dense) -> Option<Dense> {
    let n = m.rows();
    let mut x = f.clone();
    let mut mk = m.clone();
    let mut mkt = Dense::zeros(n, n);
    let mut t = Dense::zeros(n, n);
    let mut dx = Dense::zeros(n, n);
    for _ in 0..MAX_SMITH {
        mm(&mut t, &x, &mk);
        mkt.set_transpose(&mk);
        mm(&mut dx, &mkt, &t);
        x.add_scaled(&dx, 1.0);
        mm(&mut t, &mk, &mk);
        std::mem::swap(&mut mk, &mut t);
        let (xn, mn) = (x.max_abs(), mk.max_abs());
        if !(xn.is_finite() && mn.is_finite()) {
            return None;
        }
        if dx.max_abs() <= 1e-17 * xn || xn == 0.0 || mn < 1e-30 {
            x.symmetrize();
            return Some(x);
        }
    }
    None
}

/// Solves `Aᵀ X + X A + F = 0` for stable `A`; `None` when `A` is not stable
/// (the Smith iteration on the Cayley transform does not contract) or singular.
pub(crate) fn lyapunov(a: &Dense, f: &Dense) -> Option<Dense> {
    let n = a.rows();
    let mut lu = Lu::new(n);
    lu.factor(a)?;
    let mut gamma = (lu.log_abs_det() / n as f64).exp();
    if !(gamma.is_finite() && gamma > 0.0) {
        gamma = a.fro() / (n as f64).sqrt();
    }
    let mut shifted = a.clone();
    for _ in 0..4 {
        shifted.copy_from(a);
        shifted.add_diag(-gamma);
        if lu.factor(&shifted).is_some_and(|r| r > 1e-12) {
            break;
        }
        gamma *= 1.37;
    }
    // Mᵀ = (A − γI)⁻ᵀ (A + γI)ᵀ
    let mut mt = Dense::transpose_of(a);
    mt.add_diag(gamma);
    lu.solve_transpose_in_place(&mut mt);
    let m = Dense::transpose_of(&mt);
    // F̃ = 2γ (A − γI)⁻ᵀ F (A − γI)⁻¹ = 2γ [(A − γI)⁻ᵀ ((A − γI)⁻ᵀ F)ᵀ]ᵀ
    let mut t = f.clone();
    lu.solve_transpose_in_place(&mut t);
    let mut u = Dense::transpose_of(&t);
    lu.solve_transpose_in_place(&mut u);
    let mut ft = Dense::transpose_of(&u);
    ft.scale(2.0 * gamma);
    ft.symmetrize();
    stein(&m, &ft)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::{Mat, mat};

    fn d(m: &Mat<f64>) -> Dense {
        Dense::from_ref(m.as_ref())
    }

    #[test]
    fn stein_and_lyapunov_residuals() {
        let a = mat![[-1.0, 2.0, 0.0], [0.0, -3.0, 1.0], [0.5, 0.0, -1.2]];
        let f = mat![[2.0, 0.3, 0.0], [0.3, 1.0, 0.1], [0.0, 0.1, 0.5]];
        let x = lyapunov(&d(&a), &d(&f)).unwrap().to_mat();
        let res = a.transpose() * &x + &x * &a + &f;
        assert!(res.norm_max() < 1e-12 * x.norm_max());
        let m = &a * 0.3;
        let y = stein(&d(&m), &d(&f)).unwrap().to_mat();
        let res = m.transpose() * &y * &m + &f - &y;
        assert!(res.norm_max() < 1e-13 * y.norm_max());
    }

    #[test]
    fn unstable_is_rejected() {
        let a = mat![[1.0, 0.0], [0.0, -1.0]];
        let f = mat![[1.0, 0.0], [0.0, 1.0]];
        assert!(stein(&d(&(&a * 2.0)), &d(&f)).is_none());
        assert!(lyapunov(&d(&a), &d(&f)).is_none());
    }
}
