//! The structure-preserving doubling algorithm (SDA) shared by CARE and DARE.
//!
//! Both equations are brought to the standard symplectic form
//! `X = H + Eᵀ X (I + G X)⁻¹ E` (for DARE directly or after a Möbius transform
//! of the symplectic pencil, for CARE through a Cayley transform of the
//! Hamiltonian: see [`crate::are`]). Doubling then squares the closed-loop
//! matrix at every step:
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

use crate::kernels::{Ctx, CtxOp, Dense, Len, Lu, MulAdd, run_at_order};

/// Doubling steps before giving up; with quadratic convergence 64 steps reach
/// `ρ(S)^(2^64)`: failing that, the closed loop touches the stability boundary.
pub(crate) const MAX_DOUBLING: usize = 64;
/// Relative change of `H_k` at which the doubling stops.
const H_TOL: f64 = 1e-14;
/// Relative change at which the doubling stops one step early: convergence is
/// quadratic (the change of step k+1 is about the square of that of step k,
/// e.g. 3e-3, 4e-6, 2e-12, 7e-24 on the double integrator), so a change below
/// 1e-9 that is still shrinking leaves an error near 1e-18, far below
/// `H_TOL`; the residual check and Newton refinement after the doubling guard
/// the rare case where it does not.
const H_TOL_EARLY: f64 = 1e-9;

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

/// The standard symplectic form `(E₀, G₀, H₀)` that starts the doubling.
pub(crate) struct Symplectic {
    pub(crate) e: Dense,
    pub(crate) g: Dense,
    pub(crate) h: Dense,
}

/// Runs SDA from `(E_0, G_0, H_0)`; returns `(X, iterations)`. The whole
/// loop runs under one dispatch with the kernels of order n.
pub(crate) fn doubling(start: Symplectic) -> Result<(Dense, usize), SdaFailure> {
    let n = start.e.rows();
    run_at_order(n, Doubling(start))
}

/// The doubling loop as one dispatched computation.
struct Doubling(Symplectic);

impl CtxOp for Doubling {
    type Output = Result<(Dense, usize), SdaFailure>;

    #[inline(always)]
    fn run<L: Len, F: MulAdd>(self, ctx: Ctx<L, F>) -> Self::Output {
        let Symplectic {
            mut e,
            mut g,
            mut h,
        } = self.0;
        let n = e.rows();
        let e_scale = e.max_abs().max(1.0);
        let mut w = Dense::zeros(n, n);
        let mut y1t = Dense::zeros(n, n);
        let mut y2t = Dense::zeros(n, n);
        let mut et = Dense::zeros(n, n);
        let mut t = Dense::zeros(n, n);
        let mut dh = Dense::zeros(n, n);
        let mut lu = Lu::new(n);
        let mut last_change = f64::INFINITY;
        for k in 1..=MAX_DOUBLING {
            ctx.mm(&mut w, &g, &h);
            w.add_diag(1.0);
            if ctx.lu_factor(&mut lu, &w).is_none() {
                return Err(SdaFailure::Singular);
            }
            // Y1ᵀ = (W⁻¹ E)ᵀ, Y2ᵀ = (W⁻¹ G)ᵀ (G is symmetric)
            et.set_transpose(&e);
            y1t.copy_from(&et);
            y2t.copy_from(&g);
            ctx.lu_solve_rows(&lu, &mut y1t);
            ctx.lu_solve_rows(&lu, &mut y2t);
            // H += Eᵀ H Y1
            ctx.mm_nt(&mut t, &h, &y1t);
            ctx.mm(&mut dh, &et, &t);
            h.add_scaled(&dh, 1.0);
            // G += E Y2 Eᵀ
            ctx.mm_nt(&mut t, &e, &y2t);
            ctx.mm_nt_add(&mut g, &t, &e, 1.0);
            // E = E Y1
            ctx.mm_nt(&mut t, &e, &y1t);
            std::mem::swap(&mut e, &mut t);
            h.symmetrize();
            g.symmetrize();
            let (hn, en) = (h.max_abs(), e.max_abs());
            if !(hn.is_finite() && en.is_finite() && g.all_finite()) {
                return Err(SdaFailure::Diverged);
            }
            let change = dh.max_abs() / hn.max(f64::MIN_POSITIVE);
            let settled = change <= H_TOL
                || change == 0.0
                || (change <= H_TOL_EARLY && change < 1e-3 * last_change);
            if settled && en <= 1e-4 * e_scale {
                return Ok((h, k));
            }
            last_change = change;
        }
        Err(SdaFailure::NoConvergence)
    }
}
