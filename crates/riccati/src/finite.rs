//! Finite horizon: the discrete backward recursion and the continuous Riccati
//! ODE, both with time-varying state weights.
//!
//! Discrete (docs/cli.md, `stiffness riccati`): `P_T = terminal`, and for t = T−1, …, 0
//! `K_t = (R + BᵀP_{t+1}B)⁻¹BᵀP_{t+1}A`, `P_t = Q_t + AᵀP_{t+1}(A − BK_t)`
//! (symmetrised after each step). K_t uses P_{t+1}.
//!
//! Continuous: `−Ṗ = AᵀP + PA − PBR⁻¹BᵀP + Q(t)` integrated backwards from
//! `P((T−1)dt) = terminal`, Q linear between the samples, with the adaptive
//! Dormand–Prince 5(4) pair (relative tolerance [`ODE_RTOL`] on each step's
//! largest entry); `K_i = R⁻¹BᵀP(i dt)` at the sample times.

use faer::{Mat, MatMut, MatRef};

use crate::finite_fixed::{self, Recursion};
use crate::kernels::{Chol, Dense, mm, mm_add, symmetrize};
use crate::{RiccatiError, validate};

/// Local relative tolerance of the adaptive ODE integrator.
pub const ODE_RTOL: f64 = 1e-11;

/// Whole sequences of a finite-horizon solution, stored contiguously: one
/// allocation holds every P_t and one every K_t (column-major, one matrix
/// after the other), so that a long horizon costs two allocations, not one
/// per matrix. Read them through [`FiniteSolution::p`], [`FiniteSolution::k`]
/// (one step) or [`FiniteSolution::p_seq`], [`FiniteSolution::k_seq`] (all,
/// in time order), each a view into the storage.
#[derive(Debug, Clone, PartialEq)]
pub struct FiniteSolution {
    n: usize,
    m: usize,
    p_count: usize,
    k_count: usize,
    p: Vec<f64>,
    k: Vec<f64>,
}

impl FiniteSolution {
    /// Zeros for `p_count` matrices P (n x n) and `k_count` gains K (m x n).
    fn zeros(n: usize, m: usize, p_count: usize, k_count: usize) -> Self {
        Self {
            n,
            m,
            p_count,
            k_count,
            p: vec![0.0; p_count * n * n],
            k: vec![0.0; k_count * m * n],
        }
    }

    /// The state dimension n (P_t is n x n, K_t is m x n).
    pub fn state_dim(&self) -> usize {
        self.n
    }

    /// The input dimension m.
    pub fn input_dim(&self) -> usize {
        self.m
    }

    /// Number of cost-to-go matrices: T+1 (P_0 … P_T) for the discrete
    /// recursion, T (at the sample times) for the continuous ODE.
    pub fn p_len(&self) -> usize {
        self.p_count
    }

    /// Number of gains, T: `u_t = −K_t x_t`.
    pub fn k_len(&self) -> usize {
        self.k_count
    }

    /// P_t (n x n), `None` when `t >= p_len()`.
    pub fn p(&self, t: usize) -> Option<MatRef<'_, f64>> {
        let len = self.n * self.n;
        let slice = self.p.get(t * len..(t + 1) * len)?;
        (t < self.p_count).then(|| MatRef::from_column_major_slice(slice, self.n, self.n))
    }

    /// K_t (m x n), `None` when `t >= k_len()`.
    pub fn k(&self, t: usize) -> Option<MatRef<'_, f64>> {
        let len = self.m * self.n;
        let slice = self.k.get(t * len..(t + 1) * len)?;
        (t < self.k_count).then(|| MatRef::from_column_major_slice(slice, self.m, self.n))
    }

    /// P_0, P_1, … in time order.
    pub fn p_seq(&self) -> impl DoubleEndedIterator<Item = MatRef<'_, f64>> + ExactSizeIterator {
        let n = self.n;
        self.p
            .chunks_exact((n * n).max(1))
            .take(self.p_count)
            .map(move |c| MatRef::from_column_major_slice(c, n, n))
    }

    /// K_0, K_1, … in time order.
    pub fn k_seq(&self) -> impl DoubleEndedIterator<Item = MatRef<'_, f64>> + ExactSizeIterator {
        let (n, m) = (self.n, self.m);
        self.k
            .chunks_exact((m * n).max(1))
            .take(self.k_count)
            .map(move |c| MatRef::from_column_major_slice(c, m, n))
    }

    /// P_t to write (n x n); `None` out of range.
    fn p_mut(&mut self, t: usize) -> Option<MatMut<'_, f64>> {
        let len = self.n * self.n;
        let slice = self.p.get_mut(t * len..(t + 1) * len)?;
        Some(MatMut::from_column_major_slice_mut(slice, self.n, self.n))
    }

    /// K_t to write (m x n); `None` out of range.
    fn k_mut(&mut self, t: usize) -> Option<MatMut<'_, f64>> {
        let len = self.m * self.n;
        let slice = self.k.get_mut(t * len..(t + 1) * len)?;
        Some(MatMut::from_column_major_slice_mut(slice, self.m, self.n))
    }
}

/// Validates `(A, B, R, Q_seq, terminal)`; returns `(n, m)`.
fn validate_all(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    q_seq: &[Mat<f64>],
    terminal: Option<MatRef<'_, f64>>,
    chol_r: &mut Chol,
) -> Result<(usize, usize), RiccatiError> {
    let (n, m) = validate::system(a, b, r, chol_r)?;
    if q_seq.is_empty() {
        return Err(RiccatiError::Empty {
            name: "Q_seq".into(),
        });
    }
    let mut chol = Chol::new(n);
    for (t, q) in q_seq.iter().enumerate() {
        if validate::is_weight(q.as_ref(), n, &mut chol) {
            continue;
        }
        let name = format!("Q_seq[{t}]");
        validate::shape(&name, q.as_ref(), n, n, "as A")?;
        validate::psd(&name, q.as_ref(), &mut chol)?;
    }
    if let Some(p) = terminal {
        validate::shape("terminal", p, n, n, "as A")?;
        validate::psd("terminal", p, &mut chol)?;
    }
    Ok((n, m))
}

/// The recursion's failure: `R + BᵀPB` not positive definite.
fn indefinite() -> RiccatiError {
    RiccatiError::no_solution("R + BᵀPB lost positive definiteness in the recursion")
}

/// Workspace of one step of the discrete recursion (no allocation per step).
pub(crate) struct DiscreteStep {
    a: Dense,
    at: Dense,
    b: Dense,
    bt: Dense,
    r: Dense,
    p_next: Dense,
    p: Dense,
    k: Dense,
    btp: Dense,
    s: Dense,
    acl: Dense,
    pacl: Dense,
    chol: Chol,
}

impl DiscreteStep {
    pub(crate) fn new(a: MatRef<'_, f64>, b: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Self {
        let (n, m) = (b.nrows(), b.ncols());
        let a = Dense::from_ref(a);
        let b = Dense::from_ref(b);
        Self {
            at: Dense::transpose_of(&a),
            bt: Dense::transpose_of(&b),
            a,
            b,
            r: Dense::from_ref(r),
            p_next: Dense::zeros(n, n),
            p: Dense::zeros(n, n),
            k: Dense::zeros(m, n),
            btp: Dense::zeros(m, n),
            s: Dense::zeros(m, m),
            acl: Dense::zeros(n, n),
            pacl: Dense::zeros(n, n),
            chol: Chol::new(m),
        }
    }

    /// From `p_next` = P_{t+1} and `q` = Q_t writes P_t into `p` and K_t into `k`.
    pub(crate) fn step(
        &mut self,
        q: MatRef<'_, f64>,
        p_next: MatRef<'_, f64>,
        p: MatMut<'_, f64>,
        k: MatMut<'_, f64>,
    ) -> Result<(), RiccatiError> {
        self.p.copy_from_ref(q);
        self.p_next.copy_from_ref(p_next);
        self.advance()?;
        self.p.write_to(p);
        self.k.write_to(k);
        Ok(())
    }

    /// One step on the workspace: from `self.p_next` = P_{t+1} and `self.p` =
    /// Q_t, `self.p` becomes P_t and `self.k` K_t.
    fn advance(&mut self) -> Result<(), RiccatiError> {
        mm(&mut self.btp, &self.bt, &self.p_next);
        self.s.copy_from(&self.r);
        mm_add(&mut self.s, &self.btp, &self.b, 1.0);
        mm(&mut self.k, &self.btp, &self.a);
        if !self.chol.factor(self.s.as_ref()) {
            return Err(indefinite());
        }
        self.chol.solve_dense(&mut self.k);
        self.acl.copy_from(&self.a);
        mm_add(&mut self.acl, &self.b, &self.k, -1.0);
        mm(&mut self.pacl, &self.p_next, &self.acl);
        mm_add(&mut self.p, &self.at, &self.pacl, 1.0);
        self.p.symmetrize();
        Ok(())
    }
}

/// Discrete finite-horizon LQR: the backward recursion of docs/cli.md over
/// `T = q_seq.len()` steps from `P_T = terminal` (zero when `None`).
///
/// Returns `P_0 … P_T` (T+1) and `K_0 … K_{T−1}` (T), K_t computed from P_{t+1}.
///
/// # Errors
/// Shapes, non-finite entries, Q_t or terminal not symmetric PSD (named
/// `Q_seq[t]`, `terminal`), R not PD, an empty `q_seq`.
pub fn finite_discrete(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    q_seq: &[Mat<f64>],
    terminal: Option<MatRef<'_, f64>>,
) -> Result<FiniteSolution, RiccatiError> {
    let mut chol_r = Chol::new(r.nrows());
    let (n, m) = validate_all(a, b, r, q_seq, terminal, &mut chol_r)?;
    let t_len = q_seq.len();
    let mut ws = DiscreteStep::new(a, b, r);
    if let Some(term) = terminal {
        ws.p_next.copy_from_ref(term);
        ws.p_next.symmetrize();
    }
    // Filled backwards (P_T first), each output matrix written once, in place.
    let mut sol = FiniteSolution::zeros(n, m, t_len + 1, t_len);
    let fixed = finite_fixed::run(
        n,
        m,
        Recursion {
            a,
            b,
            r,
            terminal: ws.p_next.as_ref(),
            q: q_seq,
            p_out: &mut sol.p,
            k_out: &mut sol.k,
        },
    );
    match fixed {
        Some(true) => return Ok(sol),
        Some(false) => return Err(indefinite()),
        None => {}
    }
    if let Some(dst) = sol.p_mut(t_len) {
        ws.p_next.write_to(dst);
    }
    for (t, q) in q_seq.iter().enumerate().rev() {
        ws.p.copy_from_ref(q.as_ref());
        ws.advance()?;
        if let Some(dst) = sol.p_mut(t) {
            ws.p.write_to(dst);
        }
        if let Some(dst) = sol.k_mut(t) {
            ws.k.write_to(dst);
        }
        std::mem::swap(&mut ws.p, &mut ws.p_next);
    }
    debug_assert_eq!(m, ws.k.rows());
    Ok(sol)
}

/// Dormand–Prince 5(4) integrator of the Riccati ODE in time-to-go.
pub(crate) struct RiccatiOde {
    at: Dense,
    g: Dense,
    k: [Dense; 7],
    p: Dense,
    y: Dense,
    y5: Dense,
    err: Dense,
    atp: Dense,
    pg: Dense,
    q0: Dense,
    q1: Dense,
    h: f64,
}

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A_: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

impl RiccatiOde {
    /// `g` = B R⁻¹ Bᵀ.
    pub(crate) fn new(a: MatRef<'_, f64>, g: Mat<f64>) -> Self {
        let n = a.nrows();
        let z = || Dense::zeros(n, n);
        Self {
            at: Dense::transpose_of(&Dense::from_ref(a)),
            g: Dense::from_ref(g.as_ref()),
            k: [z(), z(), z(), z(), z(), z(), z()],
            p: z(),
            y: z(),
            y5: z(),
            err: z(),
            atp: z(),
            pg: z(),
            q0: z(),
            q1: z(),
            h: 0.0,
        }
    }

    /// dP/ds at `self.y` with weight `q0 + w (q1 − q0)` into `self.k[slot]`.
    fn rhs(&mut self, slot: usize, w: f64) {
        let n = self.y.rows();
        mm(&mut self.atp, &self.at, &self.y);
        mm(&mut self.pg, &self.y, &self.g);
        let Some(k) = self.k.get_mut(slot) else {
            return;
        };
        for j in 0..n {
            for i in 0..n {
                let (q0, q1) = (self.q0.at(i, j), self.q1.at(i, j));
                *k.at_mut(i, j) = q0 + w * (q1 - q0) + self.atp.at(i, j) + self.atp.at(j, i);
            }
        }
        mm_add(k, &self.pg, &self.y, -1.0);
    }

    /// `y = p + h Σ_j coef_j k_j` over the stages `j < st` of row `st`.
    fn stage_point(&mut self, st: usize, h: f64) {
        self.y.copy_from(&self.p);
        for (j, coef) in A_[st].iter().enumerate().take(st) {
            if *coef != 0.0 {
                self.y.add_scaled(&self.k[j], h * coef);
            }
        }
    }

    /// Integrates `dP/ds = AᵀP + PA − PGP + Q(s)` over `s ∈ [0, dt]` with
    /// `Q(0) = q0`, `Q(dt) = q1`, updating `p` in place.
    pub(crate) fn interval(
        &mut self,
        p: MatMut<'_, f64>,
        q0: MatRef<'_, f64>,
        q1: MatRef<'_, f64>,
        dt: f64,
    ) -> Result<(), RiccatiError> {
        self.p.copy_from_ref(p.as_ref());
        self.q0.copy_from_ref(q0);
        self.q1.copy_from_ref(q1);
        let result = self.integrate(dt);
        self.p.write_to(p);
        result
    }

    /// [`Self::interval`] on the workspace's `p`, `q0`, `q1`.
    fn integrate(&mut self, dt: f64) -> Result<(), RiccatiError> {
        let scale0 = self.q0.max_abs().max(self.q1.max_abs()) * dt;
        let mut s = 0.0;
        if self.h.is_nan() || self.h <= 0.0 {
            self.h = dt;
        }
        let mut h = self.h.min(dt);
        let mut steps = 0usize;
        // k[0] = f(p, 0)
        self.y.copy_from(&self.p);
        self.rhs(0, 0.0);
        while s < dt {
            steps += 1;
            if steps > 1_000_000 || h.is_nan() || h <= dt * 1e-14 {
                return Err(RiccatiError::no_solution(
                    "the Riccati ODE integrator could not reach its tolerance",
                ));
            }
            let last = s + h >= dt * (1.0 - 1e-12);
            if last {
                h = dt - s;
            }
            for (st, c) in C.iter().enumerate().skip(1) {
                self.stage_point(st, h);
                if st == 6 {
                    self.y5.copy_from(&self.y);
                }
                self.rhs(st, (s + c * h) / dt);
            }
            // error estimate
            self.err.fill(0.0);
            for (j, ej) in E.iter().enumerate() {
                self.err.add_scaled(&self.k[j], h * ej);
            }
            let scale = self.p.max_abs().max(self.y5.max_abs()).max(scale0 * 1e-3);
            let tol = ODE_RTOL * scale + f64::MIN_POSITIVE;
            let ratio = self.err.max_abs() / tol;
            if !ratio.is_finite() {
                return Err(RiccatiError::no_solution("the Riccati ODE diverged"));
            }
            let factor = if ratio == 0.0 {
                5.0
            } else {
                (0.9 * ratio.powf(-0.2)).clamp(0.2, 5.0)
            };
            if ratio <= 1.0 {
                s = if last { dt } else { s + h };
                self.p.copy_from(&self.y5);
                self.p.symmetrize();
                // FSAL: k[6] was evaluated at the new point.
                let (first, rest) = self.k.split_at_mut(1);
                if let (Some(k0), Some(k6)) = (first.first_mut(), rest.last()) {
                    k0.copy_from(k6);
                }
                if !last {
                    self.h = h * factor;
                }
                h *= factor;
            } else {
                h *= factor.min(1.0);
            }
        }
        Ok(())
    }
}

/// `G = B R⁻¹ Bᵀ` with R already factored in `chol_r`.
pub(crate) fn gain_matrix(b: MatRef<'_, f64>, chol_r: &mut Chol) -> Mat<f64> {
    let mut rib = b.transpose().to_owned();
    chol_r.solve_in_place(rib.as_mut());
    let mut g = b * &rib;
    symmetrize(g.as_mut());
    g
}

/// Continuous finite-horizon LQR: the Riccati ODE of docs/cli.md integrated
/// backwards from `P((T−1)dt) = terminal` (zero when `None`), Q linear between
/// the `T = q_seq.len()` samples spaced `dt` apart.
///
/// Returns P and `K = R⁻¹BᵀP` at the T sample times 0, dt, …, (T−1)dt.
///
/// # Errors
/// As [`finite_discrete`], and `dt` not finite and > 0.
pub fn finite_continuous(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    q_seq: &[Mat<f64>],
    dt: f64,
    terminal: Option<MatRef<'_, f64>>,
) -> Result<FiniteSolution, RiccatiError> {
    let mut chol_r = Chol::new(r.nrows());
    let (n, m) = validate_all(a, b, r, q_seq, terminal, &mut chol_r)?;
    validate::positive("dt", dt)?;
    let g = gain_matrix(b, &mut chol_r);
    let t_len = q_seq.len();
    let mut sol = FiniteSolution::zeros(n, m, t_len, t_len);
    let mut p = Mat::<f64>::zeros(n, n);
    if let Some(term) = terminal {
        p.copy_from(term);
        symmetrize(p.as_mut());
    }
    let mut ode = RiccatiOde::new(a, g);
    let bt = Dense::transpose_of(&Dense::from_ref(b));
    let mut pd = Dense::zeros(n, n);
    let mut kd = Dense::zeros(m, n);
    for i in (0..t_len).rev() {
        if i + 1 < t_len {
            let (Some(q_late), Some(q_early)) = (q_seq.get(i + 1), q_seq.get(i)) else {
                continue;
            };
            ode.interval(p.as_mut(), q_late.as_ref(), q_early.as_ref(), dt)?;
        }
        if let Some(mut dst) = sol.p_mut(i) {
            dst.copy_from(p.as_ref());
        }
        pd.copy_from_ref(p.as_ref());
        mm(&mut kd, &bt, &pd);
        chol_r.solve_dense(&mut kd);
        if let Some(dst) = sol.k_mut(i) {
            kd.write_to(dst);
        }
    }
    Ok(sol)
}
