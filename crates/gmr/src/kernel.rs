//! The per-query kernel specialised at compile time for small input and
//! output counts (I <= 3, O <= 6), vectorised over the components: the
//! parameters are stored component-fastest ([`Transposed`], K padded with
//! zero-weight components to a multiple of [`PAD`]) and every step handles
//! one vector of components ([`gmm_em::simd`]: four with AVX2 + FMA, one
//! on other CPUs).
//!
//! 1. [`condition_simd`]: the whitened input z, the log weight, the
//!    conditional mean of every component, then the responsibilities with
//!    the vectorised `exp`;
//! 2. [`moments_simd`]: the moment-matched mean and covariance in the
//!    centred form, the sums over the components taken lane by lane, then
//!    across the lanes in a fixed order.
//!
//! Components with h = 0 take no part in the moments: their conditional
//! means are masked out (they may have overflowed).
//!
//! [`ConditionalMixture::moments`](crate::ConditionalMixture::moments) and
//! [`Conditioner::conditional_mixture`] go through the same two phases for
//! these sizes, so that all the ways of asking give the same bits.

use gmm_em::fastexp::exp_nonpos_short_simd;
use gmm_em::simd::{Simd, SimdOp, dispatch};

use crate::GmrError;
use crate::conditioner::{Conditioner, all_finite, check_finite};

/// Components per group: the parameters and the per-component results are
/// stored group by group, each entry as PAD consecutive lanes.
pub(crate) const PAD: usize = 4;

/// Smallest positive `f64`: `h >= TINY` is `h > 0`.
const TINY: f64 = f64::from_bits(1);

/// Largest I and O with a specialised kernel.
pub(crate) const MAX_IN: usize = 3;
/// See [`MAX_IN`].
pub(crate) const MAX_OUT: usize = 6;

/// Number of groups of [`PAD`] components for K components.
pub(crate) fn groups(k: usize) -> usize {
    k.div_ceil(PAD)
}

/// Entries per group of the parameters: μ^I (I), −L below the diagonal
/// (I x I), 1/L_aa (I), Wᵀ (O x I), μ^O (O), the log normaliser (1).
const fn param_entries(ni: usize, no: usize) -> usize {
    ni + ni * ni + ni + no * ni + no + 1
}

/// `per` values of each of K components (component-major in `src`), in
/// groups: value `e` of component `g * PAD + l` at `(g * per + e) * PAD + l`;
/// the padding is `pad`.
fn group_major(src: &[f64], k: usize, per: usize, pad: f64) -> Vec<f64> {
    let mut out = vec![pad; groups(k) * per * PAD];
    for comp in 0..k {
        let (g, l) = (comp / PAD, comp % PAD);
        for e in 0..per {
            out[(g * per + e) * PAD + l] = src[comp * per + e];
        }
    }
    out
}

/// Length of the per-query results in lanes: per group, h then μ̂ (1 + O
/// entries of PAD lanes).
pub(crate) fn lanes_len(k: usize, no: usize) -> usize {
    groups(k) * (1 + no) * PAD
}

/// Packs responsibilities `h` (K) and conditional means `mu` (K x O) into
/// `lanes` (see [`lanes_len`]), the padding 0.
pub(crate) fn to_lanes(h: &[f64], mu: &[f64], k: usize, no: usize, lanes: &mut [f64]) {
    lanes.fill(0.0);
    for comp in 0..k {
        let (g, l) = (comp / PAD, comp % PAD);
        let base = g * (1 + no) * PAD + l;
        lanes[base] = h[comp];
        for b in 0..no {
            lanes[base + (1 + b) * PAD] = mu[comp * no + b];
        }
    }
}

/// The inverse of [`to_lanes`].
pub(crate) fn from_lanes(lanes: &[f64], k: usize, no: usize, h: &mut [f64], mu: &mut [f64]) {
    for comp in 0..k {
        let (g, l) = (comp / PAD, comp % PAD);
        let base = g * (1 + no) * PAD + l;
        h[comp] = lanes[base];
        for b in 0..no {
            mu[comp * no + b] = lanes[base + (1 + b) * PAD];
        }
    }
}

/// K conditional covariances (K x O x O) in groups, for [`moments_simd`].
pub(crate) fn shat_groups(shat: &[f64], k: usize, no: usize) -> Vec<f64> {
    group_major(shat, k, no * no, 0.0)
}

/// The conditioner's per-component parameters in groups of [`PAD`]
/// components (padding: log weight −∞, all else 0).
#[derive(Debug, Clone, Default)]
pub(crate) struct Transposed {
    /// See [`param_entries`].
    params: Vec<f64>,
    /// O x O conditional covariances.
    pub(crate) shat: Vec<f64>,
}

impl Transposed {
    /// From the component-major arrays of `c`.
    pub(crate) fn new(c: &Conditioner) -> Self {
        let (k, ni, no) = (c.k, c.ni, c.no);
        let per = param_entries(ni, no);
        let mut rows = Vec::with_capacity(k * per);
        for comp in 0..k {
            rows.extend_from_slice(&c.mu_in[comp * ni..(comp + 1) * ni]);
            rows.extend(
                c.chol[comp * ni * ni..(comp + 1) * ni * ni]
                    .iter()
                    .map(|v| -v),
            );
            rows.extend_from_slice(&c.inv_diag[comp * ni..(comp + 1) * ni]);
            rows.extend_from_slice(&c.wt[comp * no * ni..(comp + 1) * no * ni]);
            rows.extend_from_slice(&c.mu_out[comp * no..(comp + 1) * no]);
            rows.push(c.log_norm[comp]);
        }
        let mut params = group_major(&rows, k, per, 0.0);
        for g in 0..groups(k) {
            for l in 0..PAD {
                if g * PAD + l >= k {
                    params[(g * per + per - 1) * PAD + l] = f64::NEG_INFINITY;
                }
            }
        }
        Self {
            params,
            shat: shat_groups(&c.shat, k, no),
        }
    }
}

/// Phase 1 for I = `NI`, O = `NO`: `lanes` (see [`lanes_len`]) gets the
/// responsibilities h_i(x) and the conditional means μ̂_i(x). Returns
/// `false` when every component's log density is −∞ (the query overflowed
/// the distance). `x` has NI values.
#[inline(always)]
fn condition_simd<S: Simd, const NI: usize, const NO: usize>(
    s: S,
    c: &Conditioner,
    x: &[f64],
    lanes: &mut [f64],
) -> bool {
    let per = param_entries(NI, NO);
    let (o_chol, o_inv) = (NI, NI + NI * NI);
    let (o_wt, o_mo, o_ln) = (2 * NI + NI * NI, 2 * NI + NI * NI + NO * NI, per - 1);
    // Vectors per entry: 1 with four lanes, 4 with one.
    let w = PAD / S::LANES;
    let xa: [S::V; NI] = s.splat_array(x);
    let (half, neg_inf) = (s.splat(-0.5), s.splat(f64::NEG_INFINITY));
    let mut max = neg_inf;
    let params = c.tr.params.chunks_exact(per * PAD);
    for (p, out) in params.zip(lanes.chunks_exact_mut((1 + NO) * PAD)) {
        let p = &s.vecs(p)[..per * w];
        let out = &mut s.vecs_mut(out)[..(1 + NO) * w];
        for u in 0..w {
            // Entry `e` of this vector of components.
            macro_rules! at {
                ($e:expr) => {
                    p[($e) * w + u]
                };
            }
            let mut z = [s.splat(0.0); NI];
            let mut q = s.splat(0.0);
            for a in 0..NI {
                let mut sa = s.sub(xa[a], at!(a));
                for b in 0..a {
                    sa = s.fma(at!(o_chol + a * NI + b), z[b], sa);
                }
                z[a] = s.mul(sa, at!(o_inv + a));
                q = s.fma(z[a], z[a], q);
            }
            // NaN only when the distance overflowed: as far as it gets.
            let lw = s.max(s.fma(half, q, at!(o_ln)), neg_inf);
            out[u] = lw;
            max = s.max(lw, max);
            for b in 0..NO {
                let mut m = at!(o_mo + b);
                for a in 0..NI {
                    m = s.fma(at!(o_wt + b * NI + a), z[a], m);
                }
                out[(1 + b) * w + u] = m;
            }
        }
    }
    let max = s.max_lane(max);
    if !max.is_finite() {
        return false;
    }
    let mv = s.splat(max);
    let mut sum = s.splat(0.0);
    for out in lanes.chunks_exact_mut((1 + NO) * PAD) {
        for h in s.vecs_mut(&mut out[..PAD]) {
            *h = exp_nonpos_short_simd(s, s.sub(*h, mv));
            sum = s.add(sum, *h);
        }
    }
    let inv_sum = s.splat(1.0 / s.sum(sum));
    for out in lanes.chunks_exact_mut((1 + NO) * PAD) {
        for h in s.vecs_mut(&mut out[..PAD]) {
            *h = s.mul(*h, inv_sum);
        }
    }
    true
}

/// Phase 2 for O = `NO`: the moment-matched mean (NO) and covariance (NO x
/// NO row-major, exactly symmetric) of the mixture whose weights and
/// conditional means are in `lanes` (see [`lanes_len`]) and whose
/// conditional covariances are `shat` (see [`shat_groups`]).
#[inline(always)]
fn moments_simd<S: Simd, const NO: usize>(
    s: S,
    lanes: &[f64],
    shat: &[f64],
    mean: &mut [f64],
    cov: &mut [f64],
) {
    let w = PAD / S::LANES;
    let zero = s.splat(0.0);
    let mut acc = [zero; NO];
    for g in lanes.chunks_exact((1 + NO) * PAD) {
        let g = &s.vecs(g)[..(1 + NO) * w];
        for u in 0..w {
            let h = g[u];
            for b in 0..NO {
                let m = s.keep_from(h, TINY, g[(1 + b) * w + u]);
                acc[b] = s.fma(h, m, acc[b]);
            }
        }
    }
    let m: [f64; NO] = sums(s, &acc);
    let mv: [S::V; NO] = s.splat_array(&m);
    let mut sacc = [[zero; NO]; NO];
    for (g, sh) in lanes
        .chunks_exact((1 + NO) * PAD)
        .zip(shat.chunks_exact(NO * NO * PAD))
    {
        let g = &s.vecs(g)[..(1 + NO) * w];
        let sh = &s.vecs(sh)[..NO * NO * w];
        for u in 0..w {
            let h = g[u];
            let mut d = [zero; NO];
            for b in 0..NO {
                d[b] = s.keep_from(h, TINY, s.sub(g[(1 + b) * w + u], mv[b]));
            }
            for b in 0..NO {
                let hdb = s.mul(h, d[b]);
                for e in b..NO {
                    let t = s.fma(h, sh[(b * NO + e) * w + u], sacc[b][e]);
                    sacc[b][e] = s.fma(hdb, d[e], t);
                }
            }
        }
    }
    mean.copy_from_slice(&m);
    // Row by row, four accumulators at a time (the lower triangle's stay 0).
    for (b, row) in sacc.iter().enumerate() {
        let sums: [f64; NO] = sums(s, row);
        for e in b..NO {
            cov[b * NO + e] = sums[e];
            cov[e * NO + b] = sums[e];
        }
    }
}

/// [`Simd::sum`] of every vector of `v`, four at a time.
#[inline(always)]
fn sums<S: Simd, const N: usize>(s: S, v: &[S::V; N]) -> [f64; N] {
    let mut out = [0.0; N];
    let (quads, rest) = v.as_chunks::<4>();
    let (oq, orest) = out.as_chunks_mut::<4>();
    for (o, q) in oq.iter_mut().zip(quads) {
        *o = s.sum4(*q);
    }
    for (o, &r) in orest.iter_mut().zip(rest) {
        *o = s.sum(r);
    }
    out
}

/// Runs `$body` with the consts `$i`, `$o` set to the conditioner's I and O
/// for I in 1..=3, O in 1..=6; `$other` for other sizes.
macro_rules! with_sizes {
    ($ni:expr, $no:expr, |$i:ident, $o:ident| $body:expr, $other:expr) => {{
        macro_rules! arm {
            ($a:literal, $b:literal) => {{
                const $i: usize = $a;
                const $o: usize = $b;
                $body
            }};
        }
        match ($ni, $no) {
            (1, 1) => arm!(1, 1),
            (1, 2) => arm!(1, 2),
            (1, 3) => arm!(1, 3),
            (1, 4) => arm!(1, 4),
            (1, 5) => arm!(1, 5),
            (1, 6) => arm!(1, 6),
            (2, 1) => arm!(2, 1),
            (2, 2) => arm!(2, 2),
            (2, 3) => arm!(2, 3),
            (2, 4) => arm!(2, 4),
            (2, 5) => arm!(2, 5),
            (2, 6) => arm!(2, 6),
            (3, 1) => arm!(3, 1),
            (3, 2) => arm!(3, 2),
            (3, 3) => arm!(3, 3),
            (3, 4) => arm!(3, 4),
            (3, 5) => arm!(3, 5),
            (3, 6) => arm!(3, 6),
            _ => $other,
        }
    }};
}

/// Whether the conditioner's sizes have a specialised kernel.
pub(crate) fn specialised(c: &Conditioner) -> bool {
    c.ni <= MAX_IN && c.no <= MAX_OUT
}

/// Phase 1 (see [`condition_simd`]); `None` for sizes without a kernel.
pub(crate) struct Condition<'a> {
    pub(crate) c: &'a Conditioner,
    pub(crate) x: &'a [f64],
    pub(crate) lanes: &'a mut [f64],
}

impl SimdOp for Condition<'_> {
    type Output = Option<bool>;
    #[inline(always)]
    fn run<S: Simd>(self, s: S) -> Option<bool> {
        let Condition { c, x, lanes } = self;
        with_sizes!(
            c.ni,
            c.no,
            |NI, NO| Some(condition_simd::<S, NI, NO>(s, c, x, lanes)),
            None
        )
    }
}

/// Phase 2 (see [`moments_simd`]) for O <= 6; `false` for other sizes.
pub(crate) struct Moments<'a> {
    pub(crate) no: usize,
    pub(crate) lanes: &'a [f64],
    pub(crate) shat: &'a [f64],
    pub(crate) mean: &'a mut [f64],
    pub(crate) cov: &'a mut [f64],
}

impl SimdOp for Moments<'_> {
    type Output = bool;
    #[inline(always)]
    fn run<S: Simd>(self, s: S) -> bool {
        let Moments {
            no,
            lanes,
            shat,
            mean,
            cov,
        } = self;
        macro_rules! arm {
            ($o:literal) => {{
                moments_simd::<S, $o>(s, lanes, shat, mean, cov);
                true
            }};
        }
        match no {
            1 => arm!(1),
            2 => arm!(2),
            3 => arm!(3),
            4 => arm!(4),
            5 => arm!(5),
            6 => arm!(6),
            _ => false,
        }
    }
}

/// Both phases for one query (the fast path of `predict_into`):
/// `Some(representable)` (every output finite), or `None` for sizes
/// without a kernel.
pub(crate) struct Predict<'a> {
    pub(crate) c: &'a Conditioner,
    pub(crate) x: &'a [f64],
    pub(crate) lanes: &'a mut [f64],
    pub(crate) mean: &'a mut [f64],
    pub(crate) cov: &'a mut [f64],
}

impl SimdOp for Predict<'_> {
    type Output = Option<bool>;
    #[inline(always)]
    fn run<S: Simd>(self, s: S) -> Option<bool> {
        let Predict {
            c,
            x,
            lanes,
            mean,
            cov,
        } = self;
        with_sizes!(
            c.ni,
            c.no,
            |NI, NO| {
                if !condition_simd::<S, NI, NO>(s, c, x, lanes) {
                    return Some(false);
                }
                moments_simd::<S, NO>(s, lanes, &c.tr.shat, mean, cov);
                Some(all_finite(mean) & all_finite(cov))
            },
            None
        )
    }
}

/// Consecutive queries of a batch with the specialised kernel: `queries`
/// (rows x I), into `means` (rows x O) and `covs` (rows x O x O); `first`
/// is the index of the first row in the whole batch, for the errors (the
/// first failing query's). `None` for sizes without a kernel.
pub(crate) struct Batch<'a> {
    pub(crate) c: &'a Conditioner,
    pub(crate) queries: &'a [f64],
    pub(crate) first: usize,
    pub(crate) lanes: &'a mut [f64],
    pub(crate) means: &'a mut [f64],
    pub(crate) covs: &'a mut [f64],
}

impl SimdOp for Batch<'_> {
    type Output = Option<Result<(), GmrError>>;
    #[inline(always)]
    fn run<S: Simd>(self, s: S) -> Self::Output {
        let Batch {
            c,
            queries,
            first,
            lanes,
            means,
            covs,
        } = self;
        with_sizes!(
            c.ni,
            c.no,
            |NI, NO| {
                let rows = queries
                    .chunks_exact(NI)
                    .zip(means.chunks_exact_mut(NO))
                    .zip(covs.chunks_exact_mut(NO * NO));
                for (r, ((x, mean), cov)) in rows.enumerate() {
                    let query = first + r;
                    if let Err(e) = check_finite(x, query) {
                        return Some(Err(e));
                    }
                    if !condition_simd::<S, NI, NO>(s, c, x, lanes) {
                        return Some(Err(GmrError::NotRepresentable { query }));
                    }
                    moments_simd::<S, NO>(s, lanes, &c.tr.shat, mean, cov);
                    if !(all_finite(mean) & all_finite(cov)) {
                        return Some(Err(GmrError::NotRepresentable { query }));
                    }
                }
                Some(Ok(()))
            },
            None
        )
    }
}

/// Runs a kernel with the best instruction set of the CPU.
pub(crate) fn run<Op: SimdOp>(op: Op) -> Op::Output {
    dispatch(op)
}

#[cfg(test)]
mod tests {
    use faer::Mat;
    use faer::linalg::solvers::DenseSolveCore;
    use gmm_em::GaussianMixture;
    use gmm_em::simd::Scalar;

    use super::*;
    use crate::Workspace;

    /// K components in D dimensions, one of zero weight, correlated.
    fn mixture(k: usize, d: usize) -> GaussianMixture {
        let mut w: Vec<f64> = (0..k).map(|c| 1.0 + (c % 3) as f64).collect();
        if k > 1 {
            w[k / 2] = 0.0;
        }
        let total: f64 = w.iter().sum();
        let covs = (0..k)
            .map(|c| {
                let a = Mat::<f64>::from_fn(d, d, |i, j| ((c * 5 + i * 3 + j) as f64).sin());
                let mut s = &a * a.transpose();
                for i in 0..d {
                    s[(i, i)] += 0.4;
                }
                Mat::from_fn(d, d, |i, j| if i >= j { s[(i, j)] } else { s[(j, i)] })
            })
            .collect();
        let means = (0..k)
            .map(|c| (0..d).map(|i| ((c + 2 * i) as f64).cos() * 2.0).collect())
            .collect();
        GaussianMixture::new(w.iter().map(|v| v / total).collect(), means, covs)
            .expect("valid mixture")
    }

    /// Textbook conditioning (explicit inverse), uncentred moments.
    fn naive(g: &GaussianMixture, inputs: &[usize], x: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let d = g.dim();
        let outputs: Vec<usize> = (0..d).filter(|j| !inputs.contains(j)).collect();
        let (ni, no) = (inputs.len(), outputs.len());
        let mut parts = Vec::new();
        for c in 0..g.n_components() {
            let s = g.covariance(c);
            let mu = g.mean(c);
            let si = Mat::<f64>::from_fn(ni, ni, |a, b| s[(inputs[a], inputs[b])]);
            let inv = si.as_ref().llt(faer::Side::Lower).expect("spd").inverse();
            let dx: Vec<f64> = (0..ni).map(|a| x[a] - mu[inputs[a]]).collect();
            let mut q = 0.0;
            for a in 0..ni {
                for b in 0..ni {
                    q += dx[a] * inv[(a, b)] * dx[b];
                }
            }
            let det = si.as_ref().determinant();
            let lw = g.weights()[c].ln()
                - 0.5 * q
                - 0.5 * det.ln()
                - 0.5 * ni as f64 * (2.0 * std::f64::consts::PI).ln();
            let gain = |o: usize, a: usize| -> f64 {
                (0..ni)
                    .map(|b| s[(outputs[o], inputs[b])] * inv[(b, a)])
                    .sum()
            };
            let m: Vec<f64> = (0..no)
                .map(|o| mu[outputs[o]] + (0..ni).map(|a| gain(o, a) * dx[a]).sum::<f64>())
                .collect();
            let cv: Vec<f64> = (0..no * no)
                .map(|p| {
                    let (o, e) = (p / no, p % no);
                    s[(outputs[o], outputs[e])]
                        - (0..ni)
                            .map(|a| gain(o, a) * s[(inputs[a], outputs[e])])
                            .sum::<f64>()
                })
                .collect();
            parts.push((lw, m, cv));
        }
        let mx = parts.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
        let tot: f64 = parts.iter().map(|p| (p.0 - mx).exp()).sum();
        let mut mean = vec![0.0; no];
        let mut second = vec![0.0; no * no];
        for (lw, m, cv) in &parts {
            let h = (lw - mx).exp() / tot;
            for o in 0..no {
                mean[o] += h * m[o];
                for e in 0..no {
                    second[o * no + e] += h * (cv[o * no + e] + m[o] * m[e]);
                }
            }
        }
        let cov = (0..no * no)
            .map(|p| second[p] - mean[p / no] * mean[p % no])
            .collect();
        (mean, cov)
    }

    fn close(what: &str, a: &[f64], b: &[f64]) {
        for (x, y) in a.iter().zip(b) {
            assert!(
                (x - y).abs() <= 1e-10 * y.abs().max(1.0),
                "{what}: {x} vs {y}"
            );
        }
    }

    /// The specialised kernel, with the best instruction set and the
    /// portable one, against the textbook formulas, for K not a multiple
    /// of the group size, a zero-weight component, and every I <= 3 with
    /// O <= 6; and the run-time sized path for I = 4.
    #[test]
    fn kernel_matches_textbook_conditioning() {
        for (k, inputs) in [
            (1, vec![0]),
            (5, vec![1]),
            (7, vec![0, 2]),
            (9, vec![3, 1, 0]),
            (6, vec![0, 1, 2, 3]),
            (3, vec![2]),
        ] {
            let d = if inputs.len() == 4 {
                6
            } else {
                7.min(inputs.len() + 6)
            };
            let g = mixture(k, d);
            let c = Conditioner::new(&g, &inputs).expect("conditioner");
            let (ni, no) = (c.ni, c.no);
            let mut ws = Workspace::new(&c);
            for q in 0..6 {
                let x: Vec<f64> = (0..ni)
                    .map(|a| (q as f64 * 0.9 + a as f64).sin() * 2.5)
                    .collect();
                let (mean, cov) = naive(&g, &inputs, &x);
                let p = c.predict(&x).expect("prediction");
                close("mean", &p.mean, &mean);
                close("cov", &p.cov, &cov);
                if specialised(&c) {
                    let (mut m, mut s) = (vec![0.0; no], vec![0.0; no * no]);
                    let op = Predict {
                        c: &c,
                        x: &x,
                        lanes: &mut ws.lanes,
                        mean: &mut m,
                        cov: &mut s,
                    };
                    assert_eq!(op.run(Scalar), Some(true));
                    close("portable mean", &m, &mean);
                    close("portable cov", &s, &cov);
                }
            }
        }
    }

    /// `predict_batch_into` checks its buffers and agrees with
    /// `predict_batch`, for a batch over several chunks.
    #[test]
    fn batch_into_buffers() {
        let g = mixture(6, 5);
        let c = Conditioner::new(&g, &[4, 0]).expect("conditioner");
        let n = 9000;
        let qs: Vec<f64> = (0..2 * n).map(|i| (i as f64 * 0.37).sin() * 3.0).collect();
        let b = c.predict_batch(&qs).expect("batch");
        let (mut m, mut s) = (vec![0.0; n * 3], vec![0.0; n * 9]);
        c.predict_batch_into(&qs, &mut m, &mut s).expect("into");
        assert_eq!((&m, &s), (&b.means, &b.covs));
        assert!(c.predict_batch_into(&qs, &mut m[1..], &mut s).is_err());
        assert!(c.predict_batch_into(&qs, &mut m, &mut s[..9]).is_err());
        let mut bad = qs.clone();
        bad[2 * 5000 + 1] = f64::NAN;
        match c.predict_batch_into(&bad, &mut m, &mut s) {
            Err(GmrError::NonFiniteQuery {
                query: 5000,
                input: 1,
                ..
            }) => {}
            other => panic!("expected query 5000, input 1 to be reported, got {other:?}"),
        }
    }
}
