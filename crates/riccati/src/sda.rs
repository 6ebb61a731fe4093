//! The structure-preserving doubling algorithm (SDA) shared by CARE and DARE.
//!
//! Both equations are brought to the standard symplectic form
//! `X = H + Eᵀ X (I + G X)⁻¹ E` (for DARE directly: `E = A`, `G = B R⁻¹ Bᵀ`,
//! `H = Q`; for CARE through a Cayley transform of the Hamiltonian). Doubling
//! then squares the closed-loop matrix at every step:
//!
//! ```text
//! W      = I + G_k H_k
//! E_k+1  = E_k W⁻¹ E_k
//! G_k+1  = G_k + E_k W⁻¹ G_k E_kᵀ
//! H_k+1  = H_k + E_kᵀ H_k W⁻¹ E_k        -> X (the stabilising solution)
//! ```
//!
//! so `E_k` behaves like `S^(2^k)` with `S` the (transformed) closed loop, and
//! `H_k` converges quadratically once `S^(2^k)` is small.

use faer::Mat;

use crate::kernels::{Lu, all_finite, max_abs, mm, mm_add, symmetrize};

/// Doubling steps before giving up; with quadratic convergence 64 steps reach
/// `ρ(S)^(2^64)`: failing that, the closed loop touches the stability boundary.
pub(crate) const MAX_DOUBLING: usize = 64;
/// Relative change of `H_k` at which the doubling stops.
const H_TOL: f64 = 1e-14;

/// Why the doubling stopped without a solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum SdaFailure {
    /// `I + G_k H_k` became singular.
    Singular,
    /// The iterates overflowed (an unstable mode the controls cannot reach).
    Diverged,
    /// No convergence within [`MAX_DOUBLING`] steps.
    NoConvergence,
}

impl SdaFailure {
    pub(crate) fn describe(self) -> &'static str {
        match self {
            Self::Singular => "the doubling iteration met a singular matrix",
            Self::Diverged => "the doubling iteration diverged",
            Self::NoConvergence => "the doubling iteration did not converge",
        }
    }
}

/// Runs SDA from `(E_0, G_0, H_0)`; returns `(X, iterations)`.
pub(crate) fn doubling(
    mut e: Mat<f64>,
    mut g: Mat<f64>,
    mut h: Mat<f64>,
) -> Result<(Mat<f64>, usize), SdaFailure> {
    let n = e.nrows();
    let e_scale = max_abs(e.as_ref()).max(1.0);
    let mut w = Mat::<f64>::zeros(n, n);
    let mut y = Mat::<f64>::zeros(n, 2 * n);
    let mut t = Mat::<f64>::zeros(n, n);
    let mut dh = Mat::<f64>::zeros(n, n);
    let mut lu = Lu::new(n, 2 * n);
    for k in 1..=MAX_DOUBLING {
        mm(w.as_mut(), g.as_ref(), h.as_ref());
        for i in 0..n {
            w[(i, i)] += 1.0;
        }
        if lu.factor(w.as_ref()).is_none() {
            return Err(SdaFailure::Singular);
        }
        y.as_mut().subcols_mut(0, n).copy_from(e.as_ref());
        y.as_mut().subcols_mut(n, n).copy_from(g.as_ref());
        lu.solve_in_place(y.as_mut());
        let (y1, y2) = y.as_ref().split_at_col(n);
        // H += Eᵀ H Y1
        mm(t.as_mut(), h.as_ref(), y1);
        mm(dh.as_mut(), e.transpose(), t.as_ref());
        h += &dh;
        // G += E Y2 Eᵀ
        mm(t.as_mut(), e.as_ref(), y2);
        mm_add(g.as_mut(), t.as_ref(), e.transpose(), 1.0);
        // E = E Y1
        mm(t.as_mut(), e.as_ref(), y1);
        std::mem::swap(&mut e, &mut t);
        symmetrize(h.as_mut());
        symmetrize(g.as_mut());
        if !(all_finite(h.as_ref()) && all_finite(e.as_ref()) && all_finite(g.as_ref())) {
            return Err(SdaFailure::Diverged);
        }
        let hn = max_abs(h.as_ref());
        let change = max_abs(dh.as_ref());
        let settled = change <= H_TOL * hn || change == 0.0;
        if settled && max_abs(e.as_ref()) <= 1e-4 * e_scale {
            return Ok((h, k));
        }
    }
    Err(SdaFailure::NoConvergence)
}
