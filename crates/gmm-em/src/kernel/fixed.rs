//! The E-step and the M-step's sufficient statistics specialised at compile
//! time for D = 1..=8 dimensions, fused in one pass over each block.
//!
//! Work is done [`L`] rows at a time (one "step": two AVX2 registers, four
//! SSE2 ones), with every per-row quantity of a step in a fixed-size lane
//! array, so that the whitened residual z = L⁻¹(x − μ) of one component
//! and the outer products of the statistics stay in registers:
//!
//! * log densities: z_i = (x_i − μ_i)/L_ii − Σ_{j<i} (L_ij/L_ii) z_j, then
//!   ln π_k N(x | k) = ln π_k − ½ ln|Σ_k| − (D/2) ln 2π − ½ Σ z_i²;
//! * responsibilities by log-sum-exp with the vectorised `exp`; the block's
//!   log-likelihood Σ_b (max_b + ln s_b) takes one `ln` per lane: the sums
//!   s_b lie in [1, K], so a product of [`STEPS`] of them cannot overflow;
//! * statistics around the shift point c_k: Σ r, Σ r d and Σ r d dᵀ with
//!   d = x − c_k, accumulated per lane over the whole chunk (lower triangle
//!   only) and summed over the lanes in a fixed order at the end.
//!
//! The arithmetic of every row is the same whatever its position in the
//! chunk, and chunks are fixed, so results do not depend on the threads.

#![allow(
    clippy::needless_range_loop,
    reason = "the lane loops index several arrays in step, which is what vectorises"
)]

use std::ops::Range;

use super::simd::Arith;
use super::{BLOCK, Blocked, Prepared, Stats, packed_len};
use crate::fastexp::exp_nonpos_with;

/// Rows per step.
const L: usize = 8;
/// Steps per block.
const STEPS: usize = BLOCK / L;

type Lane = [f64; L];
/// One quantity over the rows of a block, step by step.
type BlockLanes = [Lane; STEPS];

/// A block of the data (D × BLOCK, dimension-major) as typed lanes.
fn block_rows<const D: usize>(x: &[f64]) -> &[BlockLanes; D] {
    let (lanes, _) = x.as_chunks::<L>();
    let (steps, _) = lanes.as_chunks::<STEPS>();
    match steps.first_chunk::<D>() {
        Some(rows) => rows,
        None => unreachable!("a block holds D x BLOCK values"),
    }
}

/// Per-lane sums over a chunk, for every component.
struct LaneStats<const D: usize> {
    log_lik: f64,
    r: Vec<Lane>,
    s1: Vec<[Lane; D]>,
    s2: Vec<[[Lane; D]; D]>,
}

#[inline(always)]
fn lane_sum(a: &Lane) -> f64 {
    ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]))
}

impl<const D: usize> LaneStats<D> {
    fn zeros(k: usize) -> Self {
        Self {
            log_lik: 0.0,
            r: vec![[0.0; L]; k],
            s1: vec![[[0.0; L]; D]; k],
            s2: vec![[[[0.0; L]; D]; D]; k],
        }
    }

    fn into_stats(self) -> Stats {
        let k = self.r.len();
        let mut st = Stats::zeros(k, D);
        st.log_lik = self.log_lik;
        let np = packed_len(D);
        for c in 0..k {
            st.r[c] = lane_sum(&self.r[c]);
            let mut p = 0;
            for i in 0..D {
                st.s1[c * D + i] = lane_sum(&self.s1[c][i]);
                for j in 0..=i {
                    st.s2[c * np + p] = lane_sum(&self.s2[c][i][j]);
                    p += 1;
                }
            }
        }
        st
    }
}

/// `lp[k]` = ln π_k + ln N(x_b | μ_k, Σ_k) for every row b of the block
/// (padded rows too; callers ignore them).
#[inline(always)]
fn log_probs<A: Arith, const D: usize>(p: &Prepared, x: &[BlockLanes; D], lp: &mut [BlockLanes]) {
    let (mus, _) = p.means.as_chunks::<D>();
    let (rows, _) = p.scaled.as_chunks::<D>();
    let (factors, _) = rows.as_chunks::<D>();
    let (invs, _) = p.inv_diag.as_chunks::<D>();
    let comps = mus.iter().zip(factors).zip(invs).zip(&p.log_norm);
    for ((((mu, ls), inv), &ln), out) in comps.zip(lp.iter_mut()) {
        for v in 0..STEPS {
            let mut z = [[0.0; L]; D];
            let mut maha = [0.0; L];
            for i in 0..D {
                let mut s = [0.0; L];
                for b in 0..L {
                    s[b] = (x[i][v][b] - mu[i]) * inv[i];
                }
                for j in 0..i {
                    let a = -ls[i][j];
                    for b in 0..L {
                        s[b] = A::fma(a, z[j][b], s[b]);
                    }
                }
                for b in 0..L {
                    maha[b] = A::fma(s[b], s[b], maha[b]);
                }
                z[i] = s;
            }
            for b in 0..L {
                out[v][b] = A::fma(-0.5, maha[b], ln);
            }
        }
    }
}

/// Per row: the largest weighted log density and the sum of exp(lp − max).
struct Norm {
    max: BlockLanes,
    sum: BlockLanes,
}

/// Turns `lp` into exp(lp − max) (then, with `scale`, into the
/// responsibilities). Rows whose every log density is −∞ or undefined (the
/// whitened distance overflowed) get max −∞ and, with `scale`,
/// responsibility 1 for the first component.
#[inline(always)]
fn normalise<A: Arith>(lp: &mut [BlockLanes], scale: bool) -> Norm {
    let mut max = [[f64::NEG_INFINITY; L]; STEPS];
    for c in lp.iter() {
        for v in 0..STEPS {
            for b in 0..L {
                let a = c[v][b];
                max[v][b] = if a > max[v][b] { a } else { max[v][b] };
            }
        }
    }
    let mut sum = [[0.0; L]; STEPS];
    for c in lp.iter_mut() {
        for v in 0..STEPS {
            for b in 0..L {
                let e = exp_nonpos_with::<A>(c[v][b] - max[v][b]);
                c[v][b] = e;
                sum[v][b] += e;
            }
        }
    }
    if scale {
        let mut inv = [[0.0; L]; STEPS];
        for v in 0..STEPS {
            for b in 0..L {
                inv[v][b] = 1.0 / sum[v][b];
            }
        }
        for c in lp.iter_mut() {
            for v in 0..STEPS {
                for b in 0..L {
                    c[v][b] *= inv[v][b];
                }
            }
        }
        for v in 0..STEPS {
            for b in 0..L {
                if max[v][b] == f64::NEG_INFINITY {
                    for (k, c) in lp.iter_mut().enumerate() {
                        c[v][b] = if k == 0 { 1.0 } else { 0.0 };
                    }
                }
            }
        }
    }
    Norm { max, sum }
}

/// Σ over the first `rows` rows of ln p(x_b) = max_b + ln s_b, with one `ln`
/// per lane (a product of at most [`STEPS`] sums in [1, K]).
#[inline(always)]
fn block_log_lik(n: &Norm, rows: usize) -> f64 {
    let mut prod = [1.0; L];
    let mut maxes = [0.0; L];
    for v in 0..STEPS {
        for b in 0..L {
            let real = v * L + b < rows;
            prod[b] *= if real { n.sum[v][b] } else { 1.0 };
            maxes[b] += if real { n.max[v][b] } else { 0.0 };
        }
    }
    let mut total = [0.0; L];
    for b in 0..L {
        total[b] = maxes[b] + prod[b].ln();
    }
    lane_sum(&total)
}

/// Adds the block's statistics to `acc`: responsibilities in `lp`, shift
/// points `shift`; rows `rows..BLOCK` are padding and get no weight.
#[inline(always)]
fn accumulate<A: Arith, const D: usize>(
    x: &[BlockLanes; D],
    rows: usize,
    shift: &[[f64; D]],
    lp: &mut [BlockLanes],
    acc: &mut LaneStats<D>,
) {
    if rows < BLOCK {
        for c in lp.iter_mut() {
            for row in rows..BLOCK {
                c[row / L][row % L] = 0.0;
            }
        }
    }
    let sums = acc.r.iter_mut().zip(&mut acc.s1).zip(&mut acc.s2);
    for ((resp, sh), ((ar, a1), a2)) in lp.iter().zip(shift).zip(sums) {
        for v in 0..STEPS {
            let r = &resp[v];
            let mut d = [[0.0; L]; D];
            let mut w = [[0.0; L]; D];
            for i in 0..D {
                for b in 0..L {
                    d[i][b] = x[i][v][b] - sh[i];
                    w[i][b] = r[b] * d[i][b];
                }
            }
            for b in 0..L {
                ar[b] += r[b];
            }
            for i in 0..D {
                for b in 0..L {
                    a1[i][b] += w[i][b];
                }
                for j in 0..=i {
                    for b in 0..L {
                        a2[i][j][b] = A::fma(w[i][b], d[j][b], a2[i][j][b]);
                    }
                }
            }
        }
    }
}

fn lanes(k: usize) -> Vec<BlockLanes> {
    vec![[[0.0; L]; STEPS]; k]
}

/// The sufficient statistics of the blocks `blocks` around `shift` (K x D).
#[inline(always)]
pub(super) fn stats_chunk<A: Arith, const D: usize>(
    p: &Prepared,
    data: &Blocked,
    blocks: Range<usize>,
    shift: &[f64],
) -> Stats {
    let (shift, _) = shift.as_chunks::<D>();
    let mut lp = lanes(p.k);
    let mut acc = LaneStats::<D>::zeros(p.k);
    for blk in blocks {
        let (x, rows) = data.block(blk);
        let x = block_rows::<D>(x);
        log_probs::<A, D>(p, x, &mut lp);
        let n = normalise::<A>(&mut lp, true);
        acc.log_lik += block_log_lik(&n, rows);
        accumulate::<A, D>(x, rows, shift, &mut lp, &mut acc);
    }
    acc.into_stats()
}

/// Σ ln p(x) over the blocks `blocks`; with `per_row`, each row's ln p(x)
/// is appended to it as well.
#[inline(always)]
pub(super) fn log_lik_chunk<A: Arith, const D: usize>(
    p: &Prepared,
    data: &Blocked,
    blocks: Range<usize>,
    mut per_row: Option<&mut Vec<f64>>,
) -> f64 {
    let mut lp = lanes(p.k);
    let mut total = 0.0;
    for blk in blocks {
        let (x, rows) = data.block(blk);
        log_probs::<A, D>(p, block_rows::<D>(x), &mut lp);
        let n = normalise::<A>(&mut lp, false);
        total += block_log_lik(&n, rows);
        if let Some(out) = per_row.as_deref_mut() {
            out.extend((0..rows).map(|r| {
                let (m, s) = (n.max[r / L][r % L], n.sum[r / L][r % L]);
                if m == f64::NEG_INFINITY {
                    m
                } else {
                    m + s.ln()
                }
            }));
        }
    }
    total
}

/// Responsibilities of the rows of `blocks`, appended row by row (K each).
#[inline(always)]
pub(super) fn resp_chunk<A: Arith, const D: usize>(
    p: &Prepared,
    data: &Blocked,
    blocks: Range<usize>,
    out: &mut Vec<f64>,
) {
    let mut lp = lanes(p.k);
    for blk in blocks {
        let (x, rows) = data.block(blk);
        log_probs::<A, D>(p, block_rows::<D>(x), &mut lp);
        normalise::<A>(&mut lp, true);
        for r in 0..rows {
            out.extend(lp.iter().map(|c| c[r / L][r % L]));
        }
    }
}
