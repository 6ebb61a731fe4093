//! The hot loops: data in row blocks, log-densities of a block of rows for
//! every component through the Cholesky factors, log-sum-exp, and the EM
//! sufficient statistics, in fixed chunks reduced in chunk order.
//!
//! Layout: the N x D data is copied once into blocks of [`BLOCK`] rows, each
//! stored dimension-major (`x[i * BLOCK + b]` is dimension `i` of row `b`), so
//! that every inner loop runs over the rows of a block with unit stride and
//! vectorises. The last block is padded with zeros; padded rows get zero
//! responsibility and are left out of every sum.

use faer::MatRef;
use rayon::prelude::*;

use crate::fastexp::exp_nonpos;
use crate::{GaussianMixture, GmmError};

/// Rows per block (the vector loop length).
pub(crate) const BLOCK: usize = 64;
/// Blocks per chunk: the unit of parallel work and of the ordered reduction.
/// Fixed, so that the result does not depend on the number of threads.
pub(crate) const CHUNK_BLOCKS: usize = 32;

/// The data copied into dimension-major row blocks.
#[derive(Debug, Clone)]
pub(crate) struct Blocked {
    pub(crate) n: usize,
    pub(crate) d: usize,
    pub(crate) n_blocks: usize,
    pub(crate) values: Vec<f64>,
}

impl Blocked {
    /// Copies `data` (N x D), checking that every value is finite.
    pub(crate) fn new(data: MatRef<'_, f64>) -> Result<Self, GmmError> {
        let (n, d) = (data.nrows(), data.ncols());
        if d == 0 {
            return Err(GmmError::InvalidData("the data has no columns".into()));
        }
        let n_blocks = n.div_ceil(BLOCK);
        let mut values = vec![0.0; n_blocks * BLOCK * d];
        for j in 0..d {
            let col = data.col(j);
            for r in 0..n {
                let v = col[r];
                if !v.is_finite() {
                    return Err(GmmError::NonFinite {
                        what: format!("data row {r}, column {j}"),
                        value: v,
                    });
                }
                let (blk, b) = (r / BLOCK, r % BLOCK);
                values[blk * BLOCK * d + j * BLOCK + b] = v;
            }
        }
        Ok(Self {
            n,
            d,
            n_blocks,
            values,
        })
    }

    /// Block `blk` (D * BLOCK values) and its number of real rows.
    pub(crate) fn block(&self, blk: usize) -> (&[f64], usize) {
        let stride = BLOCK * self.d;
        let start = blk * stride;
        let rows = (self.n - blk * BLOCK).min(BLOCK);
        (&self.values[start..start + stride], rows)
    }

    /// Value of row `r`, dimension `j`.
    pub(crate) fn get(&self, r: usize, j: usize) -> f64 {
        self.values[(r / BLOCK) * BLOCK * self.d + j * BLOCK + r % BLOCK]
    }

    /// Number of chunks of [`CHUNK_BLOCKS`] blocks.
    pub(crate) fn n_chunks(&self) -> usize {
        self.n_blocks.div_ceil(CHUNK_BLOCKS)
    }

    /// Block range of chunk `c`.
    pub(crate) fn chunk_blocks(&self, c: usize) -> std::ops::Range<usize> {
        let start = c * CHUNK_BLOCKS;
        start..(start + CHUNK_BLOCKS).min(self.n_blocks)
    }
}

/// A mixture's parameters laid out for the kernels.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    pub(crate) k: usize,
    pub(crate) d: usize,
    /// Means, K x D row-major.
    pub(crate) means: Vec<f64>,
    /// Lower Cholesky factors, K x D x D row-major.
    chol: Vec<f64>,
    /// 1 / L_ii, K x D.
    inv_diag: Vec<f64>,
    /// ln π_k - ½ ln|Σ_k| - (D/2) ln 2π.
    log_norm: Vec<f64>,
}

impl Prepared {
    pub(crate) fn new(m: &GaussianMixture) -> Self {
        let (k, d) = (m.n_components(), m.dim());
        let mut means = Vec::with_capacity(k * d);
        let mut chol = Vec::with_capacity(k * d * d);
        let mut inv_diag = Vec::with_capacity(k * d);
        let mut log_norm = Vec::with_capacity(k);
        for c in 0..k {
            means.extend_from_slice(m.mean(c));
            let l = m.cholesky_lower(c);
            for i in 0..d {
                for j in 0..d {
                    chol.push(if j <= i { l[(i, j)] } else { 0.0 });
                }
                inv_diag.push(1.0 / l[(i, i)]);
            }
            log_norm.push(m.log_normaliser(c));
        }
        Self {
            k,
            d,
            means,
            chol,
            inv_diag,
            log_norm,
        }
    }
}

/// Scratch space for one block.
pub(crate) struct Scratch {
    /// Whitened residuals z = L⁻¹(x - μ), D x BLOCK.
    z: Vec<f64>,
    /// ln π_k N(x_b | k), then the responsibilities, K x BLOCK.
    pub(crate) lp: Vec<f64>,
    /// Per-row log density (log-sum-exp over k), BLOCK.
    pub(crate) lse: Vec<f64>,
}

impl Scratch {
    pub(crate) fn new(k: usize, d: usize) -> Self {
        Self {
            z: vec![0.0; d * BLOCK],
            lp: vec![0.0; k * BLOCK],
            lse: vec![0.0; BLOCK],
        }
    }
}

/// Fills `s.lp[k * BLOCK + b]` with ln π_k + ln N(x_b | μ_k, Σ_k) for every
/// row of the block (padded rows too; callers ignore them).
pub(crate) fn weighted_log_probs(p: &Prepared, x: &[f64], s: &mut Scratch) {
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
pub(crate) fn normalise(k: usize, s: &mut Scratch) {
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

/// Sufficient statistics of one chunk (or of the whole data after reduction):
/// for each component, Σ r, Σ r (x - c) and the packed lower triangle of
/// Σ r (x - c)(x - c)ᵀ, with c the component's shift point; and Σ ln p(x).
#[derive(Debug, Clone)]
pub(crate) struct Stats {
    pub(crate) d: usize,
    pub(crate) log_lik: f64,
    pub(crate) r: Vec<f64>,
    pub(crate) s1: Vec<f64>,
    pub(crate) s2: Vec<f64>,
}

/// Number of entries of a packed lower triangle of a D x D matrix.
pub(crate) const fn packed_len(d: usize) -> usize {
    d * (d + 1) / 2
}

impl Stats {
    pub(crate) fn zeros(k: usize, d: usize) -> Self {
        Self {
            d,
            log_lik: 0.0,
            r: vec![0.0; k],
            s1: vec![0.0; k * d],
            s2: vec![0.0; k * packed_len(d)],
        }
    }

    fn add(&mut self, o: &Stats) {
        self.log_lik += o.log_lik;
        for (a, b) in self.r.iter_mut().zip(&o.r) {
            *a += b;
        }
        for (a, b) in self.s1.iter_mut().zip(&o.s1) {
            *a += b;
        }
        for (a, b) in self.s2.iter_mut().zip(&o.s2) {
            *a += b;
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
pub(crate) fn accumulate(
    k: usize,
    x: &[f64],
    rows: usize,
    shift: &[f64],
    s: &mut Scratch,
    st: &mut Stats,
) {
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

/// Runs `per_chunk` on every chunk (in parallel on the current rayon pool
/// unless `sequential`) and returns the results in chunk order.
pub(crate) fn map_chunks<T, F>(data: &Blocked, sequential: bool, per_chunk: F) -> Vec<T>
where
    T: Send,
    F: Fn(std::ops::Range<usize>) -> T + Sync,
{
    let n = data.n_chunks();
    if sequential || n <= 1 {
        (0..n).map(|c| per_chunk(data.chunk_blocks(c))).collect()
    } else {
        (0..n)
            .into_par_iter()
            .map(|c| per_chunk(data.chunk_blocks(c)))
            .collect()
    }
}

/// One E-step over all the data: the total log-likelihood and the
/// sufficient statistics around `shift` (K x D), reduced in chunk order.
pub(crate) fn e_step_stats(p: &Prepared, data: &Blocked, shift: &[f64], sequential: bool) -> Stats {
    let parts = map_chunks(data, sequential, |blocks| {
        let mut s = Scratch::new(p.k, p.d);
        let mut st = Stats::zeros(p.k, p.d);
        for blk in blocks {
            let (x, rows) = data.block(blk);
            weighted_log_probs(p, x, &mut s);
            normalise(p.k, &mut s);
            accumulate(p.k, x, rows, shift, &mut s, &mut st);
        }
        st
    });
    let mut total = Stats::zeros(p.k, p.d);
    for part in &parts {
        total.add(part);
    }
    total
}

/// Log density of every row (length N).
pub(crate) fn log_densities(p: &Prepared, data: &Blocked, sequential: bool) -> Vec<f64> {
    let parts = map_chunks(data, sequential, |blocks| {
        let mut s = Scratch::new(p.k, p.d);
        let mut out = Vec::with_capacity(blocks.len() * BLOCK);
        for blk in blocks {
            let (x, rows) = data.block(blk);
            weighted_log_probs(p, x, &mut s);
            normalise(p.k, &mut s);
            out.extend_from_slice(&s.lse[..rows]);
        }
        out
    });
    parts.concat()
}

/// Sum of the rows' log densities, reduced in chunk order.
pub(crate) fn total_log_likelihood(p: &Prepared, data: &Blocked, sequential: bool) -> f64 {
    let parts = map_chunks(data, sequential, |blocks| {
        let mut s = Scratch::new(p.k, p.d);
        let mut acc = 0.0;
        for blk in blocks {
            let (x, rows) = data.block(blk);
            weighted_log_probs(p, x, &mut s);
            normalise(p.k, &mut s);
            acc += s.lse[..rows].iter().sum::<f64>();
        }
        acc
    });
    parts.iter().sum()
}
