//! The double integrator of any dimension d (state `[x; ẋ]`, control = the
//! acceleration) and the minimal-intervention gains of eq. (5)–(7).
//!
//! With `Q_t = blockdiag(Σ_t⁻¹, 0)` and `R = r I`, the gain `K_t = [Kp_t, Kv_t]`
//! splits into the stiffness Kp_t and the damping Kv_t (both d x d).
//! [`min_intervention_gains`] takes the covariances and one [`GainSettings`]
//! (step, control weight, [`Horizon`], [`Terminal`]):
//!
//! * [`Horizon::FiniteDiscrete`]: the exactly discretised system with step dt,
//!   backward recursion from the terminal cost `P_T`; `K_t` uses `P_{t+1}`, so
//!   the last gain `K_{T−1}` only sees `P_T`.
//! * [`Horizon::FiniteContinuous`]: the Riccati ODE, Q linear between the
//!   samples, from the terminal cost at `(T−1)dt`; K at the sample times, so
//!   `K_{T−1}` is the terminal cost's gain.
//! * [`Horizon::Infinite`]: eq. (7), the continuous CARE with `Q_t` alone at
//!   each t, by its closed form `Kp = sqrtm(Σ⁻¹/r)`, `Kv = sqrtm(2 Kp)`
//!   (from the CARE's blocks: `P₁₂² = r Σ⁻¹`, `P₂₂² = 2r P₁₂`, `K = [P₁₂, P₂₂]/r`).
//!   The terminal cost does not apply.
//!
//! The terminal cost of both finite horizons ([`Terminal`]):
//!
//! * [`Terminal::Zero`]: `P_T = 0` (the paper's example): the gains fall to 0
//!   at the end of the horizon (`K_{T−1} = 0`), the arm is released.
//! * [`Terminal::Stationary`]: `P_T` is the stabilising solution of the
//!   algebraic Riccati equation for the last weight `Q_{T−1}`: the DARE of the
//!   discretised system for [`Horizon::FiniteDiscrete`] (solved by
//!   [`solve_dare`]), the CARE for
//!   [`Horizon::FiniteContinuous`] (its closed form `P₁₂ = r Kp`, `P₂₂ = r Kv`,
//!   `P₁₁ = r Kp Kv`). `P_T` is then a fixed point of the recursion for
//!   `Q_{T−1}`, so the last gains equal the infinite-horizon gains there (the
//!   discrete ones for the recursion, which approach the closed form as
//!   dt → 0), and a constant Q gives constant gains along the whole horizon.
//!
//! ```
//! use faer::mat;
//! use riccati::double_integrator::{GainSettings, Horizon, Terminal, min_intervention_gains};
//!
//! let sigmas = vec![mat![[0.25]]; 50];
//! let zero = GainSettings { dt: 0.01, r: 1.0, horizon: Horizon::FiniteContinuous, terminal: Terminal::Zero };
//! let stat = GainSettings { terminal: Terminal::Stationary, ..zero };
//! let (gz, gs) = (min_intervention_gains(&sigmas, &zero)?, min_intervention_gains(&sigmas, &stat)?);
//! assert_eq!(gz.kp[49][(0, 0)], 0.0);                    // released at the end
//! assert!((gs.kp[49][(0, 0)] - 2.0).abs() < 1e-12);      // sqrt(1 / (r sigma))
//! assert!((gs.kp[0][(0, 0)] - 2.0).abs() < 1e-9);        // constant Q: constant gains
//! # Ok::<(), riccati::RiccatiError>(())
//! ```

use faer::{Mat, MatMut, MatRef};

use std::fmt;
use std::str::FromStr;

use crate::finite::{DiscreteStep, RiccatiOde};
use crate::kernels::{Chol, symmetrize};
use crate::{RiccatiError, solve_dare, validate};

/// `A = [[0, I], [0, 0]]` (2d x 2d) and `B = [[0], [I]]` (2d x d).
/// `d = 0` gives empty matrices.
pub fn continuous(d: usize) -> (Mat<f64>, Mat<f64>) {
    let a = Mat::from_fn(2 * d, 2 * d, |i, j| if j == i + d { 1.0 } else { 0.0 });
    let b = Mat::from_fn(2 * d, d, |i, j| if i == j + d { 1.0 } else { 0.0 });
    (a, b)
}

/// Exact zero-order-hold discretisation with step `dt`:
/// `A = [[I, dt I], [0, I]]`, `B = [[dt²/2 I], [dt I]]`.
///
/// # Errors
/// `dt` not finite and > 0.
pub fn discrete(d: usize, dt: f64) -> Result<(Mat<f64>, Mat<f64>), RiccatiError> {
    validate::positive("dt", dt)?;
    let a = Mat::from_fn(2 * d, 2 * d, |i, j| {
        if i == j {
            1.0
        } else if j == i + d {
            dt
        } else {
            0.0
        }
    });
    let b = Mat::from_fn(2 * d, d, |i, j| {
        if i == j {
            0.5 * dt * dt
        } else if i == j + d {
            dt
        } else {
            0.0
        }
    });
    Ok((a, b))
}

/// Which LQR gives the gains.
///
/// Names (for [`FromStr`] and [`Display`](fmt::Display)): `finite` (also
/// `finite-discrete`), `finite-continuous`, `infinite`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Horizon {
    /// Discrete backward recursion over the T samples from the terminal cost
    /// (the default).
    #[default]
    FiniteDiscrete,
    /// Continuous Riccati ODE over `[0, (T−1)dt]` from the terminal cost.
    FiniteContinuous,
    /// The algebraic equation at each t with `Q_t` alone (eq. 7), closed form.
    Infinite,
}

impl Horizon {
    /// Every horizon, in the order of the names.
    pub const ALL: [Horizon; 3] = [
        Horizon::FiniteDiscrete,
        Horizon::FiniteContinuous,
        Horizon::Infinite,
    ];

    /// The name: `finite`, `finite-continuous` or `infinite`.
    pub const fn name(self) -> &'static str {
        match self {
            Horizon::FiniteDiscrete => "finite",
            Horizon::FiniteContinuous => "finite-continuous",
            Horizon::Infinite => "infinite",
        }
    }
}

impl fmt::Display for Horizon {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Horizon {
    type Err = UnknownName;

    fn from_str(text: &str) -> Result<Self, UnknownName> {
        match text {
            "finite-discrete" => Ok(Horizon::FiniteDiscrete),
            _ => Horizon::ALL
                .into_iter()
                .find(|h| h.name() == text)
                .ok_or_else(|| UnknownName {
                    what: "horizon",
                    got: text.to_string(),
                    expected: "finite, finite-continuous or infinite",
                }),
        }
    }
}

/// The terminal cost `P_T` of a finite horizon (see the module docs).
///
/// Names: `stationary`, `zero`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Terminal {
    /// The stabilising solution of the algebraic Riccati equation for the last
    /// weight: the last gains equal the infinite-horizon gains there (the
    /// default).
    #[default]
    Stationary,
    /// Zero terminal cost: the gains fall to 0 at the end (the paper's example).
    Zero,
}

impl Terminal {
    /// Both terminal costs, in the order of the names.
    pub const ALL: [Terminal; 2] = [Terminal::Stationary, Terminal::Zero];

    /// The name: `stationary` or `zero`.
    pub const fn name(self) -> &'static str {
        match self {
            Terminal::Stationary => "stationary",
            Terminal::Zero => "zero",
        }
    }
}

impl fmt::Display for Terminal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Terminal {
    type Err = UnknownName;

    fn from_str(text: &str) -> Result<Self, UnknownName> {
        Terminal::ALL
            .into_iter()
            .find(|t| t.name() == text)
            .ok_or_else(|| UnknownName {
                what: "terminal cost",
                got: text.to_string(),
                expected: "stationary or zero",
            })
    }
}

/// A name that is not one of a [`Horizon`]'s or [`Terminal`]'s.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownName {
    what: &'static str,
    got: String,
    expected: &'static str,
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown {} '{}' (expected {})",
            self.what, self.got, self.expected
        )
    }
}

impl std::error::Error for UnknownName {}

/// Everything [`min_intervention_gains`] needs besides the covariances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainSettings {
    /// Sample step (> 0): seconds along time, or the arm-index spacing.
    pub dt: f64,
    /// Control weight r of `R = r I` (> 0).
    pub r: f64,
    /// Which LQR.
    pub horizon: Horizon,
    /// Terminal cost of a finite horizon (ignored by [`Horizon::Infinite`]).
    pub terminal: Terminal,
}

/// Stiffness and damping gains along the horizon.
#[derive(Debug, Clone)]
pub struct Gains {
    /// Stiffness matrices Kp_t (d x d), one per sample.
    pub kp: Vec<Mat<f64>>,
    /// Damping matrices Kv_t (d x d), one per sample.
    pub kv: Vec<Mat<f64>>,
}

/// Minimal-intervention gains from the covariances `sigmas` (T of them, d x d,
/// symmetric positive definite): `Q_t = blockdiag(Σ_t⁻¹, 0)`, `R = r I`, with
/// the step, horizon and terminal cost of `settings` (see the module docs for
/// which t each gain refers to).
///
/// # Errors
/// Empty `sigmas`, a Σ_t that is not d x d, finite, symmetric and positive
/// definite (named `sigmas[t]`), `dt` or `r` not finite and > 0, or (only for
/// [`Terminal::Stationary`] with [`Horizon::FiniteDiscrete`]) a DARE that
/// [`solve_dare`] cannot solve.
pub fn min_intervention_gains(
    sigmas: &[Mat<f64>],
    settings: &GainSettings,
) -> Result<Gains, RiccatiError> {
    let GainSettings {
        dt,
        r,
        horizon,
        terminal,
    } = *settings;
    let Some(first) = sigmas.first() else {
        return Err(RiccatiError::Empty {
            name: "sigmas".into(),
        });
    };
    let d = validate::square("sigmas[0]", first.as_ref())?;
    validate::positive("dt", dt)?;
    validate::positive("r", r)?;
    let t_len = sigmas.len();
    let mut kp: Vec<Mat<f64>> = (0..t_len).map(|_| Mat::zeros(d, d)).collect();
    let mut kv: Vec<Mat<f64>> = (0..t_len).map(|_| Mat::zeros(d, d)).collect();
    let mut chol = Chol::new(d);
    let stationary = terminal == Terminal::Stationary;
    match horizon {
        Horizon::Infinite => {
            let mut eig = Jacobi::new(d);
            for (t, ((s, kp_t), kv_t)) in sigmas.iter().zip(&mut kp).zip(&mut kv).enumerate() {
                check_sigma(t, s.as_ref(), d, &mut chol)?;
                eig.closed_form(t, s.as_ref(), r, kp_t.as_mut(), kv_t.as_mut())?;
            }
        }
        Horizon::FiniteDiscrete => {
            let (a, b) = discrete(d, dt)?;
            let rm = Mat::<f64>::identity(d, d) * r;
            let n = 2 * d;
            let mut q = Mat::<f64>::zeros(n, n);
            let (mut p_next, mut p) = (Mat::<f64>::zeros(n, n), Mat::<f64>::zeros(n, n));
            let mut k = Mat::<f64>::zeros(d, n);
            let mut ws = DiscreteStep::new(a.as_ref(), b.as_ref(), rm.as_ref());
            for t in (0..t_len).rev() {
                let (Some(s), Some(kp_t), Some(kv_t)) =
                    (sigmas.get(t), kp.get_mut(t), kv.get_mut(t))
                else {
                    continue;
                };
                check_sigma(t, s.as_ref(), d, &mut chol)?;
                weight(&mut chol, q.as_mut(), d);
                if stationary && t + 1 == t_len {
                    p_next = solve_dare(a.as_ref(), b.as_ref(), q.as_ref(), rm.as_ref())?.p;
                }
                ws.step(q.as_ref(), p_next.as_ref(), p.as_mut(), k.as_mut())?;
                kp_t.copy_from(k.as_ref().subcols(0, d));
                kv_t.copy_from(k.as_ref().subcols(d, d));
                std::mem::swap(&mut p, &mut p_next);
            }
        }
        Horizon::FiniteContinuous => {
            let (a, _) = continuous(d);
            let n = 2 * d;
            let mut g = Mat::<f64>::zeros(n, n);
            for i in d..n {
                g[(i, i)] = 1.0 / r;
            }
            let mut ode = RiccatiOde::new(a.as_ref(), g);
            let mut q_late = Mat::<f64>::zeros(n, n);
            let mut q_early = Mat::<f64>::zeros(n, n);
            let mut p = Mat::<f64>::zeros(n, n);
            for t in (0..t_len).rev() {
                let (Some(s), Some(kp_t), Some(kv_t)) =
                    (sigmas.get(t), kp.get_mut(t), kv.get_mut(t))
                else {
                    continue;
                };
                check_sigma(t, s.as_ref(), d, &mut chol)?;
                weight(&mut chol, q_early.as_mut(), d);
                if t + 1 < t_len {
                    ode.interval(p.as_mut(), q_late.as_ref(), q_early.as_ref(), dt)?;
                } else if stationary {
                    stationary_care(t, s.as_ref(), r, p.as_mut())?;
                }
                // K = R⁻¹BᵀP = [P₂₁, P₂₂] / r
                for j in 0..d {
                    for i in 0..d {
                        kp_t[(i, j)] = p[(d + i, j)] / r;
                        kv_t[(i, j)] = p[(d + i, d + j)] / r;
                    }
                }
                std::mem::swap(&mut q_late, &mut q_early);
            }
        }
    }
    Ok(Gains { kp, kv })
}

/// The stabilising CARE solution of the double integrator for `Q = blockdiag(Σ⁻¹, 0)`,
/// `R = r I`, into `p` (2d x 2d): `P₁₂ = P₂₁ = r Kp`, `P₂₂ = r Kv`, `P₁₁ = r Kp Kv`
/// with the closed-form `Kp`, `Kv` (which commute, so `P₁₁` is symmetric).
fn stationary_care(
    t: usize,
    s: MatRef<'_, f64>,
    r: f64,
    mut p: MatMut<'_, f64>,
) -> Result<(), RiccatiError> {
    let d = s.nrows();
    let mut kp = Mat::<f64>::zeros(d, d);
    let mut kv = Mat::<f64>::zeros(d, d);
    Jacobi::new(d).closed_form(t, s, r, kp.as_mut(), kv.as_mut())?;
    let p11 = &kp * &kv;
    for j in 0..d {
        for i in 0..d {
            p[(i, j)] = r * p11[(i, j)];
            p[(i, d + j)] = r * kp[(i, j)];
            p[(d + i, j)] = r * kp[(i, j)];
            p[(d + i, d + j)] = r * kv[(i, j)];
        }
    }
    symmetrize(p);
    Ok(())
}

/// Σ_t must be d x d, finite, symmetric and positive definite; leaves its
/// Cholesky factor in `chol`.
fn check_sigma(
    t: usize,
    s: MatRef<'_, f64>,
    d: usize,
    chol: &mut Chol,
) -> Result<(), RiccatiError> {
    let name = || format!("sigmas[{t}]");
    if s.nrows() != d || s.ncols() != d {
        return Err(RiccatiError::shape(
            &name(),
            s.nrows(),
            s.ncols(),
            format!("{d}x{d} (as sigmas[0])"),
        ));
    }
    validate::finite(&name(), s)?;
    validate::symmetric(&name(), s)?;
    if !chol.factor(s) {
        return Err(RiccatiError::NotPositiveDefinite { name: name() });
    }
    Ok(())
}

/// Writes `blockdiag(Σ⁻¹, 0)` into `q` (2d x 2d) from Σ's factor in `chol`.
fn weight(chol: &mut Chol, mut q: MatMut<'_, f64>, d: usize) {
    q.fill(0.0);
    let mut block = q.as_mut().submatrix_mut(0, 0, d, d);
    for i in 0..d {
        block[(i, i)] = 1.0;
    }
    chol.solve_in_place(block.as_mut());
    symmetrize(block);
}

/// Cyclic Jacobi eigen-solver for small symmetric matrices (in place, no allocation).
struct Jacobi {
    m: Mat<f64>,
    v: Mat<f64>,
}

impl Jacobi {
    fn new(d: usize) -> Self {
        Self {
            m: Mat::zeros(d, d),
            v: Mat::zeros(d, d),
        }
    }

    /// Eigen-decomposition of `s` into `self.v` (columns) and `diag(self.m)`.
    fn decompose(&mut self, s: MatRef<'_, f64>) {
        let d = s.nrows();
        self.m.copy_from(s);
        self.v.fill(0.0);
        for i in 0..d {
            self.v[(i, i)] = 1.0;
        }
        for _sweep in 0..64 {
            let mut off = 0.0;
            let mut diag = 0.0;
            for j in 0..d {
                diag += self.m[(j, j)] * self.m[(j, j)];
                for i in 0..j {
                    off += self.m[(i, j)] * self.m[(i, j)];
                }
            }
            if off <= 1e-32 * diag || off == 0.0 {
                return;
            }
            for p in 0..d {
                for q in (p + 1)..d {
                    let apq = self.m[(p, q)];
                    if apq == 0.0 {
                        continue;
                    }
                    let app = self.m[(p, p)];
                    let aqq = self.m[(q, q)];
                    let theta = (aqq - app) / (2.0 * apq);
                    let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                    let t = if theta == 0.0 { 1.0 } else { t };
                    let c = 1.0 / (t * t + 1.0).sqrt();
                    let sn = t * c;
                    for k in 0..d {
                        let mkp = self.m[(k, p)];
                        let mkq = self.m[(k, q)];
                        self.m[(k, p)] = c * mkp - sn * mkq;
                        self.m[(k, q)] = sn * mkp + c * mkq;
                    }
                    for k in 0..d {
                        let mpk = self.m[(p, k)];
                        let mqk = self.m[(q, k)];
                        self.m[(p, k)] = c * mpk - sn * mqk;
                        self.m[(q, k)] = sn * mpk + c * mqk;
                    }
                    self.m[(p, q)] = 0.0;
                    self.m[(q, p)] = 0.0;
                    for k in 0..d {
                        let vkp = self.v[(k, p)];
                        let vkq = self.v[(k, q)];
                        self.v[(k, p)] = c * vkp - sn * vkq;
                        self.v[(k, q)] = sn * vkp + c * vkq;
                    }
                }
            }
        }
    }

    /// `Kp = sqrtm(Σ⁻¹/r)`, `Kv = sqrtm(2 Kp)` through Σ = V Λ Vᵀ.
    fn closed_form(
        &mut self,
        t: usize,
        s: MatRef<'_, f64>,
        r: f64,
        mut kp: MatMut<'_, f64>,
        mut kv: MatMut<'_, f64>,
    ) -> Result<(), RiccatiError> {
        self.decompose(s);
        let d = s.nrows();
        kp.fill(0.0);
        kv.fill(0.0);
        for e in 0..d {
            let lam = self.m[(e, e)];
            if lam.is_nan() || lam <= 0.0 {
                return Err(RiccatiError::NotPositiveDefinite {
                    name: format!("sigmas[{t}]"),
                });
            }
            let wp = (1.0 / (r * lam)).sqrt();
            let wv = (2.0 * wp).sqrt();
            for j in 0..d {
                let vj = self.v[(j, e)];
                for i in 0..d {
                    let vij = self.v[(i, e)] * vj;
                    kp[(i, j)] += wp * vij;
                    kv[(i, j)] += wv * vij;
                }
            }
        }
        Ok(())
    }
}
