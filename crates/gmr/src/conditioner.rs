//! The conditioner: everything about a mixture and a choice of input
//! dimensions that does not depend on the query, precomputed once, and the
//! single-query paths (eq. 1-3 and the moment-matched Gaussian).

use faer::{Mat, MatRef, Side};
use gmm_em::GaussianMixture;
use gmm_em::fastexp::exp_nonpos;

use crate::GmrError;
use crate::kernel::{self, Condition, Moments, Predict, Transposed};
use crate::moments::moment_match;

/// `ln 2π`.
const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// A Gaussian mixture prepared for regression from a fixed set of input
/// dimensions onto all the others (the outputs, in increasing order).
///
/// Per component `i` it holds, all computed once in [`Conditioner::new`]:
/// the input mean `μ_i^I` and output mean `μ_i^O`, the lower Cholesky factor
/// `L_i` of `Σ_i^I`, `W_i = L_i⁻¹ Σ_i^IO` (so that the regression gain of
/// eq. 2 is `A_i = Σ_i^OI (Σ_i^I)⁻¹ = W_iᵀ L_i⁻¹`), the conditional
/// covariance `Σ̂_i^O = Σ_i^O − W_iᵀ W_i` (eq. 2, second line, in a form that
/// stays positive semi-definite in floating point) and the log normaliser of
/// the input marginal, `ln π_i − ½ ln|Σ_i^I| − (I/2) ln 2π`.
#[derive(Debug, Clone)]
pub struct Conditioner {
    pub(crate) k: usize,
    pub(crate) ni: usize,
    pub(crate) no: usize,
    pub(crate) inputs: Vec<usize>,
    pub(crate) outputs: Vec<usize>,
    /// K x I input means.
    pub(crate) mu_in: Vec<f64>,
    /// K x O output means.
    pub(crate) mu_out: Vec<f64>,
    /// K x I x I lower Cholesky factors of Σ^I, row-major.
    pub(crate) chol: Vec<f64>,
    /// K x I reciprocals of the Cholesky diagonals.
    pub(crate) inv_diag: Vec<f64>,
    /// K x O x I: `W_iᵀ` row-major, so `μ̂_i = μ_i^O + W_iᵀ z` with `z = L_i⁻¹ (x − μ_i^I)`.
    pub(crate) wt: Vec<f64>,
    /// K x O x O conditional covariances Σ̂_i^O, row-major.
    pub(crate) shat: Vec<f64>,
    /// K log normalisers of the input marginals (−∞ for a zero weight).
    pub(crate) log_norm: Vec<f64>,
    /// The same parameters component-fastest, for the specialised kernel.
    pub(crate) tr: Transposed,
}

/// Scratch space for [`Conditioner::predict_into`]: reused across queries so
/// that a query allocates nothing. Built for one conditioner with
/// [`Workspace::new`]; a workspace that is too small for another conditioner
/// is grown on first use (the only allocation).
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    /// Log of the unnormalised responsibilities, then the responsibilities
    /// h_i (K).
    h: Vec<f64>,
    /// K x O conditional means μ̂_i(x).
    muhat: Vec<f64>,
    /// Length I: whitened input difference.
    z: Vec<f64>,
    /// The responsibilities and conditional means in the specialised
    /// kernel's groups of components.
    pub(crate) lanes: Vec<f64>,
}

impl Workspace {
    /// A workspace sized for `cond`.
    pub fn new(cond: &Conditioner) -> Self {
        let mut ws = Self::default();
        ws.fit(cond);
        ws
    }

    pub(crate) fn fit(&mut self, cond: &Conditioner) {
        if self.h.len() != cond.k {
            self.h.resize(cond.k, 0.0);
        }
        if self.muhat.len() != cond.k * cond.no {
            self.muhat.resize(cond.k * cond.no, 0.0);
        }
        let lanes = kernel::lanes_len(cond.k, cond.no);
        if self.lanes.len() != lanes {
            self.lanes.resize(lanes, 0.0);
        }
        if self.z.len() != cond.ni {
            self.z.resize(cond.ni, 0.0);
        }
    }
}

/// The moment-matched Gaussian of one query (docs/cli.md, `stiffness gmr`).
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Mean, length O.
    pub mean: Vec<f64>,
    /// Covariance, O x O row-major (exactly symmetric).
    pub cov: Vec<f64>,
}

/// The full conditional distribution of eq. (1): a K-component mixture over
/// the O output dimensions, built by [`Conditioner::conditional_mixture`]
/// (so its parts always fit together).
#[derive(Debug, Clone, PartialEq)]
pub struct ConditionalMixture {
    /// Number of output dimensions O.
    n_outputs: usize,
    /// Responsibilities h_i(x) of eq. (3), summing to 1.
    weights: Vec<f64>,
    /// K x O row-major conditional means μ̂_i(x) of eq. (2).
    means: Vec<f64>,
    /// K x O x O row-major conditional covariances Σ̂_i^O (independent of x).
    covariances: Vec<f64>,
}

impl ConditionalMixture {
    /// Number of components K.
    pub fn n_components(&self) -> usize {
        self.weights.len()
    }

    /// Number of output dimensions O.
    pub fn n_outputs(&self) -> usize {
        self.n_outputs
    }

    /// Responsibilities h_i(x) of eq. (3) (length K, summing to 1).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// All conditional means μ̂_i(x) of eq. (2), K x O row-major.
    pub fn means(&self) -> &[f64] {
        &self.means
    }

    /// All conditional covariances Σ̂_i^O, K x O x O row-major (each row-major).
    pub fn covariances(&self) -> &[f64] {
        &self.covariances
    }

    /// Conditional mean of component `i`, or `None` when `i >= K`.
    pub fn mean(&self, i: usize) -> Option<&[f64]> {
        self.means.get(i * self.n_outputs..(i + 1) * self.n_outputs)
    }

    /// Conditional covariance of component `i` (O x O row-major), or `None`
    /// when `i >= K`.
    pub fn covariance(&self, i: usize) -> Option<&[f64]> {
        let oo = self.n_outputs * self.n_outputs;
        self.covariances.get(i * oo..(i + 1) * oo)
    }

    /// The single Gaussian matching this mixture's first two moments, in the
    /// centred form `Σ h_i Σ̂_i + Σ h_i (μ̂_i − μ)(μ̂_i − μ)ᵀ`.
    pub fn moments(&self) -> Prediction {
        let no = self.n_outputs;
        let k = self.weights.len();
        let mut mean = vec![0.0; no];
        let mut cov = vec![0.0; no * no];
        if no <= kernel::MAX_OUT {
            // As the specialised kernel of `Conditioner::predict` does.
            let mut lanes = vec![0.0; kernel::lanes_len(k, no)];
            kernel::to_lanes(&self.weights, &self.means, k, no, &mut lanes);
            kernel::run(Moments {
                no,
                lanes: &lanes,
                shat: &kernel::shat_groups(&self.covariances, k, no),
                mean: &mut mean,
                cov: &mut cov,
            });
        } else {
            moment_match(
                no,
                &self.weights,
                &self.means,
                &self.covariances,
                &mut mean,
                &mut cov,
            );
        }
        Prediction { mean, cov }
    }
}

impl Conditioner {
    /// Prepares `gmm` for regression from the dimensions `inputs` (in that
    /// order: query values are read in this order) onto all other
    /// dimensions in increasing order.
    ///
    /// Errors: `inputs` empty, an index repeated or `>= D`, every dimension
    /// an input, or the input block `Σ_i^I` of some component not positive
    /// definite (it always is for a valid mixture; the check guards against
    /// rounding in badly scaled models).
    pub fn new(gmm: &GaussianMixture, inputs: &[usize]) -> Result<Self, GmrError> {
        let d = gmm.dim();
        let k = gmm.n_components();
        if inputs.is_empty() {
            return Err(GmrError::NoInputs);
        }
        let mut seen = vec![false; d];
        for &i in inputs {
            match seen.get_mut(i) {
                None => return Err(GmrError::InputOutOfRange { index: i, dim: d }),
                Some(true) => return Err(GmrError::RepeatedInput { index: i }),
                Some(s) => *s = true,
            }
        }
        let outputs: Vec<usize> = (0..d).filter(|&j| !seen[j]).collect();
        if outputs.is_empty() {
            return Err(GmrError::NoOutputs { dim: d });
        }
        let (ni, no) = (inputs.len(), outputs.len());
        let mut c = Self {
            k,
            ni,
            no,
            inputs: inputs.to_vec(),
            outputs,
            mu_in: Vec::with_capacity(k * ni),
            mu_out: Vec::with_capacity(k * no),
            chol: Vec::with_capacity(k * ni * ni),
            inv_diag: Vec::with_capacity(k * ni),
            wt: Vec::with_capacity(k * no * ni),
            shat: Vec::with_capacity(k * no * no),
            log_norm: Vec::with_capacity(k),
            tr: Transposed::default(),
        };
        for comp in 0..k {
            c.push_component(gmm, comp)?;
        }
        c.tr = Transposed::new(&c);
        Ok(c)
    }

    fn push_component(&mut self, gmm: &GaussianMixture, comp: usize) -> Result<(), GmrError> {
        let (ni, no) = (self.ni, self.no);
        let mu = gmm.mean(comp);
        let cov: MatRef<'_, f64> = gmm.covariance(comp);
        self.mu_in.extend(self.inputs.iter().map(|&a| mu[a]));
        self.mu_out.extend(self.outputs.iter().map(|&b| mu[b]));
        let s_in = Mat::<f64>::from_fn(ni, ni, |a, b| cov[(self.inputs[a], self.inputs[b])]);
        let s_io = Mat::<f64>::from_fn(ni, no, |a, b| cov[(self.inputs[a], self.outputs[b])]);
        let llt = s_in
            .llt(Side::Lower)
            .map_err(|_| GmrError::InputBlockNotPositiveDefinite { component: comp })?;
        let l = llt.L();
        let mut log_det_half = 0.0;
        for a in 0..ni {
            let la = l[(a, a)];
            if !(la.is_finite() && la > 0.0) {
                return Err(GmrError::InputBlockNotPositiveDefinite { component: comp });
            }
            log_det_half += la.ln();
            for b in 0..ni {
                self.chol.push(if b <= a { l[(a, b)] } else { 0.0 });
            }
            self.inv_diag.push(1.0 / la);
        }
        // W = L⁻¹ Σ^IO (I x O).
        let mut w = s_io;
        l.solve_lower_triangular_in_place(w.as_mut());
        for b in 0..no {
            for a in 0..ni {
                self.wt.push(w[(a, b)]);
            }
        }
        // Σ̂^O = Σ^O − Wᵀ W, symmetrised exactly.
        for b in 0..no {
            for e in 0..no {
                let (r, s) = if e >= b { (b, e) } else { (e, b) };
                let mut v = cov[(self.outputs[r], self.outputs[s])];
                for a in 0..ni {
                    v -= w[(a, r)] * w[(a, s)];
                }
                self.shat.push(v);
            }
        }
        let weight = gmm.weights()[comp];
        let ln_w = if weight > 0.0 {
            weight.ln()
        } else {
            f64::NEG_INFINITY
        };
        self.log_norm
            .push(ln_w - log_det_half - 0.5 * ni as f64 * LN_2PI);
        Ok(())
    }

    /// Number of components K.
    pub fn n_components(&self) -> usize {
        self.k
    }

    /// Number of input dimensions I.
    pub fn n_inputs(&self) -> usize {
        self.ni
    }

    /// Number of output dimensions O.
    pub fn n_outputs(&self) -> usize {
        self.no
    }

    /// The input dimensions, in the order query values are read.
    pub fn inputs(&self) -> &[usize] {
        &self.inputs
    }

    /// The output dimensions, increasing.
    pub fn outputs(&self) -> &[usize] {
        &self.outputs
    }

    /// Conditional covariance Σ̂_i^O of component `i` (O x O row-major), or
    /// `None` when `i >= K`.
    pub fn conditional_covariance(&self, i: usize) -> Option<&[f64]> {
        let oo = self.no * self.no;
        self.shat.get(i * oo..(i + 1) * oo)
    }

    /// Fills `ws.h` with the responsibilities h_i(x) (eq. 3, by log-sum-exp)
    /// and `ws.muhat` with the conditional means μ̂_i(x) (eq. 2).
    /// Lengths are the caller's responsibility (checked by the public entry points).
    fn condition(&self, x: &[f64], query: usize, ws: &mut Workspace) -> Result<(), GmrError> {
        check_finite(x, query)?;
        ws.fit(self);
        let (ni, no) = (self.ni, self.no);
        let fast = kernel::specialised(self).then(|| {
            kernel::run(Condition {
                c: self,
                x,
                lanes: &mut ws.lanes,
            })
        });
        match fast.flatten() {
            Some(true) => {
                kernel::from_lanes(&ws.lanes, self.k, no, &mut ws.h, &mut ws.muhat);
                return Ok(());
            }
            Some(false) => return Err(GmrError::NotRepresentable { query }),
            None => {}
        }
        let mut max = f64::NEG_INFINITY;
        let z = &mut ws.z[..ni];
        for i in 0..self.k {
            let mu = &self.mu_in[i * ni..(i + 1) * ni];
            let l = &self.chol[i * ni * ni..(i + 1) * ni * ni];
            let inv = &self.inv_diag[i * ni..(i + 1) * ni];
            let mut q = 0.0;
            for a in 0..ni {
                let row = &l[a * ni..a * ni + a];
                let mut s = x[a] - mu[a];
                for (lab, zb) in row.iter().zip(z.iter()) {
                    s -= lab * zb;
                }
                let za = s * inv[a];
                z[a] = za;
                q += za * za;
            }
            let lw = self.log_norm[i] - 0.5 * q;
            // NaN only when the distance overflowed: as far as it gets.
            let lw = if lw.is_nan() { f64::NEG_INFINITY } else { lw };
            ws.h[i] = lw;
            if lw > max {
                max = lw;
            }
            let wt = &self.wt[i * no * ni..(i + 1) * no * ni];
            let mo = &self.mu_out[i * no..(i + 1) * no];
            let mh = &mut ws.muhat[i * no..(i + 1) * no];
            for b in 0..no {
                let row = &wt[b * ni..(b + 1) * ni];
                let mut v = mo[b];
                for (w, zb) in row.iter().zip(z.iter()) {
                    v += w * zb;
                }
                mh[b] = v;
            }
        }
        if !max.is_finite() {
            return Err(GmrError::NotRepresentable { query });
        }
        let h = &mut ws.h;
        let mut sum = 0.0;
        for h in h.iter_mut() {
            let e = exp_nonpos(*h - max);
            *h = e;
            sum += e;
        }
        let inv_sum = 1.0 / sum;
        for h in h.iter_mut() {
            *h *= inv_sum;
        }
        Ok(())
    }

    /// One query without allocation: writes the moment-matched mean (length
    /// O) and covariance (O x O row-major) of the conditional distribution at
    /// `x` (length I, values in the order of [`Conditioner::inputs`]).
    ///
    /// Errors: wrong slice lengths, a non-finite query value, or a query so
    /// far from every component that the answer overflows `f64`
    /// ([`GmrError::NotRepresentable`]). Far queries that are representable
    /// (thousands of standard deviations away) give the nearest component's
    /// conditional, never NaN.
    pub fn predict_into(
        &self,
        x: &[f64],
        ws: &mut Workspace,
        mean: &mut [f64],
        cov: &mut [f64],
    ) -> Result<(), GmrError> {
        self.check_lengths(x, mean, cov)?;
        self.predict_unchecked(x, 0, ws, mean, cov)
    }

    pub(crate) fn check_lengths(
        &self,
        x: &[f64],
        mean: &[f64],
        cov: &[f64],
    ) -> Result<(), GmrError> {
        check_len("query", self.ni, x.len())?;
        check_len("mean", self.no, mean.len())?;
        check_len("cov", self.no * self.no, cov.len())
    }

    /// [`Conditioner::predict_into`] once the lengths are known to be right.
    pub(crate) fn predict_unchecked(
        &self,
        x: &[f64],
        query: usize,
        ws: &mut Workspace,
        mean: &mut [f64],
        cov: &mut [f64],
    ) -> Result<(), GmrError> {
        check_finite(x, query)?;
        ws.fit(self);
        let fast = kernel::specialised(self).then(|| {
            kernel::run(Predict {
                c: self,
                x,
                lanes: &mut ws.lanes,
                mean: &mut *mean,
                cov: &mut *cov,
            })
        });
        match fast.flatten() {
            Some(true) => return Ok(()),
            Some(false) => return Err(GmrError::NotRepresentable { query }),
            None => {
                self.condition(x, query, ws)?;
                self.moments_of(ws, mean, cov);
            }
        }
        if all_finite(mean) & all_finite(cov) {
            Ok(())
        } else {
            Err(GmrError::NotRepresentable { query })
        }
    }

    /// The moments of the conditional mixture in `ws` (K responsibilities,
    /// K x O means), in the same arithmetic as
    /// [`ConditionalMixture::moments`].
    fn moments_of(&self, ws: &mut Workspace, mean: &mut [f64], cov: &mut [f64]) {
        let (k, no) = (self.k, self.no);
        if no <= kernel::MAX_OUT {
            kernel::to_lanes(&ws.h, &ws.muhat, k, no, &mut ws.lanes);
            kernel::run(Moments {
                no,
                lanes: &ws.lanes,
                shat: &self.tr.shat,
                mean,
                cov,
            });
        } else {
            moment_match(no, &ws.h, &ws.muhat, &self.shat, mean, cov);
        }
    }

    /// One query, allocating its result (see [`Conditioner::predict_into`]).
    pub fn predict(&self, x: &[f64]) -> Result<Prediction, GmrError> {
        let mut ws = Workspace::new(self);
        let mut p = Prediction {
            mean: vec![0.0; self.no],
            cov: vec![0.0; self.no * self.no],
        };
        self.predict_into(x, &mut ws, &mut p.mean, &mut p.cov)?;
        Ok(p)
    }

    /// The full conditional mixture of eq. (1)-(3) at `x` (length I).
    ///
    /// Errors as for [`Conditioner::predict_into`].
    pub fn conditional_mixture(&self, x: &[f64]) -> Result<ConditionalMixture, GmrError> {
        check_len("query", self.ni, x.len())?;
        let mut ws = Workspace::new(self);
        self.condition(x, 0, &mut ws)?;
        let out = ConditionalMixture {
            n_outputs: self.no,
            weights: ws.h,
            means: ws.muhat,
            covariances: self.shat.clone(),
        };
        if out.weights.iter().chain(&out.means).all(|v| v.is_finite()) {
            Ok(out)
        } else {
            Err(GmrError::NotRepresentable { query: 0 })
        }
    }
}

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), GmrError> {
    if expected == got {
        Ok(())
    } else {
        Err(GmrError::LengthMismatch {
            what,
            expected,
            got,
        })
    }
}

/// Whether every value is finite (no early exit, so that it vectorises).
#[inline]
pub(crate) fn all_finite(v: &[f64]) -> bool {
    v.iter().fold(true, |ok, x| ok & x.is_finite())
}

/// `Ok` when every value of query `query` is finite.
pub(crate) fn check_finite(x: &[f64], query: usize) -> Result<(), GmrError> {
    match x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((input, &value)) => Err(GmrError::NonFiniteQuery {
            query,
            input,
            value,
        }),
        None => Ok(()),
    }
}
