//! One (t, s) grid for two runs: the common grid, bilinear resampling onto
//! it, and the differences of two maps on it.

use serde::{Deserialize, Serialize};
use ts_grid::Grid;

use crate::error::ReportError;

/// Two axis values closer than this are the same value.
const SAME: f64 = 1e-12;
/// Two axis ends closer than this fraction of the axis' width are the same end.
const SAME_END: f64 = 1e-9;

/// Which run an axis of the common grid comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AxisSource {
    /// Both runs have this axis (no resampling along it).
    Both,
    /// Run A's axis (it has more values): run B is resampled along it.
    A,
    /// Run B's axis: run A is resampled along it.
    B,
}

impl AxisSource {
    /// `both`, `a` or `b`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Both => "both",
            Self::A => "a",
            Self::B => "b",
        }
    }
}

/// The grid both runs are compared on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CommonGrid {
    /// Its t values (normalised task time, increasing).
    pub t: Vec<f64>,
    /// Its s values (0 = base, 1 = tip, increasing).
    pub s: Vec<f64>,
    /// Where the t axis comes from.
    pub t_from: AxisSource,
    /// Where the s axis comes from.
    pub s_from: AxisSource,
}

impl CommonGrid {
    /// Whether run A's maps are interpolated onto the grid.
    #[must_use]
    pub fn resamples_a(&self) -> bool {
        self.t_from == AxisSource::B || self.s_from == AxisSource::B
    }

    /// Whether run B's maps are interpolated onto the grid.
    #[must_use]
    pub fn resamples_b(&self) -> bool {
        self.t_from == AxisSource::A || self.s_from == AxisSource::A
    }
}

/// Check that `axis` (the field `field`) is non-empty, finite and strictly
/// increasing.
pub(crate) fn check_axis(field: &str, axis: &[f64]) -> Result<(), ReportError> {
    if axis.is_empty() {
        return Err(ReportError::invalid(field, "no values"));
    }
    if let Some(i) = axis.iter().position(|v| !v.is_finite()) {
        return Err(ReportError::invalid(
            format!("{field}[{i}]"),
            "not a finite number",
        ));
    }
    if let Some(i) = axis.windows(2).position(|w| w[1] <= w[0]) {
        return Err(ReportError::invalid(
            format!("{field}[{}]", i + 1),
            "not greater than the value before it",
        ));
    }
    Ok(())
}

fn same_axis(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= SAME)
}

/// The axis both runs are compared on, and where it comes from: the runs'
/// own axis when they agree, otherwise the one with more values (run A's on a
/// tie). Axes that do not span the same range cannot be compared: an error
/// naming `name` (`t` or `s`) and both ranges.
fn common_axis(name: &str, a: &[f64], b: &[f64]) -> Result<(Vec<f64>, AxisSource), ReportError> {
    if same_axis(a, b) {
        return Ok((a.to_vec(), AxisSource::Both));
    }
    let (a0, a1, b0, b1) = (a[0], a[a.len() - 1], b[0], b[b.len() - 1]);
    let width = (a1 - a0).abs().max((b1 - b0).abs());
    let tol = SAME_END * width.max(SAME);
    if a.len() < 2 || b.len() < 2 || (a0 - b0).abs() > tol || (a1 - b1).abs() > tol {
        return Err(ReportError::invalid(
            format!("grid_{name}"),
            format!(
                "run A's {name} axis spans [{a0}, {a1}] with {} values, run B's [{b0}, {b1}] with \
                 {}: the runs cover different ranges of {name} and cannot be compared",
                a.len(),
                b.len()
            ),
        ));
    }
    if b.len() > a.len() {
        Ok((b.to_vec(), AxisSource::B))
    } else {
        Ok((a.to_vec(), AxisSource::A))
    }
}

/// The common grid of two runs' axes (see [`AxisSource`]): each axis is kept
/// when both runs share it and is otherwise the denser run's.
///
/// # Errors
/// [`ReportError::Invalid`] when an axis is empty, not finite or not
/// increasing, or when the runs' axes span different ranges.
pub fn common_grid(
    (a_t, a_s): (&[f64], &[f64]),
    (b_t, b_s): (&[f64], &[f64]),
) -> Result<CommonGrid, ReportError> {
    check_axis("a.grid_t", a_t)?;
    check_axis("a.grid_s", a_s)?;
    check_axis("b.grid_t", b_t)?;
    check_axis("b.grid_s", b_s)?;
    let (t, t_from) = common_axis("t", a_t, b_t)?;
    let (s, s_from) = common_axis("s", a_s, b_s)?;
    Ok(CommonGrid {
        t,
        s,
        t_from,
        s_from,
    })
}

/// For each value of `onto`, the index `i` of the cell of `from` it lies in
/// and its weight `w` in [0, 1]: the value is `(1 - w) from[i] + w from[i + 1]`
/// (`i + 1` clamped to the last index; values outside `from` are clamped to
/// its ends). `from` has at least one value and increases.
fn brackets(from: &[f64], onto: &[f64]) -> Vec<(usize, f64)> {
    let last = from.len() - 1;
    onto.iter()
        .map(|&x| {
            if last == 0 || x <= from[0] {
                return (0, 0.0);
            }
            if x >= from[last] {
                return (last, 0.0);
            }
            // from[i] <= x < from[i + 1]
            let i = from.partition_point(|&v| v <= x) - 1;
            let w = (x - from[i]) / (from[i + 1] - from[i]);
            (i, w.clamp(0.0, 1.0))
        })
        .collect()
}

/// `values` over the grid `(from_t, from_s)` resampled bilinearly onto the
/// grid `(onto_t, onto_s)`: exact at shared grid points, linear in t and in s
/// in between, constant beyond the ends of `from`.
///
/// # Errors
/// [`ReportError::Invalid`] naming `field` when an axis is empty, not finite
/// or not increasing, or `values` is not `from_t.len() x from_s.len()`.
pub fn resample(
    field: &str,
    (from_t, from_s): (&[f64], &[f64]),
    values: &Grid<f64>,
    (onto_t, onto_s): (&[f64], &[f64]),
) -> Result<Grid<f64>, ReportError> {
    check_axis(&format!("{field}: t axis"), from_t)?;
    check_axis(&format!("{field}: s axis"), from_s)?;
    check_axis(&format!("{field}: t axis to resample onto"), onto_t)?;
    check_axis(&format!("{field}: s axis to resample onto"), onto_s)?;
    if values.shape() != (from_t.len(), from_s.len()) {
        return Err(ReportError::invalid(
            field,
            format!(
                "{} x {} values for a grid of {} x {}",
                values.nt(),
                values.ns(),
                from_t.len(),
                from_s.len()
            ),
        ));
    }
    let (bt, bs) = (brackets(from_t, onto_t), brackets(from_s, onto_s));
    let (lt, ls) = (from_t.len() - 1, from_s.len() - 1);
    let v = |i: usize, j: usize| *values.at(i.min(lt), j.min(ls));
    Ok(Grid::from_fn(onto_t.len(), onto_s.len(), |p, q| {
        let ((i, u), (j, w)) = (bt[p], bs[q]);
        let lerp = |x: f64, y: f64, f: f64| if f == 0.0 { x } else { x + f * (y - x) };
        let lo = lerp(v(i, j), v(i, j + 1), w);
        let hi = lerp(v(i + 1, j), v(i + 1, j + 1), w);
        lerp(lo, hi, u)
    }))
}

/// How two maps on the common grid differ: `b - a` at every grid point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapDifference {
    /// Largest |b - a| over the grid.
    pub max_abs: f64,
    /// Mean |b - a| over the grid.
    pub mean_abs: f64,
    /// The grid point (t, s) of the largest |b - a| (the first one on ties).
    pub max_at: [f64; 2],
    /// Mean of run A's map over the grid.
    pub mean_a: f64,
    /// Mean of run B's map over the grid.
    pub mean_b: f64,
}

/// The difference `b - a` of two maps on `grid`, and its summary numbers.
/// Both maps are on the grid and finite (checked before).
pub(crate) fn difference(
    grid: &CommonGrid,
    a: &Grid<f64>,
    b: &Grid<f64>,
) -> (Grid<f64>, MapDifference) {
    let d = Grid::from_fn(a.nt(), a.ns(), |i, j| b.at(i, j) - a.at(i, j));
    let n = d.len().max(1) as f64;
    let (mut best, mut at) = (-1.0, (0, 0));
    for ((i, j), v) in d.indexed() {
        if v.abs() > best {
            best = v.abs();
            at = (i, j);
        }
    }
    let summary = MapDifference {
        max_abs: best.max(0.0),
        mean_abs: d.iter().map(|v| v.abs()).sum::<f64>() / n,
        max_at: [
            grid.t.get(at.0).copied().unwrap_or(0.0),
            grid.s.get(at.1).copied().unwrap_or(0.0),
        ],
        mean_a: a.iter().sum::<f64>() / n,
        mean_b: b.iter().sum::<f64>() / n,
    };
    (d, summary)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn axis(n: usize) -> Vec<f64> {
        (0..n).map(|i| i as f64 / (n - 1) as f64).collect()
    }

    #[test]
    fn equal_axes_are_kept_and_the_denser_axis_wins() {
        let g = common_grid((&axis(5), &axis(4)), (&axis(5), &axis(4))).unwrap();
        assert_eq!((g.t_from, g.s_from), (AxisSource::Both, AxisSource::Both));
        assert!(!g.resamples_a() && !g.resamples_b());
        let g = common_grid((&axis(9), &axis(4)), (&axis(5), &axis(6))).unwrap();
        assert_eq!((g.t_from, g.s_from), (AxisSource::A, AxisSource::B));
        assert_eq!((g.t.len(), g.s.len()), (9, 6));
        assert!(g.resamples_a() && g.resamples_b());
    }

    #[test]
    fn axes_over_different_ranges_are_refused() {
        let short: Vec<f64> = axis(4).iter().map(|v| 0.8 * v).collect();
        let e = common_grid((&axis(5), &axis(4)), (&axis(5), &short))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("grid_s") && e.contains("cannot be compared"),
            "{e}"
        );
        let e = common_grid((&[0.0, 0.0], &axis(4)), (&axis(5), &axis(4))).unwrap_err();
        assert!(e.to_string().contains("a.grid_t[1]"), "{e}");
    }

    #[test]
    fn resampling_is_exact_on_shared_points_and_linear_between() {
        let (t, s) = (axis(3), axis(3));
        // A plane: bilinear interpolation reproduces it everywhere.
        let plane = Grid::from_fn(3, 3, |i, j| 2.0 * t[i] - 3.0 * s[j] + 1.0);
        let (ft, fs) = (axis(7), axis(5));
        let r = resample("x", (&t, &s), &plane, (&ft, &fs)).unwrap();
        for ((i, j), v) in r.indexed() {
            assert!((v - (2.0 * ft[i] - 3.0 * fs[j] + 1.0)).abs() < 1e-12);
        }
        let same = resample("x", (&t, &s), &plane, (&t, &s)).unwrap();
        assert_eq!(same, plane);
        let bad = Grid::from_fn(2, 3, |_, _| 0.0);
        let e = resample("kp", (&t, &s), &bad, (&ft, &fs)).unwrap_err();
        assert!(e.to_string().contains("kp"), "{e}");
    }

    proptest! {
        /// Resampled values stay within the range of the four corners of their
        /// cell, so within the range of the map.
        #[test]
        fn resampling_stays_in_range(
            values in proptest::collection::vec(-1e6f64..1e6, 12),
            nt in 2usize..20,
            ns in 2usize..20,
        ) {
            let g = Grid::new(4, 3, values).unwrap();
            let r = resample("x", (&axis(4), &axis(3)), &g, (&axis(nt), &axis(ns))).unwrap();
            let lo = g.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = g.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            for v in r.iter() {
                prop_assert!(v.is_finite() && *v >= lo - 1e-6 && *v <= hi + 1e-6);
            }
        }
    }

    #[test]
    fn differences_of_a_map_with_itself_are_zero() {
        let grid = common_grid((&axis(3), &axis(2)), (&axis(3), &axis(2))).unwrap();
        let a = Grid::from_fn(3, 2, |i, j| (i * 2 + j) as f64);
        let (d, s) = difference(&grid, &a, &a);
        assert!(d.iter().all(|v| *v == 0.0));
        assert_eq!((s.max_abs, s.mean_abs), (0.0, 0.0));
        let mut b = a.clone();
        *b.get_mut(2, 1).unwrap() += 4.0;
        let (_, s) = difference(&grid, &a, &b);
        assert_eq!(
            (s.max_abs, s.mean_abs, s.max_at),
            (4.0, 4.0 / 6.0, [1.0, 1.0])
        );
        assert!((s.mean_b - s.mean_a - 4.0 / 6.0).abs() < 1e-12);
    }
}
