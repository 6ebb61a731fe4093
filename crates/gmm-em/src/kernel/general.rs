//! The run-time sized path for any D (used above 8 dimensions): the same method as the specialised kernels, with the
//! whitened residuals of a block in a scratch buffer, dimension by
//! dimension, and plain multiplies and adds (the same bits on every CPU).

use std::ops::Range;

use super::{BLOCK, Blocked, Prepared, Stats, packed_len};
use crate::fastexp::exp_nonpos;

/// Scratch space for one block.
struct Scratch {
    /// Whitened residuals z = L⁻¹(x - μ), D x BLOCK.
    z: Vec<f64>,
    /// ln π_k N(x_b | k), then the responsibilities, K x BLOCK.
    lp: Vec<f64>,
    /// Per-row log density (log-sum-exp over k), BLOCK.
    lse: Vec<f64>,
}

impl Scratch {
    fn new(k: usize, d: usize) -> Self {
        Self {
            z: vec![0.0; d * BLOCK],
            lp: vec![0.0; k * BLOCK],
            lse: vec![0.0; BLOCK],
        }
    }
}

/// Fills `s.lp[k * BLOCK + b]` with ln π_k + ln N(x_b | μ_k, Σ_k) for every
/// row of the block (padded rows too; callers ignore them).
fn weighted_log_probs(p: &Prepared, x: &[f64], s: &mut Scratch) {
    let d = p.d;
    for c in 0..p.k {
        let mu = &p.means[c * d..(c + 1) * d];
        let l = &p.chol[c * d * d..(c + 1) * d * d];
        let inv = &p.inv_diag[c * d..(c + 1) * d];
        let mut maha = [0.0f64; BLOCK];
        for i in 0..d {
            let (done, rest) = s.z.split_at_mut(i * BLOCK);
            let zi: &mut [f64; BLOCK] = first_block_mut(rest);
            let xi: &[f64; BLOCK] = block_at(x, i);
            let m = mu[i];
            for b in 0..BLOCK {
                zi[b] = xi[b] - m;
            }
            for j in 0..i {
                let lij = l[i * d + j];
                let zj: &[f64; BLOCK] = block_at(done, j);
                for b in 0..BLOCK {
                    zi[b] -= lij * zj[b];
                }
            }
            let f = inv[i];
            for b in 0..BLOCK {
                zi[b] *= f;
                maha[b] += zi[b] * zi[b];
            }
        }
        let ln = p.log_norm[c];
        let out: &mut [f64; BLOCK] = first_block_mut(&mut s.lp[c * BLOCK..]);
        for b in 0..BLOCK {
            out[b] = ln - 0.5 * maha[b];
        }
    }
}

/// Turns `s.lp` into responsibilities in place and writes each row's log
/// density to `s.lse`. Rows whose density underflows to zero under every
/// component (only when the whitened distance overflows) get log density
/// -inf and responsibility 1 for the first component.
fn normalise(k: usize, s: &mut Scratch) {
    let mut mx = [f64::NEG_INFINITY; BLOCK];
    for c in 0..k {
        let lp: &[f64; BLOCK] = block_at(&s.lp, c);
        for b in 0..BLOCK {
            mx[b] = if lp[b] > mx[b] { lp[b] } else { mx[b] };
        }
    }
    let mut sum = [0.0f64; BLOCK];
    for c in 0..k {
        let lp: &mut [f64; BLOCK] = first_block_mut(&mut s.lp[c * BLOCK..]);
        for b in 0..BLOCK {
            let e = exp_nonpos(lp[b] - mx[b]);
            lp[b] = e;
            sum[b] += e;
        }
    }
    let mut inv = [0.0f64; BLOCK];
    let mut bad = false;
    for b in 0..BLOCK {
        if mx[b] == f64::NEG_INFINITY || !mx[b].is_finite() {
            bad = true;
            s.lse[b] = f64::NEG_INFINITY;
            inv[b] = 0.0;
        } else {
            s.lse[b] = mx[b] + sum[b].ln();
            inv[b] = 1.0 / sum[b];
        }
    }
    for c in 0..k {
        let lp: &mut [f64; BLOCK] = first_block_mut(&mut s.lp[c * BLOCK..]);
        for b in 0..BLOCK {
            lp[b] *= inv[b];
        }
    }
    if bad {
        for b in 0..BLOCK {
            if s.lse[b] == f64::NEG_INFINITY {
                for c in 0..k {
                    s.lp[c * BLOCK + b] = if c == 0 { 1.0 } else { 0.0 };
                }
            }
        }
    }
}

/// Sum over the block's rows of `a[b] * w[b]`, in a fixed order (8 lanes).
#[inline]
fn dot(a: &[f64; BLOCK], w: &[f64; BLOCK]) -> f64 {
    let mut acc = [0.0f64; 8];
    for (ca, cw) in a.chunks_exact(8).zip(w.chunks_exact(8)) {
        for l in 0..8 {
            acc[l] += ca[l] * cw[l];
        }
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]))
}

/// Adds the block's contribution to `st`: responsibilities are in `s.lp`,
/// `shift` holds the K x D shift points; rows `rows..BLOCK` are padding.
fn accumulate(k: usize, x: &[f64], rows: usize, shift: &[f64], s: &mut Scratch, st: &mut Stats) {
    let d = st.d;
    let np = packed_len(d);
    if rows < BLOCK {
        for c in 0..k {
            s.lp[c * BLOCK + rows..(c + 1) * BLOCK].fill(0.0);
        }
    }
    for b in 0..rows {
        st.log_lik += s.lse[b];
    }
    let ones = [1.0f64; BLOCK];
    for c in 0..k {
        let r: &[f64; BLOCK] = block_at(&s.lp, c);
        st.r[c] += dot(r, &ones);
        let cs = &shift[c * d..(c + 1) * d];
        // diff_i = x_i - c_i into s.z, w_i = r * diff_i computed on the fly.
        for (i, &m) in cs.iter().enumerate() {
            let zi: &mut [f64; BLOCK] = first_block_mut(&mut s.z[i * BLOCK..]);
            let xi: &[f64; BLOCK] = block_at(x, i);
            for b in 0..BLOCK {
                zi[b] = xi[b] - m;
            }
        }
        let s2 = &mut st.s2[c * np..(c + 1) * np];
        let mut w = [0.0f64; BLOCK];
        let mut p = 0;
        for i in 0..d {
            let zi: &[f64; BLOCK] = block_at(&s.z, i);
            for b in 0..BLOCK {
                w[b] = r[b] * zi[b];
            }
            st.s1[c * d + i] += dot(&w, &ones);
            for j in 0..=i {
                let zj: &[f64; BLOCK] = block_at(&s.z, j);
                s2[p] += dot(&w, zj);
                p += 1;
            }
        }
    }
}

fn block_at(v: &[f64], i: usize) -> &[f64; BLOCK] {
    first_block(&v[i * BLOCK..])
}

fn first_block(v: &[f64]) -> &[f64; BLOCK] {
    match v.first_chunk::<BLOCK>() {
        Some(a) => a,
        None => unreachable!("scratch buffers hold whole blocks"),
    }
}

fn first_block_mut(v: &mut [f64]) -> &mut [f64; BLOCK] {
    match v.first_chunk_mut::<BLOCK>() {
        Some(a) => a,
        None => unreachable!("scratch buffers hold whole blocks"),
    }
}

/// The sufficient statistics of the blocks `blocks` around `shift` (K x D).
pub(super) fn stats_chunk(
    p: &Prepared,
    data: &Blocked,
    blocks: Range<usize>,
    shift: &[f64],
) -> Stats {
    let mut s = Scratch::new(p.k, p.d);
    let mut st = Stats::zeros(p.k, p.d);
    for blk in blocks {
        let (x, rows) = data.block(blk);
        weighted_log_probs(p, x, &mut s);
        normalise(p.k, &mut s);
        accumulate(p.k, x, rows, shift, &mut s, &mut st);
    }
    st
}

/// Σ ln p(x) over the blocks `blocks`; with `per_row`, each row's ln p(x)
/// is appended to it as well.
pub(super) fn log_lik_chunk(
    p: &Prepared,
    data: &Blocked,
    blocks: Range<usize>,
    mut per_row: Option<&mut Vec<f64>>,
) -> f64 {
    let mut s = Scratch::new(p.k, p.d);
    let mut acc = 0.0;
    for blk in blocks {
        let (x, rows) = data.block(blk);
        weighted_log_probs(p, x, &mut s);
        normalise(p.k, &mut s);
        acc += s.lse[..rows].iter().sum::<f64>();
        if let Some(out) = per_row.as_deref_mut() {
            out.extend_from_slice(&s.lse[..rows]);
        }
    }
    acc
}

/// Responsibilities of the rows of `blocks`, appended row by row (K each).
pub(super) fn resp_chunk(p: &Prepared, data: &Blocked, blocks: Range<usize>, out: &mut Vec<f64>) {
    let mut s = Scratch::new(p.k, p.d);
    for blk in blocks {
        let (x, rows) = data.block(blk);
        weighted_log_probs(p, x, &mut s);
        normalise(p.k, &mut s);
        for r in 0..rows {
            out.extend((0..p.k).map(|c| s.lp[c * BLOCK + r]));
        }
    }
}
