//! Dynamic time warping with a Sakoe-Chiba band.

use crate::{AlignError, Series};

/// Default Sakoe-Chiba band: 0.1 of the longer series' length on either side
/// of the diagonal (Sakoe and Chiba's classic 10 %).
pub const DEFAULT_BAND: f64 = 0.1;

/// The result of [`dtw`]: the total cost of the best monotone path and the
/// path itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Alignment {
    /// Sum of the squared Euclidean distances between matched samples along
    /// the path.
    pub cost: f64,
    /// Matched index pairs (i in the first series, j in the second), from
    /// (0, 0) to (n - 1, m - 1); each step advances i, j or both by one.
    pub path: Vec<(usize, usize)>,
}

/// Half-width of the Sakoe-Chiba band in samples, w = ceil(band * max(n, m)),
/// after checking that the band is in (0, 1] and wide enough for series of
/// lengths n and m to have a monotone path (|n - m| <= w).
pub fn band_width(band: f64, n: usize, m: usize) -> Result<usize, AlignError> {
    if !(band.is_finite() && band > 0.0 && band <= 1.0) {
        return Err(AlignError::InvalidBand(band));
    }
    let longest = n.max(m);
    let width = ((band * longest as f64).ceil() as usize).min(longest);
    let need = n.abs_diff(m);
    if width < need {
        return Err(AlignError::BandTooNarrow {
            band,
            width,
            n,
            m,
            need,
            min_band: need as f64 / longest as f64,
        });
    }
    Ok(width)
}

/// Banded accumulated-cost table: row i holds the cells j in
/// [lo(i), hi(i)] = [i - w, i + w] ∩ [0, m - 1] at offset i * stride + j - lo(i).
struct Table {
    w: usize,
    m: usize,
    stride: usize,
    cells: Vec<f64>,
}

impl Table {
    fn lo(&self, i: usize) -> usize {
        i.saturating_sub(self.w)
    }

    fn hi(&self, i: usize) -> usize {
        (i + self.w).min(self.m - 1)
    }

    /// Accumulated cost at (i, j), infinite outside the band.
    fn get(&self, i: usize, j: usize) -> f64 {
        if j < self.lo(i) || j > self.hi(i) {
            f64::INFINITY
        } else {
            self.cells[i * self.stride + j - self.lo(i)]
        }
    }
}

fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

fn fill(a: &Series, b: &Series, w: usize) -> Table {
    let (n, m) = (a.len(), b.len());
    let stride = (2 * w + 1).min(m);
    let mut t = Table {
        w,
        m,
        stride,
        cells: vec![f64::INFINITY; n * stride],
    };
    for i in 0..n {
        let (lo, hi) = (t.lo(i), t.hi(i));
        let ai = a.row(i);
        for j in lo..=hi {
            let c = squared_distance(ai, b.row(j));
            let best = if i == 0 && j == 0 {
                0.0
            } else {
                let diag = if i > 0 && j > 0 {
                    t.get(i - 1, j - 1)
                } else {
                    f64::INFINITY
                };
                let up = if i > 0 {
                    t.get(i - 1, j)
                } else {
                    f64::INFINITY
                };
                let left = if j > lo {
                    t.cells[i * stride + j - 1 - lo]
                } else {
                    f64::INFINITY
                };
                diag.min(up).min(left)
            };
            t.cells[i * stride + j - lo] = c + best;
        }
    }
    t
}

/// Dynamic time warping of `a` (n x d) onto `b` (m x d): the monotone,
/// continuous path from (0, 0) to (n - 1, m - 1) with steps (1, 0), (0, 1)
/// and (1, 1) that minimises the summed squared Euclidean distance of the
/// matched samples, restricted to the Sakoe-Chiba band |i - j| <= w with
/// w = [`band_width`]`(band, n, m)`.
///
/// O(n w) time and memory; no allocation per cell. Ties in the backtrack
/// prefer the diagonal step, so identical series give the diagonal path.
/// Errors on different dimensions, a band outside (0, 1] or one too narrow
/// for the two lengths ([`AlignError::BandTooNarrow`] names both lengths and
/// the band).
pub fn dtw(a: &Series, b: &Series, band: f64) -> Result<Alignment, AlignError> {
    if a.dim() != b.dim() {
        return Err(AlignError::DimensionMismatch {
            what: "DTW: dimensions of the two series".into(),
            a: a.dim(),
            b: b.dim(),
        });
    }
    let (n, m) = (a.len(), b.len());
    let w = band_width(band, n, m)?;
    let t = fill(a, b, w);
    let cost = t.get(n - 1, m - 1);
    let mut path = Vec::with_capacity(n + m);
    let (mut i, mut j) = (n - 1, m - 1);
    path.push((i, j));
    while i > 0 || j > 0 {
        let diag = if i > 0 && j > 0 {
            t.get(i - 1, j - 1)
        } else {
            f64::INFINITY
        };
        let up = if i > 0 {
            t.get(i - 1, j)
        } else {
            f64::INFINITY
        };
        let left = if j > 0 {
            t.get(i, j - 1)
        } else {
            f64::INFINITY
        };
        if diag <= up && diag <= left {
            i -= 1;
            j -= 1;
        } else if up <= left {
            i -= 1;
        } else {
            j -= 1;
        }
        path.push((i, j));
    }
    path.reverse();
    Ok(Alignment { cost, path })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(v: &[f64]) -> Series {
        Series::new(v.to_vec(), 1).unwrap()
    }

    #[test]
    fn hand_computed_case() {
        // a = [0, 1, 2], b = [0, 2]: best path (0,0) (1,0)|(1,1) (2,1), cost 1.
        let r = dtw(&series(&[0.0, 1.0, 2.0]), &series(&[0.0, 2.0]), 1.0).unwrap();
        assert_eq!(r.cost, 1.0);
        assert_eq!(r.path.first(), Some(&(0, 0)));
        assert_eq!(r.path.last(), Some(&(2, 1)));
    }

    #[test]
    fn repeated_sample_is_absorbed() {
        let r = dtw(
            &series(&[0.0, 1.0, 1.0, 2.0]),
            &series(&[0.0, 1.0, 2.0]),
            1.0,
        )
        .unwrap();
        assert_eq!(r.cost, 0.0);
        assert_eq!(r.path, vec![(0, 0), (1, 1), (2, 1), (3, 2)]);
    }

    #[test]
    fn band_errors_name_lengths() {
        let a = series(&[0.0; 100]);
        let b = series(&[0.0; 80]);
        let e = dtw(&a, &b, 0.1).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("100") && msg.contains("80") && msg.contains("0.1"),
            "{msg}"
        );
        assert!(dtw(&a, &b, 0.2).is_ok());
        assert!(matches!(dtw(&a, &b, 0.0), Err(AlignError::InvalidBand(_))));
        assert!(matches!(dtw(&a, &b, 1.5), Err(AlignError::InvalidBand(_))));
        assert!(matches!(
            dtw(&a, &Series::new(vec![0.0; 4], 2).unwrap(), 1.0),
            Err(AlignError::DimensionMismatch { .. })
        ));
    }

    #[test]
    fn single_samples() {
        let r = dtw(&series(&[1.0]), &series(&[3.0, 1.0]), 1.0).unwrap();
        assert_eq!((r.cost, r.path.len()), (4.0, 2));
    }
}
