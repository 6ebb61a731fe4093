//! Expectation-maximisation (docs/method.md, the GMM of section 2.1) with
//! scikit-learn's iteration semantics (docs/cli.md, `gmm fit`).

use std::sync::atomic::{AtomicBool, Ordering};

use faer::{Mat, MatRef};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::init::{kmeans_init, time_init};
use crate::kernel::{Blocked, Prepared, Stats, e_step_stats, packed_len, total_log_likelihood};
use crate::{GaussianMixture, GmmError};

/// How EM is started.
#[derive(Debug, Clone)]
pub enum Init {
    /// k-means++ seeding, Lloyd's k-means, then the hard labels' mixture.
    KMeans,
    /// Rows sorted by `column`, K equal-count bins (the first `N mod K` one row
    /// longer), each bin's share, mean and biased covariance plus `reg`.
    Time {
        /// Zero-based column to sort by.
        column: usize,
    },
    /// Start from these parameters, untouched (K and D must match).
    Given(GaussianMixture),
}

/// Settings of [`fit`].
#[derive(Debug, Clone)]
pub struct EmConfig {
    /// Number of components K (1 <= K <= N).
    pub components: usize,
    /// Most EM iterations (>= 1).
    pub max_iter: usize,
    /// Stop when the average log-likelihood of two successive E-steps differs
    /// by less than this (>= 0; 0 runs exactly `max_iter` iterations).
    pub tol: f64,
    /// Added to every covariance diagonal in each M-step (>= 0).
    pub reg: f64,
    /// How to start.
    pub init: Init,
    /// Number of seeded starts (>= 1); the best final likelihood is kept.
    /// Only [`Init::KMeans`] uses more than one: the others are deterministic.
    pub n_init: usize,
    /// Random seed of the k-means++ seeding.
    pub seed: u64,
}

impl Default for EmConfig {
    /// K = 1, 100 iterations, tol 1e-3, reg 1e-6, k-means start, one start,
    /// seed 0 (the CLI's defaults).
    fn default() -> Self {
        Self {
            components: 1,
            max_iter: 100,
            tol: 1e-3,
            reg: 1e-6,
            init: Init::KMeans,
            n_init: 1,
            seed: 0,
        }
    }
}

/// What [`fit`] returns.
#[derive(Debug, Clone)]
pub struct FitResult {
    /// The model after the last M-step.
    pub model: GaussianMixture,
    /// EM iterations run (E-step + M-step each).
    pub iterations: usize,
    /// Whether the tolerance test was met before `max_iter`.
    pub converged: bool,
    /// Average log-likelihood of `model` on the data, computed afresh.
    pub avg_log_likelihood: f64,
    /// Average log-likelihood measured in each iteration's E-step (that is,
    /// of the parameters at the start of the iteration); one per iteration.
    pub history: Vec<f64>,
}

fn check_config(n: usize, d: usize, cfg: &EmConfig) -> Result<(), GmmError> {
    let bad = |m: String| Err(GmmError::InvalidConfig(m));
    if n == 0 {
        return Err(GmmError::InvalidData("the data has no rows".into()));
    }
    if cfg.components == 0 {
        return Err(GmmError::NoComponents);
    }
    if cfg.components > n {
        return bad(format!(
            "{} components for {n} rows: K must not exceed the number of rows",
            cfg.components
        ));
    }
    if cfg.max_iter == 0 {
        return bad("max_iter must be at least 1".into());
    }
    if !(cfg.tol >= 0.0 && cfg.tol.is_finite()) {
        return bad(format!("tol must be finite and >= 0 (got {})", cfg.tol));
    }
    if !(cfg.reg >= 0.0 && cfg.reg.is_finite()) {
        return bad(format!("reg must be finite and >= 0 (got {})", cfg.reg));
    }
    if cfg.n_init == 0 {
        return bad("n_init must be at least 1".into());
    }
    match &cfg.init {
        Init::KMeans => {}
        Init::Time { column } if *column >= d => {
            return bad(format!(
                "time init column {column} out of range for {d} columns"
            ));
        }
        Init::Time { .. } => {}
        Init::Given(m) => {
            if m.dim() != d {
                return Err(GmmError::DimensionMismatch {
                    what: "dimension of the initial model vs data columns".into(),
                    expected: d,
                    got: m.dim(),
                });
            }
            if m.n_components() != cfg.components {
                return Err(GmmError::DimensionMismatch {
                    what: "components of the initial model".into(),
                    expected: cfg.components,
                    got: m.n_components(),
                });
            }
        }
    }
    Ok(())
}

/// M-step from the statistics gathered around `shift` (K x D): the
/// scikit-learn formulas n_k = Σr + 10ε, π = n_k / Σ n_k, μ = Σ r x / n_k,
/// Σ = Σ r (x-μ)(x-μ)ᵀ / n_k + reg·I, rewritten around the shift point so
/// that no large mean cancels. A component with no responsibility keeps its
/// mean, gets covariance reg·I and weight ≈ 10ε / N.
pub(crate) fn m_step(
    st: &Stats,
    shift: &[f64],
    reg: f64,
    iteration: usize,
) -> Result<GaussianMixture, GmmError> {
    let d = st.d;
    let k = st.r.len();
    let np = packed_len(d);
    let nk: Vec<f64> = st.r.iter().map(|r| r + 10.0 * f64::EPSILON).collect();
    let total: f64 = nk.iter().sum();
    let mut means = Vec::with_capacity(k);
    let mut covs = Vec::with_capacity(k);
    for c in 0..k {
        let s1 = &st.s1[c * d..(c + 1) * d];
        let s2 = &st.s2[c * np..(c + 1) * np];
        let n = nk[c];
        means.push((0..d).map(|i| shift[c * d + i] + s1[i] / n).collect());
        let f = (2.0 - st.r[c] / n) / (n * n);
        let mut cov = Mat::<f64>::zeros(d, d);
        let mut p = 0;
        for i in 0..d {
            for j in 0..=i {
                let v = s2[p] / n - s1[i] * s1[j] * f;
                cov[(i, j)] = v;
                cov[(j, i)] = v;
                p += 1;
            }
            cov[(i, i)] += reg;
        }
        covs.push(cov);
    }
    let weights = nk.iter().map(|v| v / total).collect();
    GaussianMixture::new(weights, means, covs).map_err(|e| match e {
        GmmError::NotPositiveDefinite { component } => GmmError::SingularCovariance {
            component,
            stage: format!("iteration {iteration}"),
        },
        other => other,
    })
}

/// EM from `start` until `max_iter` or the tolerance test.
pub(crate) fn run_em(
    data: &Blocked,
    start: GaussianMixture,
    cfg: &EmConfig,
    seq: bool,
    cancel: Option<&AtomicBool>,
) -> Result<FitResult, GmmError> {
    let n = data.n as f64;
    let mut model = start;
    let mut history = Vec::with_capacity(cfg.max_iter.min(10_000));
    let mut converged = false;
    let mut iterations = 0;
    for it in 1..=cfg.max_iter {
        check_cancel(cancel, it)?;
        let p = Prepared::new(&model);
        let st = e_step_stats(&p, data, &p.means, seq);
        let ll = st.log_lik / n;
        model = m_step(&st, &p.means, cfg.reg, it)?;
        iterations = it;
        let prev = history.last().copied();
        history.push(ll);
        if let Some(prev) = prev
            && (ll - prev).abs() < cfg.tol
        {
            converged = true;
            break;
        }
    }
    let avg_log_likelihood = total_log_likelihood(&Prepared::new(&model), data, seq) / n;
    Ok(FitResult {
        model,
        iterations,
        converged,
        avg_log_likelihood,
        history,
    })
}

/// EM one iteration at a time, for callers that drive the loop themselves
/// (benchmarks, progress reports). [`fit`] is this loop plus the stopping rule.
#[derive(Debug, Clone)]
pub struct Stepper {
    data: Blocked,
    model: GaussianMixture,
    seq: bool,
}

impl Stepper {
    /// Copies `data` (N x D, finite, N >= 1) and starts from `start`. With
    /// `single_thread` every step runs on the calling thread, otherwise on
    /// the current rayon pool.
    pub fn new(
        data: MatRef<'_, f64>,
        start: GaussianMixture,
        single_thread: bool,
    ) -> Result<Self, GmmError> {
        if data.nrows() == 0 {
            return Err(GmmError::InvalidData("the data has no rows".into()));
        }
        if data.ncols() != start.dim() {
            return Err(GmmError::DimensionMismatch {
                what: "dimension of the initial model vs data columns".into(),
                expected: data.ncols(),
                got: start.dim(),
            });
        }
        Ok(Self {
            data: Blocked::new(data)?,
            model: start,
            seq: single_thread,
        })
    }

    /// One EM iteration (E-step with the current parameters, M-step adding
    /// `reg` to every covariance diagonal); returns the E-step's average
    /// log-likelihood, that of the parameters before the step.
    pub fn step(&mut self, reg: f64) -> Result<f64, GmmError> {
        if !(reg >= 0.0 && reg.is_finite()) {
            return Err(GmmError::InvalidConfig(format!(
                "reg must be finite and >= 0 (got {reg})"
            )));
        }
        let p = Prepared::new(&self.model);
        let st = e_step_stats(&p, &self.data, &p.means, self.seq);
        self.model = m_step(&st, &p.means, reg, 0)?;
        Ok(st.log_lik / self.data.n as f64)
    }

    /// The current parameters.
    pub fn model(&self) -> &GaussianMixture {
        &self.model
    }

    /// Average log-likelihood of the current parameters.
    pub fn avg_log_likelihood(&self) -> f64 {
        total_log_likelihood(&Prepared::new(&self.model), &self.data, self.seq) / self.data.n as f64
    }
}

/// [`GmmError::Cancelled`] once `cancel` has been set.
fn check_cancel(cancel: Option<&AtomicBool>, iteration: usize) -> Result<(), GmmError> {
    match cancel {
        Some(flag) if flag.load(Ordering::Relaxed) => Err(GmmError::Cancelled { iteration }),
        _ => Ok(()),
    }
}

fn fit_blocked(
    data: &Blocked,
    cfg: &EmConfig,
    cancel: Option<&AtomicBool>,
) -> Result<FitResult, GmmError> {
    let seq = rayon::current_num_threads() == 1;
    match &cfg.init {
        Init::Given(m) => run_em(data, m.clone(), cfg, seq, cancel),
        Init::Time { column } => {
            let start = time_init(data, cfg.components, *column, cfg.reg)?;
            run_em(data, start, cfg, seq, cancel)
        }
        Init::KMeans => {
            let mut master = StdRng::seed_from_u64(cfg.seed);
            let mut best: Option<FitResult> = None;
            for _ in 0..cfg.n_init {
                check_cancel(cancel, 0)?;
                let mut rng = StdRng::seed_from_u64(master.random());
                let start = kmeans_init(data, cfg.components, cfg.reg, &mut rng, seq)?;
                let res = run_em(data, start, cfg, seq, cancel)?;
                let better = best
                    .as_ref()
                    .is_none_or(|b| res.avg_log_likelihood > b.avg_log_likelihood);
                if better {
                    best = Some(res);
                }
            }
            best.ok_or_else(|| GmmError::InvalidConfig("n_init must be at least 1".into()))
        }
    }
}

/// Fits a K-component full-covariance mixture to the rows of `data` (N x D).
///
/// One iteration is an E-step with the current parameters followed by an
/// M-step that adds `reg` to every covariance diagonal. EM stops after
/// `max_iter` iterations, or when the average log-likelihood of an E-step
/// differs from the previous iteration's by less than `tol` (so `tol = 0`
/// runs exactly `max_iter`); [`FitResult::converged`] says which. The
/// returned likelihood is that of the final model, computed afresh.
///
/// Degenerate data: identical rows, a constant column or more components than
/// distinct rows give covariances of `reg · I` in the empty directions; a
/// component that loses all responsibility keeps its mean, gets `reg · I` and
/// weight ≈ 10ε/N (it is never re-seeded). With `reg = 0` such a covariance
/// is singular and the result is [`GmmError::SingularCovariance`].
///
/// Every configuration value and every data value is checked before any
/// work. EM runs on rayon's current thread pool (one thread: on the calling
/// thread only). With the same seed the result is bit-identical
/// (the reductions run in a fixed chunk order; in fact it does not depend
/// on the thread count at all).
pub fn fit(data: MatRef<'_, f64>, cfg: &EmConfig) -> Result<FitResult, GmmError> {
    check_config(data.nrows(), data.ncols(), cfg)?;
    let blocked = Blocked::new(data)?;
    fit_blocked(&blocked, cfg, None)
}

/// [`fit`] that another thread can stop: `cancel` is read before every EM
/// iteration and every start, and once it is `true` the fit returns
/// [`GmmError::Cancelled`] (for bindings that honour Ctrl-C during a long fit).
/// With `cancel` never set the result is exactly that of [`fit`].
pub fn fit_cancellable(
    data: MatRef<'_, f64>,
    cfg: &EmConfig,
    cancel: &AtomicBool,
) -> Result<FitResult, GmmError> {
    check_config(data.nrows(), data.ncols(), cfg)?;
    let blocked = Blocked::new(data)?;
    fit_blocked(&blocked, cfg, Some(cancel))
}
