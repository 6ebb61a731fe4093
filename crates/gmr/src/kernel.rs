//! The per-query kernel specialised at compile time for small input and
//! output counts (I <= 3, O <= 6), in two phases:
//!
//! 1. [`condition_fixed`]: for every component at once (the parameters are
//!    stored component-fastest in [`Transposed`], so the loop over the
//!    components vectorises), the whitened input z, the log weight, the
//!    conditional mean, then the responsibilities with the vectorised `exp`;
//! 2. [`moments_fixed`]: the moment-matched mean and covariance, the sums
//!    over the components in component order, vectorised across the
//!    output entries.
//!
//! Every value is computed with the same operations, in the same order, as
//! by the run-time sized path of `conditioner.rs` and `moments.rs`, so both
//! give the same bits; no fused multiply-add is used anywhere.

use gmm_em::fastexp::exp_nonpos;

use crate::conditioner::Conditioner;

/// Components are padded to a multiple of this (zero-weight components).
pub(crate) const PAD: usize = 4;

/// The conditioner's per-component parameters, transposed: for each
/// parameter entry, its value for components 0..kp (kp = K rounded up to
/// [`PAD`]; the padding components have weight 0 and all else 0).
#[derive(Debug, Clone, Default)]
pub(crate) struct Transposed {
    /// Padded number of components.
    pub(crate) kp: usize,
    /// I x kp input means.
    mu_in: Vec<f64>,
    /// I x I x kp Cholesky factors of Σ^I.
    chol: Vec<f64>,
    /// I x kp reciprocal diagonals.
    inv_diag: Vec<f64>,
    /// O x I x kp: Wᵀ.
    wt: Vec<f64>,
    /// O x kp output means.
    mu_out: Vec<f64>,
    /// kp log normalisers (−∞ for the padding).
    log_norm: Vec<f64>,
}

impl Transposed {
    /// From the component-major arrays of `c`.
    pub(crate) fn new(c: &Conditioner) -> Self {
        let (k, ni, no) = (c.k, c.ni, c.no);
        let kp = k.div_ceil(PAD) * PAD;
        let tr = |src: &[f64], per: usize| -> Vec<f64> {
            let mut out = vec![0.0; per * kp];
            for comp in 0..k {
                for e in 0..per {
                    out[e * kp + comp] = src[comp * per + e];
                }
            }
            out
        };
        let mut log_norm = vec![f64::NEG_INFINITY; kp];
        log_norm[..k].copy_from_slice(&c.log_norm);
        Self {
            kp,
            mu_in: tr(&c.mu_in, ni),
            chol: tr(&c.chol, ni * ni),
            inv_diag: tr(&c.inv_diag, ni),
            wt: tr(&c.wt, no * ni),
            mu_out: tr(&c.mu_out, no),
            log_norm,
        }
    }
}

/// `v[start..start + len]` (a helper so that every parameter row is a slice
/// of known length in the loops).
#[inline(always)]
fn row(v: &[f64], start: usize, len: usize) -> &[f64] {
    &v[start..start + len]
}

/// Phase 1 for I = `NI`, O = `NO`: `h` (length kp) gets the
/// responsibilities h_i(x) and `mu` (O x kp, component-fastest) the
/// conditional means μ̂_i(x). Returns `false` when every component's log
/// density is −∞ (the query overflowed the distance). `x` has NI values.
#[inline(always)]
pub(crate) fn condition_fixed<const NI: usize, const NO: usize>(
    c: &Conditioner,
    x: &[f64],
    h: &mut [f64],
    mu: &mut [f64],
) -> bool {
    let t = &c.tr;
    let kp = t.kp;
    let xa: [f64; NI] = std::array::from_fn(|a| x[a]);
    let mu_in: [&[f64]; NI] = std::array::from_fn(|a| row(&t.mu_in, a * kp, kp));
    let inv: [&[f64]; NI] = std::array::from_fn(|a| row(&t.inv_diag, a * kp, kp));
    let chol: [[&[f64]; NI]; NI] =
        std::array::from_fn(|a| std::array::from_fn(|b| row(&t.chol, (a * NI + b) * kp, kp)));
    let wt: [[&[f64]; NI]; NO] =
        std::array::from_fn(|b| std::array::from_fn(|a| row(&t.wt, (b * NI + a) * kp, kp)));
    let mo: [&[f64]; NO] = std::array::from_fn(|b| row(&t.mu_out, b * kp, kp));
    let ln = row(&t.log_norm, 0, kp);
    let h = &mut h[..kp];
    let mu = &mut mu[..NO * kp];
    for k in 0..kp {
        let mut z = [0.0; NI];
        let mut q = 0.0;
        for a in 0..NI {
            let mut s = xa[a] - mu_in[a][k];
            for b in 0..a {
                s -= chol[a][b][k] * z[b];
            }
            z[a] = s * inv[a][k];
            q += z[a] * z[a];
        }
        let lw = ln[k] - 0.5 * q;
        // NaN only when the distance overflowed: as far as it gets.
        h[k] = if lw.is_nan() { f64::NEG_INFINITY } else { lw };
        for b in 0..NO {
            let mut v = mo[b][k];
            for a in 0..NI {
                v += wt[b][a][k] * z[a];
            }
            mu[b * kp + k] = v;
        }
    }
    let max = h.iter().fold(f64::NEG_INFINITY, |m, &v| if v > m { v } else { m });
    if !max.is_finite() {
        return false;
    }
    for v in h.iter_mut() {
        *v = exp_nonpos(*v - max);
    }
    let sum: f64 = h.iter().fold(0.0, |s, v| s + v);
    let inv_sum = 1.0 / sum;
    for v in h.iter_mut() {
        *v *= inv_sum;
    }
    true
}

/// Phase 2 for O = `NO`: the moment-matched mean (NO) and covariance (NO x
/// NO row-major, exactly symmetric) of the K components with weights `h`,
/// conditional means `mu` (O x kp, component-fastest) and conditional
/// covariances `shat` (K x O x O); components with h = 0 are skipped.
#[inline(always)]
pub(crate) fn moments_fixed<const NO: usize>(
    k: usize,
    kp: usize,
    h: &[f64],
    mu: &[f64],
    shat: &[f64],
    mean: &mut [f64],
    cov: &mut [f64],
) {
    let mu: [&[f64]; NO] = std::array::from_fn(|b| row(mu, b * kp, kp));
    let h = &h[..k];
    let (shat, _) = shat.as_chunks::<NO>();
    let mut m = [0.0; NO];
    for (i, &hi) in h.iter().enumerate() {
        if hi != 0.0 {
            for b in 0..NO {
                m[b] += hi * mu[b][i];
            }
        }
    }
    let mut s = [[0.0; NO]; NO];
    for (i, (&hi, sh)) in h.iter().zip(shat.chunks_exact(NO)).enumerate() {
        if hi == 0.0 {
            continue;
        }
        let d: [f64; NO] = std::array::from_fn(|b| mu[b][i] - m[b]);
        for b in 0..NO {
            let hdb = hi * d[b];
            for e in 0..NO {
                s[b][e] += hi * sh[b][e] + hdb * d[e];
            }
        }
    }
    mean.copy_from_slice(&m);
    for b in 0..NO {
        for e in 0..NO {
            cov[b * NO + e] = if e >= b { s[b][e] } else { s[e][b] };
        }
    }
}

/// Runs `$body` with the const generics `NI`, `NO` bound to (`$ni`, `$no`)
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

/// Phase 1 with the specialised kernel: `Some(representable)`, or `None`
/// for sizes without one.
pub(crate) fn condition(c: &Conditioner, x: &[f64], h: &mut [f64], mu: &mut [f64]) -> Option<bool> {
    with_sizes!(c.ni, c.no, |NI, NO| Some(condition_fixed::<NI, NO>(c, x, h, mu)), None)
}

/// Both phases with the specialised kernel: `Some(representable)`, or
/// `None` for sizes without one.
pub(crate) fn predict(
    c: &Conditioner,
    x: &[f64],
    h: &mut [f64],
    mu: &mut [f64],
    mean: &mut [f64],
    cov: &mut [f64],
) -> Option<bool> {
    with_sizes!(
        c.ni,
        c.no,
        |NI, NO| {
            let ok = condition_fixed::<NI, NO>(c, x, h, mu);
            if ok {
                moments_fixed::<NO>(c.k, c.tr.kp, h, mu, &c.shat, mean, cov);
            }
            Some(ok)
        },
        None
    )
}
