//! A multivariate time series sampled evenly over normalised time [0, 1].

use crate::{AlignError, Warp};

/// An n x d time series stored row-major: row i is the sample at normalised
/// time t_i = i / (n - 1) (t_0 = 0 when n = 1). Every value is finite.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    data: Vec<f64>,
    dim: usize,
}

impl Series {
    /// A series from row-major values (`data.len()` a multiple of `dim`).
    /// Errors on no rows, `dim = 0`, a partial row or a non-finite value.
    pub fn new(data: Vec<f64>, dim: usize) -> Result<Self, AlignError> {
        if dim == 0 || data.is_empty() {
            return Err(AlignError::Empty {
                what: "series".into(),
                len: data.len(),
                dim,
            });
        }
        if !data.len().is_multiple_of(dim) {
            return Err(AlignError::Shape {
                what: "series".into(),
                len: data.len(),
                dim,
            });
        }
        if let Some(pos) = data.iter().position(|v| !v.is_finite()) {
            return Err(AlignError::NonFinite {
                what: "series".into(),
                row: pos / dim,
                col: pos % dim,
                value: data[pos],
            });
        }
        Ok(Self { data, dim })
    }

    /// A series from rows of equal length.
    pub fn from_rows<R: AsRef<[f64]>>(rows: &[R]) -> Result<Self, AlignError> {
        let dim = rows.first().map_or(0, |r| r.as_ref().len());
        let mut data = Vec::with_capacity(rows.len() * dim);
        for (i, r) in rows.iter().enumerate() {
            let r = r.as_ref();
            if r.len() != dim {
                return Err(AlignError::DimensionMismatch {
                    what: format!("row {i} of the series vs row 0"),
                    a: r.len(),
                    b: dim,
                });
            }
            data.extend_from_slice(r);
        }
        Self::new(data, dim)
    }

    /// Number of samples n (at least 1).
    pub fn len(&self) -> usize {
        self.data.len() / self.dim
    }

    /// Always false: a series has at least one sample.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Dimension d of a sample.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Sample i (length d). Panics if `i >= len()`, like slice indexing.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.dim..(i + 1) * self.dim]
    }

    /// The last sample.
    pub fn last(&self) -> &[f64] {
        self.row(self.len() - 1)
    }

    /// All values, row-major.
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// Normalised time of sample i: i / (n - 1), 0 for a single sample.
    pub fn time(&self, i: usize) -> f64 {
        let n = self.len();
        if n < 2 {
            0.0
        } else {
            i as f64 / (n - 1) as f64
        }
    }

    /// Linear interpolation of the series at normalised time `t` (clamped to
    /// [0, 1]) into `out` (length d).
    pub(crate) fn interpolate_into(&self, t: f64, out: &mut [f64]) {
        let n = self.len();
        if n == 1 {
            out.copy_from_slice(self.row(0));
            return;
        }
        let x = t.clamp(0.0, 1.0) * (n - 1) as f64;
        let i = (x.floor() as usize).min(n - 2);
        let f = x - i as f64;
        let (a, b) = (self.row(i), self.row(i + 1));
        for ((o, &u), &v) in out.iter_mut().zip(a).zip(b) {
            *o = u + f * (v - u);
        }
    }

    /// The series at normalised time `t` in [0, 1], linearly interpolated
    /// between samples.
    pub fn at(&self, t: f64) -> Result<Vec<f64>, AlignError> {
        check_unit("t", t)?;
        let mut out = vec![0.0; self.dim];
        self.interpolate_into(t, &mut out);
        Ok(out)
    }

    /// The series on the aligned timeline of `warp` (own time -> aligned
    /// time), at `n_out` evenly spaced aligned times: sample k is the series
    /// at own time `warp.inverse(k / (n_out - 1))`, linearly interpolated.
    pub fn resample(&self, warp: &Warp, n_out: usize) -> Result<Series, AlignError> {
        if n_out == 0 {
            return Err(AlignError::InvalidParameter {
                name: "n_out",
                value: 0.0,
                expected: "at least 1 sample",
            });
        }
        let mut data = vec![0.0; n_out * self.dim];
        for (k, out) in data.chunks_exact_mut(self.dim).enumerate() {
            let u = if n_out < 2 {
                0.0
            } else {
                k as f64 / (n_out - 1) as f64
            };
            self.interpolate_into(warp.inverse_unchecked(u), out);
        }
        Series::new(data, self.dim)
    }

    /// Gaussian smoothing along time with standard deviation `sigma`
    /// (normalised time, >= 0; 0 returns a copy), mirrored at both ends so
    /// that a linear trend is kept exactly. The kernel is cut at 4 sigma.
    pub fn smoothed(&self, sigma: f64) -> Result<Series, AlignError> {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(AlignError::InvalidParameter {
                name: "sigma",
                value: sigma,
                expected: "finite and >= 0 (normalised time)",
            });
        }
        let n = self.len();
        let s = sigma * (n.max(2) - 1) as f64;
        if s < 1e-9 || n < 3 {
            return Ok(self.clone());
        }
        let half = ((4.0 * s).ceil() as usize).max(1);
        let kernel: Vec<f64> = (0..=half)
            .map(|k| (-0.5 * (k as f64 / s).powi(2)).exp())
            .collect();
        let norm: f64 = kernel[0] + 2.0 * kernel[1..].iter().sum::<f64>();
        let d = self.dim;
        let mut out = vec![0.0; n * d];
        // Point reflection about the end samples: x(-k) = 2 x(0) - x(k).
        let value = |i: isize, c: usize| -> f64 {
            let last = (n - 1) as isize;
            if i < 0 {
                2.0 * self.data[c] - self.data[(reflect(-i, last) as usize) * d + c]
            } else if i > last {
                2.0 * self.data[last as usize * d + c]
                    - self.data[(reflect(2 * last - i, last) as usize) * d + c]
            } else {
                self.data[i as usize * d + c]
            }
        };
        for i in 0..n {
            for c in 0..d {
                let mut acc = kernel[0] * self.data[i * d + c];
                for (k, &w) in kernel.iter().enumerate().skip(1) {
                    let k = k as isize;
                    acc += w * (value(i as isize - k, c) + value(i as isize + k, c));
                }
                out[i * d + c] = acc / norm;
            }
        }
        Series::new(out, d)
    }
}

/// Folds an index into [0, last] by repeated reflection (for kernels wider
/// than the series).
fn reflect(mut i: isize, last: isize) -> isize {
    if last == 0 {
        return 0;
    }
    let period = 2 * last;
    i = i.rem_euclid(period);
    if i > last { period - i } else { i }
}

/// Checks that a normalised time is finite and in [0, 1].
pub(crate) fn check_unit(name: &'static str, t: f64) -> Result<(), AlignError> {
    if t.is_finite() && (0.0..=1.0).contains(&t) {
        Ok(())
    } else {
        Err(AlignError::InvalidParameter {
            name,
            value: t,
            expected: "a normalised time in [0, 1]",
        })
    }
}

/// Standardises every column over all samples of all series together
/// (subtract the pooled mean, divide by the pooled standard deviation; a
/// constant column is only centred), so that DTW weighs the columns alike.
pub fn standardise(series: &[Series]) -> Result<Vec<Series>, AlignError> {
    let Some(first) = series.first() else {
        return Err(AlignError::TooFewSeries {
            what: "standardise",
            need: 1,
            got: 0,
        });
    };
    let d = first.dim();
    for (i, s) in series.iter().enumerate() {
        if s.dim() != d {
            return Err(AlignError::DimensionMismatch {
                what: format!("series {i} vs series 0"),
                a: s.dim(),
                b: d,
            });
        }
    }
    let total: usize = series.iter().map(Series::len).sum();
    let mut mean = vec![0.0; d];
    for s in series {
        for row in s.data.chunks_exact(d) {
            for (m, v) in mean.iter_mut().zip(row) {
                *m += v;
            }
        }
    }
    mean.iter_mut().for_each(|m| *m /= total as f64);
    let mut var = vec![0.0; d];
    for s in series {
        for row in s.data.chunks_exact(d) {
            for ((q, v), m) in var.iter_mut().zip(row).zip(&mean) {
                *q += (v - m) * (v - m);
            }
        }
    }
    let scale: Vec<f64> = var
        .iter()
        .map(|q| {
            let sd = (q / total as f64).sqrt();
            if sd > 1e-300 { 1.0 / sd } else { 1.0 }
        })
        .collect();
    series
        .iter()
        .map(|s| {
            let data = s
                .data
                .chunks_exact(d)
                .flat_map(|row| {
                    row.iter()
                        .zip(&mean)
                        .zip(&scale)
                        .map(|((v, m), k)| (v - m) * k)
                })
                .collect();
            Series::new(data, d)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validates_shape_and_values() {
        assert!(matches!(
            Series::new(vec![], 2),
            Err(AlignError::Empty { .. })
        ));
        assert!(matches!(
            Series::new(vec![1.0; 3], 2),
            Err(AlignError::Shape { .. })
        ));
        assert!(matches!(
            Series::new(vec![1.0, f64::NAN], 1),
            Err(AlignError::NonFinite { row: 1, col: 0, .. })
        ));
        assert!(Series::from_rows(&[vec![1.0, 2.0], vec![3.0]]).is_err());
        let s = Series::from_rows(&[[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]).unwrap();
        assert_eq!((s.len(), s.dim(), s.row(1)), (3, 2, &[3.0, 4.0][..]));
        assert_eq!(s.time(1), 0.5);
        assert_eq!(s.at(0.75).unwrap(), vec![4.0, 5.0]);
        assert!(s.at(1.5).is_err());
    }

    #[test]
    fn smoothing_keeps_a_line_and_reduces_noise() {
        let line = Series::new((0..50).map(|i| 2.0 * i as f64 - 3.0).collect(), 1).unwrap();
        let sm = line.smoothed(0.1).unwrap();
        for (a, b) in line.as_slice().iter().zip(sm.as_slice()) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        let zigzag = Series::new((0..50).map(|i| (i % 2) as f64).collect(), 1).unwrap();
        let sm = zigzag.smoothed(0.05).unwrap();
        assert!(sm.as_slice()[10..40].iter().all(|v| (v - 0.5).abs() < 0.01));
    }

    #[test]
    fn standardise_gives_unit_pooled_variance() {
        let a = Series::from_rows(&[[0.0, 5.0], [2.0, 5.0]]).unwrap();
        let b = Series::from_rows(&[[4.0, 5.0], [6.0, 5.0]]).unwrap();
        let z = standardise(&[a, b]).unwrap();
        let col0: Vec<f64> = z.iter().flat_map(|s| [s.row(0)[0], s.row(1)[0]]).collect();
        let var: f64 = col0.iter().map(|v| v * v).sum::<f64>() / 4.0;
        assert!((var - 1.0).abs() < 1e-12 && col0.iter().sum::<f64>().abs() < 1e-12);
        assert!(z.iter().all(|s| s.row(0)[1] == 0.0));
    }
}
