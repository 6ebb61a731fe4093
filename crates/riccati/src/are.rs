//! Infinite horizon: the stabilising solutions of CARE and DARE.
//!
//! Method (faer 0.24 has no public Schur decomposition):
//! 1. validate the inputs (shapes, finite, Q symmetric PSD, R symmetric PD);
//! 2. structured doubling ([`crate::sda`]): for DARE directly, for CARE after a
//!    Cayley transform of the Hamiltonian with γ = |det H|^(1/2n);
//! 3. residual check, and Newton refinement (Kleinman for CARE with a Lyapunov
//!    solve, Hewer for DARE with a Stein solve) while the residual is above
//!    [`REFINE_ABOVE`] and keeps decreasing;
//! 4. when doubling fails: PBH tests name the obstruction (not stabilisable,
//!    or an unobservable mode on the stability boundary); if there is none
//!    (e.g. an unstable mode unobservable through a singular Q), a stabilising
//!    gain from the problem with `Q + δI` starts Newton's iteration on the
//!    original problem.

use faer::{Mat, MatRef};

use crate::diagnose::{Time, obstruction};
use crate::kernels::{Chol, Lu, all_finite, fro, symmetrize};
use crate::lyapunov::{lyapunov, stein};
use crate::sda::doubling;
use crate::{RiccatiError, validate};

/// Relative residual above which Newton refinement steps are taken.
pub const REFINE_ABOVE: f64 = 1e-14;
const MAX_NEWTON: usize = 4;
const MAX_NEWTON_FALLBACK: usize = 60;

/// A stabilising solution of an algebraic Riccati equation.
#[derive(Debug, Clone)]
pub struct AreSolution {
    /// The stabilising solution P (n x n, symmetric positive semi-definite).
    pub p: Mat<f64>,
    /// The optimal gain K (m x n): u = −K x.
    pub k: Mat<f64>,
    /// Relative residual ‖Res(P)‖_F / (sum of the Frobenius norms of its terms).
    pub residual: f64,
}

/// The problem after validation: symmetrised copies and `G = B R⁻¹ Bᵀ`.
struct Problem {
    a: Mat<f64>,
    b: Mat<f64>,
    q: Mat<f64>,
    r: Mat<f64>,
    g: Mat<f64>,
    chol_r: Chol,
    time: Time,
}

impl Problem {
    fn new(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        q: MatRef<'_, f64>,
        r: MatRef<'_, f64>,
        time: Time,
    ) -> Result<Self, RiccatiError> {
        let mut chol_r = Chol::new(r.nrows());
        let (n, _m) = validate::system(a, b, r, &mut chol_r)?;
        validate::shape("Q", q, n, n, "as A")?;
        let mut chol_q = Chol::new(n);
        validate::psd("Q", q, &mut chol_q)?;
        let mut q = q.to_owned();
        symmetrize(q.as_mut());
        let mut r = r.to_owned();
        symmetrize(r.as_mut());
        if !chol_r.factor(r.as_ref()) {
            return Err(RiccatiError::NotPositiveDefinite { name: "R".into() });
        }
        let mut rib = b.transpose().to_owned();
        chol_r.solve_in_place(rib.as_mut());
        let mut g = b * &rib;
        symmetrize(g.as_mut());
        Ok(Self {
            a: a.to_owned(),
            b: b.to_owned(),
            q,
            r,
            g,
            chol_r,
            time,
        })
    }

    fn n(&self) -> usize {
        self.a.nrows()
    }

    /// Gain, closed loop and residual matrix of a candidate P.
    fn evaluate(&mut self, p: &Mat<f64>) -> (Mat<f64>, Mat<f64>, Mat<f64>, f64) {
        match self.time {
            Time::Continuous => {
                let mut k = self.b.transpose() * p;
                self.chol_r.solve_in_place(k.as_mut());
                let atp = self.a.transpose() * p;
                let pgp = p * &self.g * p;
                let mut res = &atp + atp.transpose() - &pgp + &self.q;
                symmetrize(res.as_mut());
                let den = fro(self.q.as_ref()) + 2.0 * fro(atp.as_ref()) + fro(pgp.as_ref());
                let ac = &self.a - &self.b * &k;
                (k, ac, res.clone(), relative(fro(res.as_ref()), den))
            }
            Time::Discrete => {
                let btp = self.b.transpose() * p;
                let mut s = &self.r + &btp * &self.b;
                symmetrize(s.as_mut());
                let btpa = &btp * &self.a;
                let mut k = btpa.clone();
                let mut chol = Chol::new(s.nrows());
                if chol.factor(s.as_ref()) {
                    chol.solve_in_place(k.as_mut());
                } else {
                    let mut lu = Lu::new(s.nrows(), k.ncols());
                    if lu.factor(s.as_ref()).is_some() {
                        lu.solve_in_place(k.as_mut());
                    }
                }
                let atpa = self.a.transpose() * p * &self.a;
                let corr = btpa.transpose() * &k;
                let mut res = &self.q + &atpa - &corr - p;
                symmetrize(res.as_mut());
                let den = fro(self.q.as_ref())
                    + fro(atpa.as_ref())
                    + fro(corr.as_ref())
                    + fro(p.as_ref());
                let ac = &self.a - &self.b * &k;
                (k, ac, res.clone(), relative(fro(res.as_ref()), den))
            }
        }
    }

    /// One Newton step in correction form: `P + Δ`.
    fn newton_correction(&self, p: &Mat<f64>, ac: &Mat<f64>, res: &Mat<f64>) -> Option<Mat<f64>> {
        let delta = match self.time {
            Time::Continuous => lyapunov(ac, res)?,
            Time::Discrete => stein(ac, res)?,
        };
        let mut p1 = p + &delta;
        symmetrize(p1.as_mut());
        all_finite(p1.as_ref()).then_some(p1)
    }

    /// Newton's iteration from a stabilising gain (Kleinman / Hewer).
    fn newton_from_gain(&mut self, mut k: Mat<f64>) -> Option<Mat<f64>> {
        let mut p_old: Option<Mat<f64>> = None;
        for _ in 0..MAX_NEWTON_FALLBACK {
            let ac = &self.a - &self.b * &k;
            let f = &self.q + k.transpose() * &self.r * &k;
            let p = match self.time {
                Time::Continuous => lyapunov(&ac, &f)?,
                Time::Discrete => stein(&ac, &f)?,
            };
            let (k_new, _, _, _) = self.evaluate(&p);
            k = k_new;
            if let Some(po) = &p_old {
                let change = fro((&p - po).as_ref());
                if change <= 1e-15 * fro(p.as_ref()).max(f64::MIN_POSITIVE) {
                    return Some(p);
                }
            }
            p_old = Some(p);
        }
        p_old
    }

    fn sda(&self, q: &Mat<f64>) -> Result<Mat<f64>, &'static str> {
        let (e0, g0, h0) = match self.time {
            Time::Discrete => (self.a.clone(), self.g.clone(), q.clone()),
            Time::Continuous => cayley(&self.a, &self.g, q)?,
        };
        doubling(e0, g0, h0)
            .map(|(x, _)| x)
            .map_err(|f| f.describe())
    }
}

/// `(E₀, G₀, H₀)` of the doubling.
type Triple = (Mat<f64>, Mat<f64>, Mat<f64>);

fn relative(num: f64, den: f64) -> f64 {
    if den > 0.0 { num / den } else { num }
}

/// Standard symplectic form of the Cayley-transformed Hamiltonian pencil:
/// with `A_γ = A − γI`, `W = A_γ + G A_γ⁻ᵀ Q`:
/// `E = I + 2γ W⁻¹`, `G₀ = 2γ W⁻¹ G A_γ⁻ᵀ`, `H₀ = 2γ A_γ⁻ᵀ Q W⁻¹`.
fn cayley(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>) -> Result<Triple, &'static str> {
    let n = a.nrows();
    // γ: geometric mean of the Hamiltonian's eigenvalue magnitudes.
    let mut ham = Mat::<f64>::zeros(2 * n, 2 * n);
    ham.as_mut().submatrix_mut(0, 0, n, n).copy_from(a);
    ham.as_mut().submatrix_mut(0, n, n, n).copy_from(-g);
    ham.as_mut().submatrix_mut(n, 0, n, n).copy_from(-q);
    ham.as_mut()
        .submatrix_mut(n, n, n, n)
        .copy_from(-a.transpose());
    let mut lu2 = Lu::new(2 * n, 1);
    if lu2.factor(ham.as_ref()).is_none_or(|r| r < 1e-15) {
        return Err("the Hamiltonian has an eigenvalue at 0");
    }
    let mut gamma = (lu2.log_abs_det() / (2 * n) as f64).exp();
    if !(gamma.is_finite() && gamma > 0.0) {
        gamma = fro(ham.as_ref()) / ((2 * n) as f64).sqrt();
    }
    let mut lu = Lu::new(n, n);
    let mut ag = a.clone();
    let mut ok = false;
    for _ in 0..6 {
        ag.copy_from(a);
        for i in 0..n {
            ag[(i, i)] -= gamma;
        }
        if lu.factor(ag.as_ref()).is_some_and(|r| r > 1e-10) {
            ok = true;
            break;
        }
        gamma *= 1.37;
    }
    if !ok {
        return Err("no usable Cayley shift");
    }
    // T1 = A_γ⁻ᵀ Q ; X = A_γ⁻¹ G ; W = A_γ + G T1
    let mut t1 = q.clone();
    lu.solve_transpose_in_place(t1.as_mut());
    let mut x = g.clone();
    lu.solve_in_place(x.as_mut());
    let mut w = ag.clone();
    crate::kernels::mm_add(w.as_mut(), g.as_ref(), t1.as_ref(), 1.0);
    let mut luw = Lu::new(n, n);
    if luw.factor(w.as_ref()).is_none() {
        return Err("the Cayley-transformed pencil is singular");
    }
    // E = I + 2γ W⁻¹
    let mut e = Mat::<f64>::identity(n, n);
    luw.solve_in_place(e.as_mut());
    e *= faer::Scale(2.0 * gamma);
    for i in 0..n {
        e[(i, i)] += 1.0;
    }
    // G₀ = 2γ W⁻¹ (A_γ⁻¹ G)ᵀ
    let mut g0 = x.transpose().to_owned();
    luw.solve_in_place(g0.as_mut());
    g0 *= faer::Scale(2.0 * gamma);
    // H₀ = 2γ T1 W⁻¹ = 2γ (W⁻ᵀ T1ᵀ)ᵀ
    let mut h0t = t1.transpose().to_owned();
    luw.solve_transpose_in_place(h0t.as_mut());
    let mut h0 = h0t.transpose().to_owned();
    h0 *= faer::Scale(2.0 * gamma);
    symmetrize(g0.as_mut());
    symmetrize(h0.as_mut());
    Ok((e, g0, h0))
}

fn solve(mut pb: Problem) -> Result<AreSolution, RiccatiError> {
    let q = pb.q.clone();
    let p0 = match pb.sda(&q) {
        Ok(p) => p,
        Err(why) => {
            if let Some(e) = obstruction(&pb.a, &pb.b, &pb.q, pb.time) {
                return Err(e);
            }
            fallback(&mut pb).ok_or_else(|| RiccatiError::no_solution(why))?
        }
    };
    let mut p = p0;
    symmetrize(p.as_mut());
    let (mut k, mut ac, mut res, mut residual) = pb.evaluate(&p);
    for _ in 0..MAX_NEWTON {
        if residual <= REFINE_ABOVE {
            break;
        }
        let Some(p1) = pb.newton_correction(&p, &ac, &res) else {
            break;
        };
        let (k1, ac1, res1, r1) = pb.evaluate(&p1);
        if r1.is_nan() || r1 >= residual {
            break;
        }
        (p, k, ac, res, residual) = (p1, k1, ac1, res1, r1);
    }
    if !(all_finite(p.as_ref()) && all_finite(k.as_ref()) && residual.is_finite()) {
        return Err(RiccatiError::no_solution("the solution is not finite"));
    }
    if residual > 1e-6 {
        return Err(RiccatiError::no_solution(format!(
            "the best candidate leaves a relative residual of {residual:e}"
        )));
    }
    Ok(AreSolution { p, k, residual })
}

/// Newton's iteration from the gain of the better-posed problem `Q + δI`.
fn fallback(pb: &mut Problem) -> Option<Mat<f64>> {
    let n = pb.n();
    let delta = crate::kernels::max_abs(pb.q.as_ref()).max(1.0);
    let mut qd = pb.q.clone();
    for i in 0..n {
        qd[(i, i)] += delta;
    }
    let pd = pb.sda(&qd).ok()?;
    let (k0, _, _, _) = pb.evaluate(&pd);
    pb.newton_from_gain(k0)
}

/// Stabilising solution of the continuous-time algebraic Riccati equation
/// `AᵀP + PA − PBR⁻¹BᵀP + Q = 0` (eq. 7 in continuous time), with `K = R⁻¹BᵀP`.
///
/// A is n x n, B n x m, Q n x n symmetric PSD, R m x m symmetric PD.
///
/// # Errors
/// Shapes that do not fit, non-finite entries, Q not symmetric PSD, R not PD,
/// (A, B) not stabilisable, an unobservable mode on the imaginary axis, or no
/// convergence: each a [`RiccatiError`] naming the cause.
pub fn solve_care(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
) -> Result<AreSolution, RiccatiError> {
    solve(Problem::new(a, b, q, r, Time::Continuous)?)
}

/// Stabilising solution of the discrete-time algebraic Riccati equation
/// `P = AᵀPA − AᵀPB(R + BᵀPB)⁻¹BᵀPA + Q`, with `K = (R + BᵀPB)⁻¹BᵀPA`.
///
/// # Errors
/// As [`solve_care`], with the unit circle as the stability boundary.
pub fn solve_dare(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
) -> Result<AreSolution, RiccatiError> {
    solve(Problem::new(a, b, q, r, Time::Discrete)?)
}
