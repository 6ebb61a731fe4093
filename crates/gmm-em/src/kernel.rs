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
//! [`dispatch`] (AVX2 and FMA when the CPU has them).

mod fixed;
mod general;

use std::ops::Range;

use faer::{Mat, MatRef};
use rayon::prelude::*;

use crate::simd::{Simd, SimdOp, dispatch};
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

/// `fixed::$f::<S, D>(args)` for D = `$d` when specialised, else `$general`.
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

impl SimdOp for Chunk<'_, StatsJob<'_>> {
    type Output = Stats;
    #[inline(always)]
    fn run<S: Simd>(self, s: S) -> Stats {
        let Chunk {
            p,
            data,
            blocks,
            job: StatsJob(shift),
        } = self;
        by_dim!(
            p.d,
            stats_chunk::<S>(s, p, data, blocks, shift),
            general::stats_chunk(p, data, blocks, shift)
        )
    }
}

impl SimdOp for Chunk<'_, LogLikJob<'_>> {
    type Output = f64;
    #[inline(always)]
    fn run<S: Simd>(self, s: S) -> f64 {
        let Chunk {
            p,
            data,
            blocks,
            job: LogLikJob(rows),
        } = self;
        by_dim!(
            p.d,
            log_lik_chunk::<S>(s, p, data, blocks, rows),
            general::log_lik_chunk(p, data, blocks, rows)
        )
    }
}

impl SimdOp for Chunk<'_, RespJob<'_>> {
    type Output = ();
    #[inline(always)]
    fn run<S: Simd>(self, s: S) {
        let Chunk {
            p,
            data,
            blocks,
            job: RespJob(out),
        } = self;
        by_dim!(
            p.d,
            resp_chunk::<S>(s, p, data, blocks, out),
            general::resp_chunk(p, data, blocks, out)
        )
    }
}

/// One E-step over all the data: the total log-likelihood and the
/// sufficient statistics around `shift` (K x D), reduced in chunk order.
pub(crate) fn e_step_stats(p: &Prepared, data: &Blocked, shift: &[f64], sequential: bool) -> Stats {
    let parts = map_chunks(data, sequential, |blocks| {
        dispatch(Chunk {
            p,
            data,
            blocks,
            job: StatsJob(shift),
        })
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
        dispatch(Chunk {
            p,
            data,
            blocks,
            job: LogLikJob(Some(&mut out)),
        });
        out
    });
    parts.concat()
}

/// Sum of the rows' log densities, reduced in chunk order.
pub(crate) fn total_log_likelihood(p: &Prepared, data: &Blocked, sequential: bool) -> f64 {
    let parts = map_chunks(data, sequential, |blocks| {
        dispatch(Chunk {
            p,
            data,
            blocks,
            job: LogLikJob(None),
        })
    });
    parts.iter().sum()
}

/// Posterior probabilities of every row (N x K).
pub(crate) fn responsibilities(p: &Prepared, data: &Blocked, sequential: bool) -> Mat<f64> {
    let parts = map_chunks(data, sequential, |blocks| {
        let mut out = Vec::with_capacity(blocks.len() * BLOCK * p.k);
        dispatch(Chunk {
            p,
            data,
            blocks,
            job: RespJob(&mut out),
        });
        out
    });
    let flat = parts.concat();
    Mat::from_fn(data.n, p.k, |r, c| flat[r * p.k + c])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simd::Scalar;

    /// A K-component mixture in D dimensions with correlated covariances
    /// (and one zero weight when K > 2), deterministic.
    fn mixture(k: usize, d: usize) -> GaussianMixture {
        let mut w: Vec<f64> = (0..k).map(|c| 1.0 + c as f64).collect();
        if k > 2 {
            w[1] = 0.0;
        }
        let total: f64 = w.iter().sum();
        let weights = w.iter().map(|v| v / total).collect();
        let means = (0..k)
            .map(|c| {
                (0..d)
                    .map(|i| (c as f64 * 1.7 + i as f64).sin() * 3.0)
                    .collect()
            })
            .collect();
        let covs = (0..k)
            .map(|c| {
                let a = Mat::<f64>::from_fn(d, d, |i, j| ((c * 7 + i * 3 + j) as f64).cos());
                let mut s = &a * a.transpose();
                for i in 0..d {
                    s[(i, i)] += 0.3;
                }
                Mat::from_fn(d, d, |i, j| if i >= j { s[(i, j)] } else { s[(j, i)] })
            })
            .collect();
        GaussianMixture::new(weights, means, covs).expect("valid mixture")
    }

    fn data(n: usize, d: usize) -> Mat<f64> {
        Mat::from_fn(n, d, |r, i| {
            ((r * 31 + i * 17) as f64 * 0.013).sin() * 4.0 + i as f64 * 0.1
        })
    }

    /// Textbook E-step of one row: responsibilities and ln p(x).
    fn naive_row(m: &GaussianMixture, x: &[f64]) -> (Vec<f64>, f64) {
        let d = x.len();
        let lp: Vec<f64> = (0..m.n_components())
            .map(|c| {
                let l = m.cholesky_lower(c);
                let mut z = vec![0.0; d];
                for i in 0..d {
                    let mut s = x[i] - m.mean(c)[i];
                    for j in 0..i {
                        s -= l[(i, j)] * z[j];
                    }
                    z[i] = s / l[(i, i)];
                }
                m.log_normaliser(c) - 0.5 * z.iter().map(|v| v * v).sum::<f64>()
            })
            .collect();
        let mx = lp.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lse = mx + lp.iter().map(|v| (v - mx).exp()).sum::<f64>().ln();
        (lp.iter().map(|v| (v - lse).exp()).collect(), lse)
    }

    fn naive_stats(m: &GaussianMixture, x: &Mat<f64>, shift: &[f64]) -> Stats {
        let (k, d) = (m.n_components(), m.dim());
        let mut st = Stats::zeros(k, d);
        for r in 0..x.nrows() {
            let row: Vec<f64> = (0..d).map(|i| x[(r, i)]).collect();
            let (resp, lse) = naive_row(m, &row);
            st.log_lik += lse;
            for c in 0..k {
                let dv: Vec<f64> = (0..d).map(|i| row[i] - shift[c * d + i]).collect();
                st.r[c] += resp[c];
                let mut p = 0;
                for i in 0..d {
                    st.s1[c * d + i] += resp[c] * dv[i];
                    for j in 0..=i {
                        st.s2[c * packed_len(d) + p] += resp[c] * dv[i] * dv[j];
                        p += 1;
                    }
                }
            }
        }
        st
    }

    fn close(what: &str, a: &[f64], b: &[f64], scale: f64) {
        assert_eq!(a.len(), b.len(), "{what}");
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!((x - y).abs() <= 1e-11 * scale, "{what}[{i}]: {x} vs {y}");
        }
    }

    fn check_stats(what: &str, got: &Stats, want: &Stats, n: usize) {
        let scale = n as f64 * 20.0;
        close(&format!("{what} r"), &got.r, &want.r, scale);
        close(&format!("{what} s1"), &got.s1, &want.s1, scale);
        close(&format!("{what} s2"), &got.s2, &want.s2, scale * 10.0);
        close(
            &format!("{what} ll"),
            &[got.log_lik],
            &[want.log_lik],
            scale,
        );
    }

    /// Both paths (the specialised D <= 8 kernels and the general one), with
    /// the best instruction set and the portable one, agree with the
    /// textbook E-step, over several chunks and a padded last block.
    #[test]
    fn every_kernel_matches_the_textbook_e_step() {
        let n = CHUNK_BLOCKS * BLOCK + 3 * BLOCK + 13;
        for (k, d) in [(1, 1), (3, 2), (4, 3), (2, 5), (5, 6), (3, 8), (3, 9)] {
            let m = mixture(k, d);
            let x = data(n, d);
            let blocked = Blocked::new(x.as_ref()).expect("finite data");
            let p = Prepared::new(&m);
            let shift: Vec<f64> = p.means.iter().map(|v| v + 0.25).collect();
            let want = naive_stats(&m, &x, &shift);
            for seq in [true, false] {
                check_stats(
                    &format!("k{k} d{d}"),
                    &e_step_stats(&p, &blocked, &shift, seq),
                    &want,
                    n,
                );
            }
            let mut portable = Stats::zeros(k, d);
            for c in 0..blocked.n_chunks() {
                let blocks = blocked.chunk_blocks(c);
                portable.add(
                    &Chunk {
                        p: &p,
                        data: &blocked,
                        blocks,
                        job: StatsJob(&shift),
                    }
                    .run(Scalar),
                );
            }
            check_stats(&format!("portable k{k} d{d}"), &portable, &want, n);

            let rows = log_densities(&p, &blocked, false);
            let total = total_log_likelihood(&p, &blocked, true);
            let resp = responsibilities(&p, &blocked, false);
            for r in [0, 1, BLOCK - 1, BLOCK, n / 2, n - 1] {
                let row: Vec<f64> = (0..d).map(|i| x[(r, i)]).collect();
                let (h, lse) = naive_row(&m, &row);
                close("row ln p", &[rows[r]], &[lse], lse.abs().max(1.0));
                let got: Vec<f64> = (0..k).map(|c| resp[(r, c)]).collect();
                close("responsibilities", &got, &h, 1.0);
            }
            close("total", &[total], &[want.log_lik], n as f64);
        }
    }

    /// Components 300 apart: most responsibilities underflow to exactly 0, in
    /// whole steps where runs of rows come from one component and lane by
    /// lane where they alternate; the kernels that skip the all-zero steps
    /// still match the textbook E-step, on every path.
    #[test]
    fn separated_components_skip_exact_zeros_and_match() {
        let n = CHUNK_BLOCKS * BLOCK + 3 * BLOCK + 13;
        for (k, d) in [(3, 2), (4, 6), (3, 9)] {
            let base = mixture(k, d);
            let means: Vec<Vec<f64>> = (0..k)
                .map(|c| {
                    (0..d)
                        .map(|i| if i == 0 { 300.0 * c as f64 } else { 0.5 })
                        .collect()
                })
                .collect();
            let covs = (0..k).map(|c| base.covariance(c).to_owned()).collect();
            let m = GaussianMixture::new(vec![1.0 / k as f64; k], means, covs).expect("valid");
            let x = Mat::from_fn(n, d, |r, i| {
                let c = if r < n / 2 { (r / 8) % k } else { r % k };
                let wiggle = ((r * 31 + i * 17) as f64 * 0.013).sin();
                m.mean(c)[i] + wiggle
            });
            let blocked = Blocked::new(x.as_ref()).expect("finite data");
            let p = Prepared::new(&m);
            let resp = responsibilities(&p, &blocked, true);
            let zeros = (0..n)
                .flat_map(|r| (0..k).map(move |c| (r, c)))
                .filter(|&(r, c)| resp[(r, c)] == 0.0)
                .count();
            assert!(
                zeros > n * (k - 1) / 2 && zeros < n * k,
                "k{k} d{d}: {zeros} exact zeros"
            );
            let shift: Vec<f64> = p.means.iter().map(|v| v - 0.125).collect();
            let want = naive_stats(&m, &x, &shift);
            for seq in [true, false] {
                check_stats(
                    &format!("separated k{k} d{d}"),
                    &e_step_stats(&p, &blocked, &shift, seq),
                    &want,
                    n,
                );
            }
            let mut portable = Stats::zeros(k, d);
            for c in 0..blocked.n_chunks() {
                portable.add(
                    &Chunk {
                        p: &p,
                        data: &blocked,
                        blocks: blocked.chunk_blocks(c),
                        job: StatsJob(&shift),
                    }
                    .run(Scalar),
                );
            }
            check_stats(
                &format!("portable separated k{k} d{d}"),
                &portable,
                &want,
                n,
            );
            for r in [0, 9, BLOCK + 3, n / 2 + 1, n - 1] {
                let row: Vec<f64> = (0..d).map(|i| x[(r, i)]).collect();
                let (h, _) = naive_row(&m, &row);
                let got: Vec<f64> = (0..k).map(|c| resp[(r, c)]).collect();
                close("separated responsibilities", &got, &h, 1.0);
            }
        }
    }

    /// A row whose distance overflows gets all its responsibility on the
    /// first component in the statistics too, as in the dense loops, even
    /// where its neighbours have exactly zero responsibility there.
    #[test]
    fn overflowing_rows_count_for_the_first_component() {
        let d = 3;
        let base = mixture(3, d);
        let means: Vec<Vec<f64>> = (0..3)
            .map(|c| {
                (0..d)
                    .map(|i| if i == 0 { 300.0 * c as f64 } else { 0.0 })
                    .collect()
            })
            .collect();
        let covs = (0..3).map(|c| base.covariance(c).to_owned()).collect();
        let m = GaussianMixture::new(vec![1.0 / 3.0; 3], means, covs).expect("valid");
        let mut x = Mat::from_fn(70, d, |r, i| m.mean(2)[i] + ((r * 7 + i) as f64).sin());
        x[(5, 0)] = 1e300;
        let blocked = Blocked::new(x.as_ref()).expect("finite data");
        let p = Prepared::new(&m);
        let resp = responsibilities(&p, &blocked, true);
        assert_eq!(resp[(4, 0)], 0.0, "the neighbours are dead for component 0");
        for st in [
            e_step_stats(&p, &blocked, &p.means, true),
            Chunk {
                p: &p,
                data: &blocked,
                blocks: blocked.chunk_blocks(0),
                job: StatsJob(&p.means),
            }
            .run(Scalar),
        ] {
            assert_eq!(st.r[0], 1.0, "the overflowed row's responsibility");
            assert!((st.r[2] - 69.0).abs() < 1e-9, "the other rows: {}", st.r[2]);
        }
    }

    /// A row so far from every component that its distance overflows gets
    /// ln p = -inf and all its responsibility on the first component,
    /// without disturbing the other rows of its block.
    #[test]
    fn overflowing_rows_are_isolated() {
        for d in [2, 9] {
            let m = mixture(3, d);
            let mut x = data(70, d);
            x[(5, 0)] = 1e300;
            let blocked = Blocked::new(x.as_ref()).expect("finite data");
            let p = Prepared::new(&m);
            let rows = log_densities(&p, &blocked, true);
            assert_eq!(rows[5], f64::NEG_INFINITY);
            assert!(
                rows.iter()
                    .enumerate()
                    .all(|(r, v)| r == 5 || v.is_finite())
            );
            let resp = responsibilities(&p, &blocked, true);
            assert_eq!((resp[(5, 0)], resp[(5, 1)], resp[(5, 2)]), (1.0, 0.0, 0.0));
            let row: Vec<f64> = (0..d).map(|i| x[(6, i)]).collect();
            close("neighbour", &[rows[6]], &[naive_row(&m, &row).1], 1.0);
        }
    }
}
