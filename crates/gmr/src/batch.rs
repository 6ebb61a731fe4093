//! Many queries at once, in parallel with rayon (results do not depend on the
//! number of threads: every query is computed independently, the same way).

use rayon::prelude::*;

use crate::kernel::{self, Batch};
use crate::{Conditioner, GmrError, Workspace};

/// Queries per parallel task: large enough to amortise the task, small
/// enough to balance the load.
const CHUNK: usize = 4096;

/// The moment-matched Gaussians of a batch of queries.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchPrediction {
    /// Number of queries n.
    pub n: usize,
    /// Number of output dimensions O.
    pub n_outputs: usize,
    /// n x O row-major means.
    pub means: Vec<f64>,
    /// n x O x O row-major covariances (query after query, each row-major).
    pub covs: Vec<f64>,
}

impl BatchPrediction {
    /// Mean of query `q` (length O), or `None` when `q >= n`.
    pub fn mean(&self, q: usize) -> Option<&[f64]> {
        self.means.get(q * self.n_outputs..(q + 1) * self.n_outputs)
    }

    /// Covariance of query `q` (O x O row-major), or `None` when `q >= n`.
    pub fn cov(&self, q: usize) -> Option<&[f64]> {
        let oo = self.n_outputs * self.n_outputs;
        self.covs.get(q * oo..(q + 1) * oo)
    }
}

impl Conditioner {
    /// Predicts every query of `queries` (row-major n x I, values in the
    /// order of [`Conditioner::inputs`]).
    ///
    /// Runs on rayon's current thread pool (the caller sizes it, e.g. with
    /// `ThreadPool::install`); a pool of one thread runs on the calling thread
    /// only. The result is the same, bit for bit, whatever the pool's size.
    ///
    /// An empty `queries` gives an empty prediction. Errors: a length that
    /// is not a multiple of I, and the errors of
    /// [`Conditioner::predict_into`] for the first failing query (its index
    /// is in the error).
    pub fn predict_batch(&self, queries: &[f64]) -> Result<BatchPrediction, GmrError> {
        let (ni, no) = (self.n_inputs(), self.n_outputs());
        let n = queries.len() / ni;
        let mut out = BatchPrediction {
            n,
            n_outputs: no,
            means: vec![0.0; n * no],
            covs: vec![0.0; n * no * no],
        };
        self.predict_batch_into(queries, &mut out.means, &mut out.covs)?;
        Ok(out)
    }

    /// [`Conditioner::predict_batch`] into buffers the caller owns (so that
    /// they can be reused, or allocated outside a timed region): `means`
    /// gets n x O values and `covs` n x O x O, as in [`BatchPrediction`].
    ///
    /// Errors as for [`Conditioner::predict_batch`], and a `means` or `covs`
    /// of the wrong length. On an error the buffers hold partial results.
    pub fn predict_batch_into(
        &self,
        queries: &[f64],
        means: &mut [f64],
        covs: &mut [f64],
    ) -> Result<(), GmrError> {
        let (ni, no) = (self.n_inputs(), self.n_outputs());
        if !queries.len().is_multiple_of(ni) {
            return Err(GmrError::LengthMismatch {
                what: "queries (a multiple of the number of inputs)",
                expected: queries.len() / ni * ni,
                got: queries.len(),
            });
        }
        let n = queries.len() / ni;
        if means.len() != n * no {
            return Err(GmrError::LengthMismatch {
                what: "means (queries x outputs)",
                expected: n * no,
                got: means.len(),
            });
        }
        if covs.len() != n * no * no {
            return Err(GmrError::LengthMismatch {
                what: "covs (queries x outputs x outputs)",
                expected: n * no * no,
                got: covs.len(),
            });
        }
        let run_chunk = |c: usize, means: &mut [f64], covs: &mut [f64]| -> Result<(), GmrError> {
            let mut ws = Workspace::new(self);
            let first = c * CHUNK;
            let rows = means.len() / no;
            let qs = &queries[first * ni..(first + rows) * ni];
            if kernel::specialised(self) {
                let batch = Batch {
                    c: self,
                    queries: qs,
                    first,
                    lanes: &mut ws.lanes,
                    means,
                    covs,
                };
                if let Some(res) = kernel::run(batch) {
                    return res;
                }
            }
            for r in 0..rows {
                self.predict_unchecked(
                    &qs[r * ni..(r + 1) * ni],
                    first + r,
                    &mut ws,
                    &mut means[r * no..(r + 1) * no],
                    &mut covs[r * no * no..(r + 1) * no * no],
                )?;
            }
            Ok(())
        };
        if n == 0 {
            return Ok(());
        }
        if rayon::current_num_threads() == 1 {
            for (c, (m, s)) in means
                .chunks_mut(CHUNK * no)
                .zip(covs.chunks_mut(CHUNK * no * no))
                .enumerate()
            {
                run_chunk(c, m, s)?;
            }
            return Ok(());
        }
        // Collected in chunk order, so the error reported is always the
        // first failing query's, whatever the scheduling.
        means
            .par_chunks_mut(CHUNK * no)
            .zip(covs.par_chunks_mut(CHUNK * no * no))
            .enumerate()
            .map(|(c, (m, s))| run_chunk(c, m, s))
            .collect::<Vec<_>>()
            .into_iter()
            .collect()
    }
}
