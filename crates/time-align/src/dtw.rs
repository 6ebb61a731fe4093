//! Dynamic time warping with a Sakoe-Chiba band.

use crate::{AlignError, Series};

/// Default Sakoe-Chiba band: 0.2 of the longer series' length on either side
/// of the diagonal. Wide enough for phases that start up to a fifth of the
/// task apart (the arm recordings of docs/time-align.md: 0.1 was too narrow
/// for the wider-spread ones), narrow enough to forbid matching the start of
/// one series with the end of another.
pub const DEFAULT_BAND: f64 = 0.2;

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

/// Runs the banded recursion row by row with two rolling rows, handing each
/// finished row i (cells lo(i)..=hi(i)) to `on_row`; returns D(n-1, m-1).
fn sweep(a: &Series, b: &Series, w: usize, mut on_row: impl FnMut(usize, &[f64])) -> f64 {
    let (n, m) = (a.len(), b.len());
    let width = (2 * w + 1).min(m);
    let inf = f64::INFINITY;
    let (mut prev, mut row) = (vec![inf; width], vec![inf; width]);
    let (mut plo, mut phi) = (1usize, 0usize); // empty previous row
    for i in 0..n {
        let (lo, hi) = (i.saturating_sub(w), (i + w).min(m - 1));
        let ai = a.row(i);
        let prev_at = |j: usize| -> f64 {
            if j >= plo && j <= phi {
                prev[j - plo]
            } else {
                inf
            }
        };
        let mut left = inf;
        for j in lo..=hi {
            let c = squared_distance(ai, b.row(j));
            let best = if i == 0 && j == 0 {
                0.0
            } else {
                let diag = if j > 0 { prev_at(j - 1) } else { inf };
                diag.min(prev_at(j)).min(left)
            };
            left = c + best;
            row[j - lo] = left;
        }
        on_row(i, &row[..=hi - lo]);
        std::mem::swap(&mut prev, &mut row);
        (plo, phi) = (lo, hi);
    }
    prev[m - 1 - plo]
}

fn fill(a: &Series, b: &Series, w: usize) -> Table {
    let (n, m) = (a.len(), b.len());
    let stride = (2 * w + 1).min(m);
    let mut cells = vec![f64::INFINITY; n * stride];
    sweep(a, b, w, |i, row| {
        cells[i * stride..i * stride + row.len()].copy_from_slice(row);
    });
    Table {
        w,
        m,
        stride,
        cells,
    }
}

fn check_pair(a: &Series, b: &Series, band: f64) -> Result<usize, AlignError> {
    if a.dim() != b.dim() {
        return Err(AlignError::DimensionMismatch {
            what: "DTW: dimensions of the two series".into(),
            a: a.dim(),
            b: b.dim(),
        });
    }
    band_width(band, a.len(), b.len())
}

/// The cost of [`dtw`] without the path: O(w) memory (two rows of the band).
pub fn dtw_cost(a: &Series, b: &Series, band: f64) -> Result<f64, AlignError> {
    let w = check_pair(a, b, band)?;
    Ok(sweep(a, b, w, |_, _| {}))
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
    let w = check_pair(a, b, band)?;
    let (n, m) = (a.len(), b.len());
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
        let c = dtw_cost(&series(&[0.0, 1.0, 2.0]), &series(&[0.0, 2.0]), 1.0).unwrap();
        assert_eq!(c, 1.0);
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
