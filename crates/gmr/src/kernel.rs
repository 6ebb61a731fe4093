//! The per-query kernel specialised at compile time for small input and
//! output counts (I <= 3, O <= 6): fixed-size arrays that the compiler
//! unrolls, no bounds checks in the inner loops. Same arithmetic, in the same
//! order, as the run-time sized path in `conditioner.rs`.

use crate::conditioner::Conditioner;

/// One query with I = `NI`, O = `NO`: responsibilities by log-sum-exp,
/// conditional means, centred moment matching. Returns `false` when every
/// component's log density is −∞ (the query overflowed the distance).
/// Lengths must have been checked: `x` NI, `mean` NO, `cov` NO², and
/// `h` K, `muhat` K·NO.
pub(crate) fn predict_fixed<const NI: usize, const NO: usize>(
    c: &Conditioner,
    x: &[f64],
    h: &mut [f64],
    muhat: &mut [f64],
    mean: &mut [f64],
    cov: &mut [f64],
) -> bool {
    let mut xa = [0.0; NI];
    xa.copy_from_slice(x);
    let mut max = f64::NEG_INFINITY;
    let comps = c
        .mu_in
        .chunks_exact(NI)
        .zip(c.chol.chunks_exact(NI * NI))
        .zip(c.inv_diag.chunks_exact(NI))
        .zip(c.wt.chunks_exact(NO * NI))
        .zip(c.mu_out.chunks_exact(NO))
        .zip(c.log_norm.iter())
        .zip(h.iter_mut().zip(muhat.chunks_exact_mut(NO)));
    for ((((((mu, l), inv), wt), mo), &ln), (hi, mh)) in comps {
        let mut z = [0.0; NI];
        let mut q = 0.0;
        for a in 0..NI {
            let mut s = xa[a] - mu[a];
            for b in 0..a {
                s -= l[a * NI + b] * z[b];
            }
            z[a] = s * inv[a];
            q += z[a] * z[a];
        }
        let lw = ln - 0.5 * q;
        let lw = if lw.is_nan() { f64::NEG_INFINITY } else { lw };
        *hi = lw;
        if lw > max {
            max = lw;
        }
        for b in 0..NO {
            let mut v = mo[b];
            for a in 0..NI {
                v += wt[b * NI + a] * z[a];
            }
            mh[b] = v;
        }
    }
    if !max.is_finite() {
        return false;
    }
    let mut sum = 0.0;
    for hi in h.iter_mut() {
        let e = (*hi - max).exp();
        *hi = e;
        sum += e;
    }
    let inv_sum = 1.0 / sum;
    let mut m = [0.0; NO];
    for (hi, mh) in h.iter_mut().zip(muhat.chunks_exact(NO)) {
        *hi *= inv_sum;
        if *hi != 0.0 {
            for b in 0..NO {
                m[b] += *hi * mh[b];
            }
        }
    }
    let mut s = [[0.0; NO]; NO];
    let oo = NO * NO;
    for ((&hi, mh), sh) in h
        .iter()
        .zip(muhat.chunks_exact(NO))
        .zip(c.shat.chunks_exact(oo))
    {
        if hi == 0.0 {
            continue;
        }
        let mut d = [0.0; NO];
        for b in 0..NO {
            d[b] = mh[b] - m[b];
        }
        for b in 0..NO {
            let hdb = hi * d[b];
            for e in b..NO {
                s[b][e] += hi * sh[b * NO + e] + hdb * d[e];
            }
        }
    }
    mean.copy_from_slice(&m);
    for b in 0..NO {
        for e in 0..NO {
            cov[b * NO + e] = if e >= b { s[b][e] } else { s[e][b] };
        }
    }
    true
}

/// Calls `predict_fixed::<I, O>` for I in 1..=3, O in 1..=6; `None` for
/// other sizes (the caller then takes the run-time sized path).
#[allow(clippy::too_many_arguments)]
pub(crate) fn dispatch(
    c: &Conditioner,
    x: &[f64],
    h: &mut [f64],
    muhat: &mut [f64],
    mean: &mut [f64],
    cov: &mut [f64],
) -> Option<bool> {
    macro_rules! table {
        ($($ni:literal => [$($no:literal),*]),*) => {
            match (c.ni, c.no) {
                $($(($ni, $no) => Some(predict_fixed::<$ni, $no>(c, x, h, muhat, mean, cov)),)*)*
                _ => None,
            }
        };
    }
    table!(1 => [1, 2, 3, 4, 5, 6], 2 => [1, 2, 3, 4, 5, 6], 3 => [1, 2, 3, 4, 5, 6])
}
