//! The E-step and the M-step's sufficient statistics specialised at compile
//! time for D = 1..=8 dimensions, fused in one pass over each block.
//!
//! Work is done one vector of rows at a time (a "step": [`Simd::LANES`]
//! rows), with the loops over the dimensions unrolled ([`unroll8`]), so
//! that the whitened residual z = L⁻¹(x − μ) of one component and the terms
//! of the statistics stay in registers:
//!
//! * log densities: z_i = (x_i − μ_i)/L_ii − Σ_{j<i} (L_ij/L_ii) z_j, then
//!   ln π_k N(x | k) = ln π_k − ½ ln|Σ_k| − (D/2) ln 2π − ½ Σ z_i²;
//! * responsibilities by log-sum-exp with the vectorised `exp`; the block's
//!   log-likelihood Σ_b (max_b + ln s_b) takes one `ln` per [`GROUP`] rows:
//!   the sums s_b lie in [1, K], so their product cannot overflow;
//! * statistics around the shift point c_k: Σ r, Σ r d and Σ r d dᵀ with
//!   d = x − c_k, accumulated per lane over the whole chunk (lower triangle
//!   only) and summed over the lanes in a fixed order at the end;
//! * steps whose responsibilities for a component are all exactly 0 (most of
//!   them when the components are well separated) skip the `exp` polynomial
//!   and the statistics ([`normalise`] lists the live ones): adding exact
//!   zeros changes no bit, so the results are those of the dense loops.
//!
//! The arithmetic of a row does not depend on where the chunks start on a
//! thread, and chunks are fixed, so results do not depend on the threads.

use std::ops::Range;

use super::{BLOCK, Blocked, Prepared, Stats, packed_len};
use crate::fastexp::{exp_nonpos_nonzero, exp_nonpos_simd};
use crate::simd::Simd;

/// Rows whose sums s_b are multiplied before one `ln`: K¹⁶ < 2¹⁰²⁴ for
/// every K < 2⁶⁴.
const GROUP: usize = 16;

/// Expands `$body` eight times with `$i` bound to 0, 1, ..., 7, so that the
/// loops over the dimensions unroll fully whatever the optimiser's
/// thresholds (the body tests `$i < D` itself; dead copies vanish).
macro_rules! unroll8 {
    ($i:ident => $body:block) => {{
        {
            let $i: usize = 0;
            $body
        }
        {
            let $i: usize = 1;
            $body
        }
        {
            let $i: usize = 2;
            $body
        }
        {
            let $i: usize = 3;
            $body
        }
        {
            let $i: usize = 4;
            $body
        }
        {
            let $i: usize = 5;
            $body
        }
        {
            let $i: usize = 6;
            $body
        }
        {
            let $i: usize = 7;
            $body
        }
    }};
}

/// Vectors per block.
#[inline(always)]
fn steps<S: Simd>() -> usize {
    BLOCK / S::LANES
}

/// A block of the data (D × BLOCK, dimension-major) as vectors: dimension
/// `i` of step `v` is at `i * steps + v`. (Its length is a compile-time
/// constant, so that the indexing in the loops needs no bounds checks.)
#[inline(always)]
fn block_rows<S: Simd, const D: usize>(s: S, x: &[f64]) -> &[S::V] {
    &s.vecs(x)[..D * steps::<S>()]
}

/// Per-lane sums over a chunk, for every component.
struct LaneStats<S: Simd, const D: usize> {
    log_lik: f64,
    r: Vec<S::V>,
    s1: Vec<[S::V; D]>,
    s2: Vec<[[S::V; D]; D]>,
}

impl<S: Simd, const D: usize> LaneStats<S, D> {
    fn zeros(s: S, k: usize) -> Self {
        let z = s.splat(0.0);
        Self {
            log_lik: 0.0,
            r: vec![z; k],
            s1: vec![[z; D]; k],
            s2: vec![[[z; D]; D]; k],
        }
    }

    fn into_stats(self, s: S) -> Stats {
        let k = self.r.len();
        let mut st = Stats::zeros(k, D);
        st.log_lik = self.log_lik;
        let np = packed_len(D);
        for c in 0..k {
            st.r[c] = s.sum(self.r[c]);
            let mut p = 0;
            for i in 0..D {
                st.s1[c * D + i] = s.sum(self.s1[c][i]);
                for j in 0..=i {
                    st.s2[c * np + p] = s.sum(self.s2[c][i][j]);
                    p += 1;
                }
            }
        }
        st
    }
}

/// Scratch space of one chunk.
struct Scratch {
    /// ln π_k N(x_b | k), then exp(· − max_b) or the responsibilities:
    /// K × BLOCK, component-major.
    lp: Vec<f64>,
    /// Per row: max_k of the log densities.
    max: Vec<f64>,
    /// Per row: Σ_k exp(lp − max).
    sum: Vec<f64>,
    /// Per row: 1 / sum.
    inv: Vec<f64>,
    /// Per component (K × steps): first the steps (vectors of rows) with a
    /// responsibility that is not exactly 0, in increasing order, then the
    /// others.
    live: Vec<u32>,
    /// Per component: how many steps of `live` come first.
    n_live: Vec<usize>,
}

impl Scratch {
    fn new<S: Simd>(k: usize) -> Self {
        Self {
            lp: vec![0.0; k * BLOCK],
            max: vec![0.0; BLOCK],
            sum: vec![0.0; BLOCK],
            inv: vec![0.0; BLOCK],
            live: vec![0; k * steps::<S>()],
            n_live: vec![0; k],
        }
    }
}

/// `lp[k]` = ln π_k + ln N(x_b | μ_k, Σ_k) for every row b of the block
/// (padded rows too; callers ignore them).
#[inline(always)]
#[allow(
    unused_assignments,
    reason = "the last unrolled copy stores a z nobody reads"
)]
fn log_probs<S: Simd, const D: usize>(s: S, p: &Prepared, x: &[S::V], lp: &mut [f64]) {
    let n = steps::<S>();
    let lp = s.vecs_mut(lp);
    let (mus, _) = p.means.as_chunks::<D>();
    let (rows, _) = p.scaled.as_chunks::<D>();
    let (factors, _) = rows.as_chunks::<D>();
    let (invs, _) = p.inv_diag.as_chunks::<D>();
    let comps = mus.iter().zip(factors).zip(invs).zip(&p.log_norm);
    for ((((mu, ls), inv), &ln), out) in comps.zip(lp.chunks_exact_mut(n)) {
        let mu: [S::V; D] = s.splat_array(mu);
        let inv: [S::V; D] = s.splat_array(inv);
        let mut neg_ls = [[s.splat(0.0); D]; D];
        for (row, l) in neg_ls.iter_mut().zip(ls) {
            for (o, v) in row.iter_mut().zip(l) {
                *o = s.splat(-v);
            }
        }
        let (ln, half) = (s.splat(ln), s.splat(-0.5));
        for (v, o) in out.iter_mut().enumerate() {
            let mut z = [s.splat(0.0); D];
            let mut maha = s.splat(0.0);
            unroll8!(i => {
                if i < D {
                    let mut zi = s.mul(s.sub(x[i * n + v], mu[i]), inv[i]);
                    unroll8!(j => {
                        if j < i {
                            zi = s.fma(neg_ls[i][j], z[j], zi);
                        }
                    });
                    maha = s.fma(zi, zi, maha);
                    z[i] = zi;
                }
            });
            *o = s.fma(half, maha, ln);
        }
    }
}

/// Turns `sc.lp` into exp(lp − max) (then, with `scale`, into the
/// responsibilities) and fills `sc.max`, `sc.sum`, `sc.live` and
/// `sc.n_live`. Rows whose every log density is −∞ or undefined (the
/// whitened distance overflowed) get max −∞ and, with `scale`,
/// responsibility 1 for the first component.
///
/// A step (vector of rows) whose every lp − max is below the range of
/// [`exp_nonpos_simd`] (all its exps are exactly 0; with well-separated
/// components that is most of them) is set to 0 without the polynomial and
/// listed after the live steps, so that [`accumulate`] skips it: adding
/// exact zeros changes no bit of any sum, so the results are those of the
/// dense loop. The live steps are found without a branch (both lists are
/// written, the counters move by the test's outcome), so that a random mix
/// of live and dead steps costs no mispredictions.
#[inline(always)]
fn normalise<S: Simd>(s: S, k: usize, sc: &mut Scratch, scale: bool) {
    let n = steps::<S>();
    let Scratch {
        lp,
        max,
        sum,
        inv,
        live,
        n_live,
    } = sc;
    {
        let lp = s.vecs_mut(lp);
        let maxes = s.vecs_mut(max);
        let sums = s.vecs_mut(sum);
        let invs = s.vecs_mut(inv);
        for v in 0..n {
            let mut m = s.splat(f64::NEG_INFINITY);
            for c in 0..k {
                m = s.max(lp[c * n + v], m);
            }
            maxes[v] = m;
            sums[v] = s.splat(0.0);
        }
        let comps = lp.chunks_exact_mut(n).zip(live.chunks_exact_mut(n));
        for ((row, order), count) in comps.zip(n_live.iter_mut()) {
            let (mut front, mut back) = (0, n);
            for (v, (x, &m)) in row.iter_mut().zip(&*maxes).enumerate() {
                let y = s.sub(*x, m);
                *x = y;
                let keep = exp_nonpos_nonzero(s, y);
                order[front] = v as u32;
                order[back - 1] = v as u32;
                front += usize::from(keep);
                back -= usize::from(!keep);
            }
            for &v in &order[..front] {
                let v = v as usize;
                let e = exp_nonpos_simd(s, row[v]);
                row[v] = e;
                sums[v] = s.add(sums[v], e);
            }
            for &v in &order[front..] {
                row[v as usize] = s.splat(0.0);
            }
            *count = front;
        }
        if scale {
            for (i, &t) in invs.iter_mut().zip(&*sums) {
                *i = s.div(s.splat(1.0), t);
            }
            let comps = lp.chunks_exact_mut(n).zip(live.chunks_exact(n));
            for ((row, order), &count) in comps.zip(n_live.iter()) {
                for &v in &order[..count] {
                    let v = v as usize;
                    row[v] = s.mul(row[v], invs[v]);
                }
            }
        }
    }
    if scale {
        let mut overflowed = false;
        for (b, &m) in max.iter().enumerate() {
            if m == f64::NEG_INFINITY {
                overflowed = true;
                for c in 0..k {
                    lp[c * BLOCK + b] = if c == 0 { 1.0 } else { 0.0 };
                }
            }
        }
        if overflowed {
            // Those rows belong to the first component, whatever its lists
            // said: all its steps are live (the others hold exact zeros).
            for (v, o) in live[..n].iter_mut().enumerate() {
                *o = v as u32;
            }
            n_live[0] = n;
        }
    }
}

/// Σ over the first `rows` rows of ln p(x_b) = max_b + ln s_b, one `ln` per
/// [`GROUP`] rows.
#[inline(always)]
fn block_log_lik(sc: &Scratch, rows: usize) -> f64 {
    let mut total = 0.0;
    for (m, s) in sc.max[..rows]
        .chunks(GROUP)
        .zip(sc.sum[..rows].chunks(GROUP))
    {
        let prod: f64 = s.iter().product();
        total += m.iter().sum::<f64>() + prod.ln();
    }
    total
}

/// Adds the block's statistics to `acc`: responsibilities in `sc.lp`, of
/// which only the live steps of each component ([`normalise`]) are read;
/// shift points `shift`; rows `rows..BLOCK` are padding and get no weight.
#[inline(always)]
fn accumulate<S: Simd, const D: usize>(
    s: S,
    x: &[S::V],
    rows: usize,
    shift: &[[f64; D]],
    sc: &mut Scratch,
    acc: &mut LaneStats<S, D>,
) {
    if rows < BLOCK {
        for c in sc.lp.chunks_exact_mut(BLOCK) {
            c[rows..].fill(0.0);
        }
    }
    let n = steps::<S>();
    let lp = s.vecs(&sc.lp);
    let live = sc.live.chunks_exact(n).zip(&sc.n_live);
    let sums = acc.r.iter_mut().zip(&mut acc.s1).zip(&mut acc.s2);
    let comps = lp.chunks_exact(n).zip(live).zip(shift).zip(sums);
    for (((resp, (order, &count)), sh), ((ar, a1), a2)) in comps {
        let sh: [S::V; D] = s.splat_array(sh);
        let (pairs, rest) = order[..count].as_chunks::<2>();
        for &[a, b] in pairs {
            add_steps::<S, D, 2>(s, x, resp, &sh, [a, b], (ar, a1, a2));
        }
        for &v in rest {
            add_steps::<S, D, 1>(s, x, resp, &sh, [v], (ar, a1, a2));
        }
    }
}

/// One component's sums: Σ r, Σ r d and the lower triangle of Σ r d dᵀ.
type Sums<'a, S, const D: usize> = (
    &'a mut <S as Simd>::V,
    &'a mut [<S as Simd>::V; D],
    &'a mut [[<S as Simd>::V; D]; D],
);

/// Adds the steps `vs` (vectors of rows, in this order) of one component to
/// its sums. Each sum gets the steps' terms one after another, exactly as a
/// loop over the steps would add them (the same bits), but is loaded and
/// stored once for all `P` steps: the 28 sums of D = 6 do not fit in the
/// registers, and storing them once per step was the loop's bottleneck.
#[inline(always)]
fn add_steps<S: Simd, const D: usize, const P: usize>(
    s: S,
    x: &[S::V],
    resp: &[S::V],
    sh: &[S::V; D],
    vs: [u32; P],
    (ar, a1, a2): Sums<'_, S, D>,
) {
    let n = steps::<S>();
    let mut r = [s.splat(0.0); P];
    let mut d = [[s.splat(0.0); D]; P];
    for p in 0..P {
        // (The mask keeps the index provably in range: no bounds checks.)
        let v = vs[p] as usize & (n - 1);
        r[p] = resp[v];
        unroll8!(i => {
            if i < D {
                d[p][i] = s.sub(x[i * n + v], sh[i]);
            }
        });
    }
    let mut t = *ar;
    for rp in r {
        t = s.add(t, rp);
    }
    *ar = t;
    unroll8!(i => {
        if i < D {
            let mut w = [s.splat(0.0); P];
            for p in 0..P {
                w[p] = s.mul(r[p], d[p][i]);
            }
            let mut t = a1[i];
            for wp in w {
                t = s.add(t, wp);
            }
            a1[i] = t;
            unroll8!(j => {
                if j <= i {
                    let mut t = a2[i][j];
                    for p in 0..P {
                        t = s.fma(w[p], d[p][j], t);
                    }
                    a2[i][j] = t;
                }
            });
        }
    });
}

/// The sufficient statistics of the blocks `blocks` around `shift` (K x D).
#[inline(always)]
pub(super) fn stats_chunk<S: Simd, const D: usize>(
    s: S,
    p: &Prepared,
    data: &Blocked,
    blocks: Range<usize>,
    shift: &[f64],
) -> Stats {
    let (shift, _) = shift.as_chunks::<D>();
    let mut sc = Scratch::new::<S>(p.k);
    let mut acc = LaneStats::<S, D>::zeros(s, p.k);
    for blk in blocks {
        let (x, rows) = data.block(blk);
        let x = block_rows::<S, D>(s, x);
        log_probs::<S, D>(s, p, x, &mut sc.lp);
        normalise(s, p.k, &mut sc, true);
        acc.log_lik += block_log_lik(&sc, rows);
        accumulate::<S, D>(s, x, rows, shift, &mut sc, &mut acc);
    }
    acc.into_stats(s)
}

/// Σ ln p(x) over the blocks `blocks`; with `per_row`, each row's ln p(x)
/// is appended to it as well.
#[inline(always)]
pub(super) fn log_lik_chunk<S: Simd, const D: usize>(
    s: S,
    p: &Prepared,
    data: &Blocked,
    blocks: Range<usize>,
    mut per_row: Option<&mut Vec<f64>>,
) -> f64 {
    let mut sc = Scratch::new::<S>(p.k);
    let mut total = 0.0;
    for blk in blocks {
        let (x, rows) = data.block(blk);
        log_probs::<S, D>(s, p, block_rows::<S, D>(s, x), &mut sc.lp);
        normalise(s, p.k, &mut sc, false);
        total += block_log_lik(&sc, rows);
        if let Some(out) = per_row.as_deref_mut() {
            let rows = sc.max[..rows].iter().zip(&sc.sum);
            out.extend(rows.map(|(&m, &sum)| {
                if m == f64::NEG_INFINITY {
                    m
                } else {
                    m + sum.ln()
                }
            }));
        }
    }
    total
}

/// Responsibilities of the rows of `blocks`, appended row by row (K each).
#[inline(always)]
pub(super) fn resp_chunk<S: Simd, const D: usize>(
    s: S,
    p: &Prepared,
    data: &Blocked,
    blocks: Range<usize>,
    out: &mut Vec<f64>,
) {
    let mut sc = Scratch::new::<S>(p.k);
    for blk in blocks {
        let (x, rows) = data.block(blk);
        log_probs::<S, D>(s, p, block_rows::<S, D>(s, x), &mut sc.lp);
        normalise(s, p.k, &mut sc, true);
        for r in 0..rows {
            out.extend((0..p.k).map(|c| sc.lp[c * BLOCK + r]));
        }
    }
}
