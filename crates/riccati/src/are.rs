//! Infinite horizon: the stabilising solutions of CARE and DARE.
//!
//! Method (faer 0.24 has no public Schur decomposition):
//! 1. validate the inputs (shapes, finite, Q symmetric PSD, R symmetric PD);
//! 2. structured doubling ([`crate::sda`]): for CARE after a Cayley transform
//!    of the Hamiltonian with γ = |det H|^(1/2n); for DARE after the Möbius
//!    transform `λ → (λ − a)/(1 − aλ)` of the symplectic pencil that is the
//!    same Cayley shift seen through the bilinear map (directly when that
//!    transform would change little or breaks down);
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
use crate::kernels::{Chol, Dense, Lu, mm, mm_add};
use crate::lyapunov::{lyapunov, stein};
use crate::sda::{Symplectic, doubling};
use crate::{RiccatiError, validate};

/// Relative residual above which Newton refinement steps are taken.
pub const REFINE_ABOVE: f64 = 1e-14;
const MAX_NEWTON: usize = 4;
const MAX_NEWTON_FALLBACK: usize = 60;
/// Möbius parameters `|a|` below this leave the DARE's spectrum nearly where it
/// is: the doubling then starts from the equation directly.
const MOBIUS_MIN: f64 = 0.25;
/// A refined residual above this after the Möbius-transformed doubling sends
/// the DARE through the direct doubling too (the better answer is kept).
const MOBIUS_RETRY_ABOVE: f64 = 1e-11;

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

/// The problem after validation: symmetrised copies, transposes and
/// `G = B R⁻¹ Bᵀ`.
struct Problem {
    a: Dense,
    at: Dense,
    b: Dense,
    bt: Dense,
    q: Dense,
    r: Dense,
    g: Dense,
    chol_r: Chol,
    time: Time,
}

/// A candidate P with its gain, closed loop, residual matrix and relative residual.
struct Candidate {
    p: Dense,
    k: Dense,
    ac: Dense,
    res: Dense,
    residual: f64,
}

/// How the doubling was started (see [`Problem::sda`]).
#[derive(Clone, Copy, PartialEq)]
enum Start {
    /// Cayley (CARE) or Möbius (DARE) transform when useful.
    Transformed,
    /// DARE: the equation itself.
    Direct,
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
        let mut q = Dense::from_ref(q);
        q.symmetrize();
        let mut r = Dense::from_ref(r);
        r.symmetrize();
        if !chol_r.factor(r.as_ref()) {
            return Err(RiccatiError::NotPositiveDefinite { name: "R".into() });
        }
        let a = Dense::from_ref(a);
        let b = Dense::from_ref(b);
        let bt = Dense::transpose_of(&b);
        let mut rib = bt.clone();
        chol_r.solve_dense(&mut rib);
        let mut g = Dense::zeros(n, n);
        mm(&mut g, &b, &rib);
        g.symmetrize();
        Ok(Self {
            at: Dense::transpose_of(&a),
            a,
            b,
            bt,
            q,
            r,
            g,
            chol_r,
            time,
        })
    }

    fn n(&self) -> usize {
        self.a.rows()
    }

    /// Gain, closed loop and residual of a candidate P.
    fn evaluate(&self, p: Dense) -> Candidate {
        let (n, m) = (self.n(), self.b.cols());
        let mut k = Dense::zeros(m, n);
        let mut res = self.q.clone();
        let den = match self.time {
            Time::Continuous => {
                mm(&mut k, &self.bt, &p);
                self.chol_r.solve_dense(&mut k);
                let mut atp = Dense::zeros(n, n);
                mm(&mut atp, &self.at, &p);
                let mut pg = Dense::zeros(n, n);
                mm(&mut pg, &p, &self.g);
                let mut pgp = Dense::zeros(n, n);
                mm(&mut pgp, &pg, &p);
                res.add_scaled(&atp, 1.0);
                res.add_scaled(&Dense::transpose_of(&atp), 1.0);
                res.add_scaled(&pgp, -1.0);
                self.q.fro() + 2.0 * atp.fro() + pgp.fro()
            }
            Time::Discrete => {
                let mut btp = Dense::zeros(m, n);
                mm(&mut btp, &self.bt, &p);
                let mut s = self.r.clone();
                mm_add(&mut s, &btp, &self.b, 1.0);
                s.symmetrize();
                mm(&mut k, &btp, &self.a);
                let btpa_t = Dense::transpose_of(&k);
                let mut chol = Chol::new(m);
                if chol.factor(s.as_ref()) {
                    chol.solve_dense(&mut k);
                } else {
                    let mut lu = Lu::new(m);
                    if lu.factor(&s).is_some() {
                        lu.solve_in_place(&mut k);
                    }
                }
                let mut pa = Dense::zeros(n, n);
                mm(&mut pa, &p, &self.a);
                let mut atpa = Dense::zeros(n, n);
                mm(&mut atpa, &self.at, &pa);
                let mut corr = Dense::zeros(n, n);
                mm(&mut corr, &btpa_t, &k);
                res.add_scaled(&atpa, 1.0);
                res.add_scaled(&corr, -1.0);
                res.add_scaled(&p, -1.0);
                self.q.fro() + atpa.fro() + corr.fro() + p.fro()
            }
        };
        res.symmetrize();
        let mut ac = self.a.clone();
        mm_add(&mut ac, &self.b, &k, -1.0);
        let residual = relative(res.fro(), den);
        Candidate {
            p,
            k,
            ac,
            res,
            residual,
        }
    }

    /// One Newton step in correction form: `P + Δ`.
    fn newton_correction(&self, c: &Candidate) -> Option<Dense> {
        let delta = match self.time {
            Time::Continuous => lyapunov(&c.ac, &c.res)?,
            Time::Discrete => stein(&c.ac, &c.res)?,
        };
        let mut p1 = c.p.clone();
        p1.add_scaled(&delta, 1.0);
        p1.symmetrize();
        p1.all_finite().then_some(p1)
    }

    /// Newton's iteration from a stabilising gain (Kleinman / Hewer).
    fn newton_from_gain(&self, mut k: Dense) -> Option<Dense> {
        let n = self.n();
        let mut p_old: Option<Dense> = None;
        let mut rk = Dense::zeros(k.rows(), n);
        for _ in 0..MAX_NEWTON_FALLBACK {
            let mut ac = self.a.clone();
            mm_add(&mut ac, &self.b, &k, -1.0);
            let mut f = self.q.clone();
            mm(&mut rk, &self.r, &k);
            mm_add(&mut f, &Dense::transpose_of(&k), &rk, 1.0);
            let p = match self.time {
                Time::Continuous => lyapunov(&ac, &f)?,
                Time::Discrete => stein(&ac, &f)?,
            };
            if let Some(po) = &p_old {
                let mut change = p.clone();
                change.add_scaled(po, -1.0);
                if change.fro() <= 1e-15 * p.fro().max(f64::MIN_POSITIVE) {
                    return Some(p);
                }
            }
            k = self.evaluate(p.clone()).k;
            p_old = Some(p);
        }
        p_old
    }

    /// The doubling's answer for the state weight `q`.
    fn sda(&self, q: &Dense, start: Start) -> Result<Dense, &'static str> {
        let sym = match (self.time, start) {
            (Time::Continuous, _) => cayley(&self.a, &self.g, q)?,
            (Time::Discrete, Start::Transformed) => match mobius(&self.a, &self.g, q) {
                Some(sym) => sym,
                None => return self.sda(q, Start::Direct),
            },
            (Time::Discrete, Start::Direct) => Symplectic {
                e: self.a.clone(),
                g: self.g.clone(),
                h: q.clone(),
            },
        };
        match doubling(sym) {
            Ok((x, _)) => Ok(x),
            Err(_) if self.time == Time::Discrete && start == Start::Transformed => {
                self.sda(q, Start::Direct)
            }
            Err(f) => Err(f.describe()),
        }
    }
}

fn relative(num: f64, den: f64) -> f64 {
    if den > 0.0 { num / den } else { num }
}

/// Standard symplectic form of the Cayley-transformed Hamiltonian pencil:
/// with `A_γ = A − γI`, `W = A_γ + G A_γ⁻ᵀ Q`:
/// `E = I + 2γ W⁻¹`, `G₀ = 2γ W⁻¹ G A_γ⁻ᵀ`, `H₀ = 2γ A_γ⁻ᵀ Q W⁻¹`.
fn cayley(a: &Dense, g: &Dense, q: &Dense) -> Result<Symplectic, &'static str> {
    let n = a.rows();
    // γ: geometric mean of the Hamiltonian's eigenvalue magnitudes.
    let ham = block2(a, g, q, |bi, bj, x| if (bi, bj) == (0, 0) { x } else { -x });
    let mut lu2 = Lu::new(2 * n);
    if lu2.factor(&ham).is_none_or(|r| r < 1e-15) {
        return Err("the Hamiltonian has an eigenvalue at 0");
    }
    let mut gamma = (lu2.log_abs_det() / (2 * n) as f64).exp();
    if !(gamma.is_finite() && gamma > 0.0) {
        gamma = ham.fro() / ((2 * n) as f64).sqrt();
    }
    let mut lu = Lu::new(n);
    let mut ag = a.clone();
    let mut ok = false;
    for _ in 0..6 {
        ag.copy_from(a);
        ag.add_diag(-gamma);
        if lu.factor(&ag).is_some_and(|r| r > 1e-10) {
            ok = true;
            break;
        }
        gamma *= 1.37;
    }
    if !ok {
        return Err("no usable Cayley shift");
    }
    // T1 = A_γ⁻ᵀ Q (from T1ᵀ = Qᵀ A_γ⁻¹, Q symmetric) ; Xᵀ = (A_γ⁻¹ G)ᵀ ;
    // W = A_γ + G T1
    let mut t1t = q.clone();
    lu.solve_transpose_rows_in_place(&mut t1t);
    let t1 = Dense::transpose_of(&t1t);
    let mut xt = g.clone();
    lu.solve_rows_in_place(&mut xt);
    let mut w = ag;
    mm_add(&mut w, g, &t1, 1.0);
    let mut luw = Lu::new(n);
    if luw.factor(&w).is_none() {
        return Err("the Cayley-transformed pencil is singular");
    }
    // E = I + 2γ W⁻¹
    let mut et = Dense::identity(n);
    luw.solve_rows_in_place(&mut et);
    let mut e = Dense::transpose_of(&et);
    e.scale(2.0 * gamma);
    e.add_diag(1.0);
    // G₀ = 2γ W⁻¹ Xᵀ, symmetrised (so its transpose will do)
    let mut g0 = Dense::transpose_of(&xt);
    luw.solve_rows_in_place(&mut g0);
    g0.scale(2.0 * gamma);
    // H₀ = 2γ T1 W⁻¹ = 2γ (W⁻ᵀ T1ᵀ)ᵀ
    let mut h0 = t1;
    luw.solve_transpose_rows_in_place(&mut h0);
    h0.scale(2.0 * gamma);
    g0.symmetrize();
    h0.symmetrize();
    Ok(Symplectic { e, g: g0, h: h0 })
}

/// The 2n x 2n matrix `[[f(A), f(G)], [f(Q), f(Aᵀ)]]` with `f = entry(block
/// row, block column, value)`.
fn block2(a: &Dense, g: &Dense, q: &Dense, entry: impl Fn(usize, usize, f64) -> f64) -> Dense {
    let n = a.rows();
    let mut m = Dense::zeros(2 * n, 2 * n);
    for j in 0..n {
        for i in 0..n {
            *m.at_mut(i, j) = entry(0, 0, a.at(i, j));
            *m.at_mut(i, n + j) = entry(0, 1, g.at(i, j));
            *m.at_mut(n + i, j) = entry(1, 0, q.at(i, j));
            *m.at_mut(n + i, n + j) = entry(1, 1, a.at(j, i));
        }
    }
    m
}

/// Standard symplectic form of the DARE's pencil `M − λL`,
/// `M = [[A, 0], [−Q, I]]`, `L = [[I, G], [0, Aᵀ]]`, after the Möbius map
/// `λ → (λ − a)/(1 − aλ)` (which keeps the unit disk and the pairing λ ↔ 1/λ):
/// `T = (L − aM)⁻¹(M − aL)`, then `E₀ = T₂₂⁻ᵀ`, `G₀ = −T₁₂T₂₂⁻¹`,
/// `H₀ = −T₂₂⁻¹T₂₁`. `a = (1 − γ)/(1 + γ)` with
/// `γ = (|det(M − L)| / |det(M + L)|)^(1/2n)`: the Cayley shift of CARE applied
/// to the bilinear image `μ = (λ − 1)/(λ + 1)` of the spectrum, so a closed
/// loop near 1 (a finely sampled continuous system) converges as fast as CARE.
/// `None` when `|a|` is small or a matrix on the way is singular.
fn mobius(a: &Dense, g: &Dense, q: &Dense) -> Option<Symplectic> {
    let n = a.rows();
    let mut lu = Lu::new(2 * n);
    let lm = {
        let d = combo(a, g, q, 1.0, -1.0);
        lu.factor(&d).filter(|r| *r > 1e-14)?;
        lu.log_abs_det()
    };
    let lp = {
        let d = combo(a, g, q, 1.0, 1.0);
        lu.factor(&d).filter(|r| *r > 1e-14)?;
        lu.log_abs_det()
    };
    let gamma = ((lm - lp) / (2 * n) as f64).exp();
    let shift = (1.0 - gamma) / (1.0 + gamma);
    if !shift.is_finite() || shift.abs() < MOBIUS_MIN {
        return None;
    }
    // T = (L − aM)⁻¹ (M − aL)
    let lt = combo(a, g, q, -shift, 1.0);
    lu.factor(&lt).filter(|r| *r > 1e-14)?;
    let mut tt = Dense::transpose_of(&combo(a, g, q, 1.0, -shift));
    lu.solve_rows_in_place(&mut tt);
    let t = Dense::transpose_of(&tt);
    let block = |bi: usize, bj: usize| {
        let mut m = Dense::zeros(n, n);
        for j in 0..n {
            for i in 0..n {
                *m.at_mut(i, j) = t.at(bi * n + i, bj * n + j);
            }
        }
        m
    };
    let (t12, t21, t22) = (block(0, 1), block(1, 0), block(1, 1));
    let mut lu22 = Lu::new(n);
    lu22.factor(&t22).filter(|r| *r > 1e-14)?;
    // E₀ = T₂₂⁻ᵀ = (Iᵀ T₂₂⁻¹)ᵀ
    let mut et = Dense::identity(n);
    lu22.solve_transpose_rows_in_place(&mut et);
    let e = Dense::transpose_of(&et);
    // H₀ = −T₂₂⁻¹ T₂₁
    let mut h = t21;
    lu22.solve_in_place(&mut h);
    h.scale(-1.0);
    // G₀ = −T₁₂ T₂₂⁻¹
    let mut g0 = t12;
    lu22.solve_transpose_rows_in_place(&mut g0);
    g0.scale(-1.0);
    g0.symmetrize();
    h.symmetrize();
    let ok = e.all_finite() && g0.all_finite() && h.all_finite();
    ok.then_some(Symplectic { e, g: g0, h })
}

/// `alpha M + beta L` of the DARE's pencil:
/// `[[alpha A + beta I, beta G], [−alpha Q, alpha I + beta Aᵀ]]`.
fn combo(a: &Dense, g: &Dense, q: &Dense, alpha: f64, beta: f64) -> Dense {
    let n = a.rows();
    let mut m = block2(a, g, q, |bi, bj, x| match (bi, bj) {
        (0, 0) => alpha * x,
        (0, 1) => beta * x,
        (1, 0) => -alpha * x,
        _ => beta * x,
    });
    for i in 0..n {
        *m.at_mut(i, i) += beta;
        *m.at_mut(n + i, n + i) += alpha;
    }
    m
}

fn solve(pb: Problem) -> Result<AreSolution, RiccatiError> {
    let first = solve_from(&pb, Start::Transformed);
    let best = match (&first, pb.time) {
        (Ok(c), Time::Discrete) if c.residual > MOBIUS_RETRY_ABOVE => {
            match solve_from(&pb, Start::Direct) {
                Ok(d) if d.residual < c.residual => Ok(d),
                _ => first,
            }
        }
        _ => first,
    }?;
    let Candidate { p, k, residual, .. } = best;
    if !(p.all_finite() && k.all_finite() && residual.is_finite()) {
        return Err(RiccatiError::no_solution("the solution is not finite"));
    }
    if residual > 1e-6 {
        return Err(RiccatiError::no_solution(format!(
            "the best candidate leaves a relative residual of {residual:e}"
        )));
    }
    Ok(AreSolution {
        p: p.to_mat(),
        k: k.to_mat(),
        residual,
    })
}

/// Doubling from `start`, then Newton refinement while it helps.
fn solve_from(pb: &Problem, start: Start) -> Result<Candidate, RiccatiError> {
    let p0 = match pb.sda(&pb.q, start) {
        Ok(p) => p,
        Err(why) => {
            let (a, b, q) = (pb.a.to_mat(), pb.b.to_mat(), pb.q.to_mat());
            if let Some(e) = obstruction(&a, &b, &q, pb.time) {
                return Err(e);
            }
            fallback(pb).ok_or_else(|| RiccatiError::no_solution(why))?
        }
    };
    let mut p = p0;
    p.symmetrize();
    let mut best = pb.evaluate(p);
    for _ in 0..MAX_NEWTON {
        if best.residual <= REFINE_ABOVE {
            break;
        }
        let Some(p1) = pb.newton_correction(&best) else {
            break;
        };
        let next = pb.evaluate(p1);
        if next.residual.is_nan() || next.residual >= best.residual {
            break;
        }
        best = next;
    }
    Ok(best)
}

/// Newton's iteration from the gain of the better-posed problem `Q + δI`.
fn fallback(pb: &Problem) -> Option<Dense> {
    let delta = pb.q.max_abs().max(1.0);
    let mut qd = pb.q.clone();
    qd.add_diag(delta);
    let pd = pb.sda(&qd, Start::Transformed).ok()?;
    let k0 = pb.evaluate(pd).k;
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
