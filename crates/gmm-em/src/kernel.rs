//! The hot loops: data in row blocks, log-densities of a block of rows for
//! every component through the Cholesky factors, log-sum-exp, and the EM
//! sufficient statistics, in fixed chunks reduced in chunk order.
//!
//! Layout: the N x D data is copied once into blocks of [`BLOCK`] rows, each
//! stored dimension-major (`x[i * BLOCK + b]` is dimension `i` of row `b`), so
//! that every inner loop runs over the rows of a block with unit stride and
//! vectorises. The last block is padded with zeros; padded rows get zero
//! responsibility and are left out of every sum.
//!
//! Each chunk runs [`fixed`] (D <= 8: the E-step and the statistics fused,
//! a few rows at a time in registers) or [`general`] (any D), through
//! [`simd::dispatch`] (AVX2 and FMA when the CPU has them).

mod fixed;
mod general;
pub(crate) mod simd;

use std::ops::Range;

use faer::{Mat, MatRef};
use rayon::prelude::*;

use self::simd::{Arith, ArithOp, dispatch};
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
    /// Lower Cholesky factors, K x D x D row-major (zeros above the diagonal).
    chol: Vec<f64>,
    /// The factors with each row divided by its diagonal, L_ij / L_ii.
    scaled: Vec<f64>,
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
        let mut scaled = Vec::with_capacity(k * d * d);
        let mut inv_diag = Vec::with_capacity(k * d);
        let mut log_norm = Vec::with_capacity(k);
        for c in 0..k {
            means.extend_from_slice(m.mean(c));
            let l = m.cholesky_lower(c);
            for i in 0..d {
                let inv = 1.0 / l[(i, i)];
                for j in 0..d {
                    let lij = if j <= i { l[(i, j)] } else { 0.0 };
                    chol.push(lij);
                    scaled.push(lij * inv);
                }
                inv_diag.push(inv);
            }
            log_norm.push(m.log_normaliser(c));
        }
        Self {
            k,
            d,
            means,
            chol,
            scaled,
            inv_diag,
            log_norm,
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

/// Runs `per_chunk` on every chunk (in parallel on the current rayon pool
/// unless `sequential`) and returns the results in chunk order.
pub(crate) fn map_chunks<T, F>(data: &Blocked, sequential: bool, per_chunk: F) -> Vec<T>
where
    T: Send,
    F: Fn(Range<usize>) -> T + Sync,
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

/// `fixed::$f::<A, D>(args)` for D = `$d` when specialised, else `$general`.
macro_rules! by_dim {
    ($d:expr, $f:ident::<$a:ty>($($arg:expr),*), $general:expr) => {
        match $d {
            1 => fixed::$f::<$a, 1>($($arg),*),
            2 => fixed::$f::<$a, 2>($($arg),*),
            3 => fixed::$f::<$a, 3>($($arg),*),
            4 => fixed::$f::<$a, 4>($($arg),*),
            5 => fixed::$f::<$a, 5>($($arg),*),
            6 => fixed::$f::<$a, 6>($($arg),*),
            7 => fixed::$f::<$a, 7>($($arg),*),
            8 => fixed::$f::<$a, 8>($($arg),*),
            _ => $general,
        }
    };
}

/// One chunk's share of a pass over the data, run with the dispatched
/// arithmetic.
struct Chunk<'a, J> {
    p: &'a Prepared,
    data: &'a Blocked,
    blocks: Range<usize>,
    job: J,
}

/// The statistics around these shift points (K x D).
struct StatsJob<'a>(&'a [f64]);
/// Σ ln p(x), and each row's ln p(x) when asked.
struct LogLikJob<'a>(Option<&'a mut Vec<f64>>);
/// The responsibilities, row by row.
struct RespJob<'a>(&'a mut Vec<f64>);

impl ArithOp for Chunk<'_, StatsJob<'_>> {
    type Output = Stats;
    #[inline(always)]
    fn run<A: Arith>(self) -> Stats {
        let Chunk { p, data, blocks, job: StatsJob(shift) } = self;
        by_dim!(
            p.d,
            stats_chunk::<A>(p, data, blocks, shift),
            general::stats_chunk(p, data, blocks, shift)
        )
    }
}

impl ArithOp for Chunk<'_, LogLikJob<'_>> {
    type Output = f64;
    #[inline(always)]
    fn run<A: Arith>(self) -> f64 {
        let Chunk { p, data, blocks, job: LogLikJob(rows) } = self;
        by_dim!(
            p.d,
            log_lik_chunk::<A>(p, data, blocks, rows),
            general::log_lik_chunk(p, data, blocks, rows)
        )
    }
}

impl ArithOp for Chunk<'_, RespJob<'_>> {
    type Output = ();
    #[inline(always)]
    fn run<A: Arith>(self) {
        let Chunk { p, data, blocks, job: RespJob(out) } = self;
        by_dim!(
            p.d,
            resp_chunk::<A>(p, data, blocks, out),
            general::resp_chunk(p, data, blocks, out)
        )
    }
}

/// One E-step over all the data: the total log-likelihood and the
/// sufficient statistics around `shift` (K x D), reduced in chunk order.
pub(crate) fn e_step_stats(p: &Prepared, data: &Blocked, shift: &[f64], sequential: bool) -> Stats {
    let parts = map_chunks(data, sequential, |blocks| {
        dispatch(Chunk { p, data, blocks, job: StatsJob(shift) })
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
        let mut out = Vec::with_capacity(blocks.len() * BLOCK);
        dispatch(Chunk { p, data, blocks, job: LogLikJob(Some(&mut out)) });
        out
    });
    parts.concat()
}

/// Sum of the rows' log densities, reduced in chunk order.
pub(crate) fn total_log_likelihood(p: &Prepared, data: &Blocked, sequential: bool) -> f64 {
    let parts = map_chunks(data, sequential, |blocks| {
        dispatch(Chunk { p, data, blocks, job: LogLikJob(None) })
    });
    parts.iter().sum()
}

/// Posterior probabilities of every row (N x K).
pub(crate) fn responsibilities(p: &Prepared, data: &Blocked, sequential: bool) -> Mat<f64> {
    let parts = map_chunks(data, sequential, |blocks| {
        let mut out = Vec::with_capacity(blocks.len() * BLOCK * p.k);
        dispatch(Chunk { p, data, blocks, job: RespJob(&mut out) });
        out
    });
    let flat = parts.concat();
    Mat::from_fn(data.n, p.k, |r, c| flat[r * p.k + c])
}
