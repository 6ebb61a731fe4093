#![doc = include_str!("../README.md")]
//!
//! ## API
//!
//! A `Grid<T>` always holds exactly `nt * ns` values: the constructors
//! ([`Grid::new`], [`Grid::from_fn`], [`Grid::from_rows`],
//! [`Grid::from_cols`]) check it and fail with a [`GridError`]; the fields are
//! private, and every view ([`Grid::row`], [`Grid::col`], [`Grid::rows`],
//! [`Grid::cols`], [`Grid::iter`], [`Grid::indexed`]) follows the same
//! row-major layout. Indexing out of range panics like slice indexing does
//! ([`Grid::at`], `grid[(i, j)]`); [`Grid::get`] returns `None` instead.
#![deny(missing_docs)]

use std::fmt;

/// Why a grid could not be built.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GridError {
    /// The number of values is not `nt * ns`.
    Length {
        /// Rows (t values).
        nt: usize,
        /// Columns (s values).
        ns: usize,
        /// Values given.
        got: usize,
    },
    /// Rows or columns of different lengths were given.
    Ragged {
        /// Index of the first row (or column) whose length differs.
        index: usize,
        /// Its length.
        got: usize,
        /// The length of the first one.
        expected: usize,
    },
    /// `nt * ns` does not fit in `usize`.
    TooLarge {
        /// Rows (t values).
        nt: usize,
        /// Columns (s values).
        ns: usize,
    },
}

impl fmt::Display for GridError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Length { nt, ns, got } => write!(
                f,
                "a {nt} x {ns} grid needs {} values, got {got}",
                nt.saturating_mul(*ns)
            ),
            Self::Ragged {
                index,
                got,
                expected,
            } => write!(
                f,
                "line {index} has {got} values where the first has {expected}"
            ),
            Self::TooLarge { nt, ns } => write!(f, "a {nt} x {ns} grid is too large"),
        }
    }
}

impl std::error::Error for GridError {}

/// `nt x ns` values, row-major over (t index, s index).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        try_from = "RawGrid<T>",
        bound(deserialize = "T: serde::Deserialize<'de>")
    )
)]
pub struct Grid<T> {
    nt: usize,
    ns: usize,
    values: Vec<T>,
}

/// The serialised form, checked into a [`Grid`] on read.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct RawGrid<T> {
    nt: usize,
    ns: usize,
    values: Vec<T>,
}

#[cfg(feature = "serde")]
impl<T> TryFrom<RawGrid<T>> for Grid<T> {
    type Error = GridError;

    fn try_from(raw: RawGrid<T>) -> Result<Self, GridError> {
        Grid::new(raw.nt, raw.ns, raw.values)
    }
}

fn cells(nt: usize, ns: usize) -> Result<usize, GridError> {
    nt.checked_mul(ns).ok_or(GridError::TooLarge { nt, ns })
}

impl<T> Grid<T> {
    /// A grid from its values in row-major order (`values[i * ns + j]` is the
    /// value at t index `i`, s index `j`).
    ///
    /// # Errors
    /// [`GridError::Length`] unless there are exactly `nt * ns` values.
    pub fn new(nt: usize, ns: usize, values: Vec<T>) -> Result<Self, GridError> {
        if values.len() != cells(nt, ns)? {
            return Err(GridError::Length {
                nt,
                ns,
                got: values.len(),
            });
        }
        Ok(Self { nt, ns, values })
    }

    /// A grid whose value at (i, j) is `f(i, j)`, evaluated row by row.
    pub fn from_fn(nt: usize, ns: usize, mut f: impl FnMut(usize, usize) -> T) -> Self {
        let mut values = Vec::with_capacity(nt.saturating_mul(ns));
        for i in 0..nt {
            for j in 0..ns {
                values.push(f(i, j));
            }
        }
        Self { nt, ns, values }
    }

    /// A grid from its rows (one per t value, each with one value per s).
    ///
    /// # Errors
    /// [`GridError::Ragged`] if the rows differ in length.
    pub fn from_rows(rows: Vec<Vec<T>>) -> Result<Self, GridError> {
        let nt = rows.len();
        let ns = rows.first().map_or(0, Vec::len);
        if let Some((index, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != ns) {
            return Err(GridError::Ragged {
                index,
                got: r.len(),
                expected: ns,
            });
        }
        let values = rows.into_iter().flatten().collect();
        Ok(Self { nt, ns, values })
    }

    /// A grid from its columns (one per s value, each with one value per t).
    ///
    /// # Errors
    /// [`GridError::Ragged`] if the columns differ in length.
    pub fn from_cols(cols: Vec<Vec<T>>) -> Result<Self, GridError> {
        let ns = cols.len();
        let nt = cols.first().map_or(0, Vec::len);
        if let Some((index, c)) = cols.iter().enumerate().find(|(_, c)| c.len() != nt) {
            return Err(GridError::Ragged {
                index,
                got: c.len(),
                expected: nt,
            });
        }
        let mut iters: Vec<std::vec::IntoIter<T>> = cols.into_iter().map(Vec::into_iter).collect();
        let mut values = Vec::with_capacity(nt * ns);
        for _ in 0..nt {
            for it in &mut iters {
                values.extend(it.next());
            }
        }
        Ok(Self { nt, ns, values })
    }

    /// Number of rows (t values).
    pub fn nt(&self) -> usize {
        self.nt
    }

    /// Number of columns (s values).
    pub fn ns(&self) -> usize {
        self.ns
    }

    /// `(nt, ns)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.nt, self.ns)
    }

    /// Number of values, `nt * ns`.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether the grid has no value (`nt` or `ns` is 0).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The value at t index `i`, s index `j`, or `None` out of range.
    pub fn get(&self, i: usize, j: usize) -> Option<&T> {
        if i < self.nt && j < self.ns {
            self.values.get(i * self.ns + j)
        } else {
            None
        }
    }

    /// The value at t index `i`, s index `j`.
    ///
    /// # Panics
    /// If `i >= nt` or `j >= ns`, like slice indexing.
    pub fn at(&self, i: usize, j: usize) -> &T {
        match self.get(i, j) {
            Some(v) => v,
            None => panic!(
                "grid index ({i}, {j}) out of range for a {} x {} grid",
                self.nt, self.ns
            ),
        }
    }

    /// Mutable access to the value at (i, j), or `None` out of range.
    pub fn get_mut(&mut self, i: usize, j: usize) -> Option<&mut T> {
        if i < self.nt && j < self.ns {
            self.values.get_mut(i * self.ns + j)
        } else {
            None
        }
    }

    /// Row `i`: the values at every s for the t index `i`.
    ///
    /// # Panics
    /// If `i >= nt`.
    pub fn row(&self, i: usize) -> &[T] {
        assert!(
            i < self.nt,
            "row {i} out of range for a grid with {} rows",
            self.nt
        );
        &self.values[i * self.ns..(i + 1) * self.ns]
    }

    /// Column `j`: the values at every t for the s index `j`, in t order.
    ///
    /// # Panics
    /// If `j >= ns`.
    pub fn col(&self, j: usize) -> Column<'_, T> {
        assert!(
            j < self.ns,
            "column {j} out of range for a grid with {} columns",
            self.ns
        );
        Column {
            inner: self
                .values
                .get(j..)
                .unwrap_or_default()
                .iter()
                .step_by(self.ns),
        }
    }

    /// The rows in t order.
    pub fn rows(&self) -> impl ExactSizeIterator<Item = &[T]> + DoubleEndedIterator {
        // `max(1)`: chunks of size 0 are not allowed; with ns = 0 there are no values.
        self.values
            .chunks_exact(self.ns.max(1))
            .take(if self.ns == 0 { 0 } else { self.nt })
    }

    /// The columns in s order.
    pub fn cols(&self) -> impl ExactSizeIterator<Item = Column<'_, T>> + DoubleEndedIterator {
        (0..self.ns).map(move |j| self.col(j))
    }

    /// Every value in row-major order.
    pub fn iter(&self) -> std::slice::Iter<'_, T> {
        self.values.iter()
    }

    /// Every value with its (t index, s index), in row-major order.
    pub fn indexed(&self) -> impl ExactSizeIterator<Item = ((usize, usize), &T)> {
        let ns = self.ns.max(1);
        self.values
            .iter()
            .enumerate()
            .map(move |(k, v)| ((k / ns, k % ns), v))
    }

    /// Every value, mutably, in row-major order (the shape cannot change).
    pub fn iter_mut(&mut self) -> std::slice::IterMut<'_, T> {
        self.values.iter_mut()
    }

    /// The values, row-major.
    pub fn as_slice(&self) -> &[T] {
        &self.values
    }

    /// The values, row-major.
    pub fn into_vec(self) -> Vec<T> {
        self.values
    }

    /// A grid of the same shape with `f` applied to every value.
    pub fn map<U>(&self, f: impl FnMut(&T) -> U) -> Grid<U> {
        Grid {
            nt: self.nt,
            ns: self.ns,
            values: self.values.iter().map(f).collect(),
        }
    }

    /// A grid of the same shape with `f` applied to every value and its
    /// (t index, s index).
    pub fn map_indexed<U>(&self, mut f: impl FnMut(usize, usize, &T) -> U) -> Grid<U> {
        Grid {
            nt: self.nt,
            ns: self.ns,
            values: self.indexed().map(|((i, j), v)| f(i, j, v)).collect(),
        }
    }
}

impl<T> std::ops::Index<(usize, usize)> for Grid<T> {
    type Output = T;

    /// `grid[(i, j)]` is [`Grid::at`].
    fn index(&self, (i, j): (usize, usize)) -> &T {
        self.at(i, j)
    }
}

impl<'a, T> IntoIterator for &'a Grid<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;

    fn into_iter(self) -> Self::IntoIter {
        self.values.iter()
    }
}

/// The values of one column of a [`Grid`] (one s index), in t order.
#[derive(Debug, Clone)]
pub struct Column<'a, T> {
    inner: std::iter::StepBy<std::slice::Iter<'a, T>>,
}

impl<'a, T> Iterator for Column<'a, T> {
    type Item = &'a T;

    fn next(&mut self) -> Option<&'a T> {
        self.inner.next()
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        self.inner.size_hint()
    }
}

impl<T> ExactSizeIterator for Column<'_, T> {}

impl<T> DoubleEndedIterator for Column<'_, T> {
    fn next_back(&mut self) -> Option<Self::Item> {
        self.inner.next_back()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Grid<usize> {
        Grid::from_fn(4, 3, |i, j| 10 * i + j)
    }

    #[test]
    fn layout_is_row_major_over_t_then_s() {
        let g = sample();
        assert_eq!(g.shape(), (4, 3));
        assert_eq!(g.len(), 12);
        assert_eq!(g.as_slice()[..4], [0, 1, 2, 10]);
        for i in 0..4 {
            for j in 0..3 {
                assert_eq!(*g.at(i, j), 10 * i + j);
                assert_eq!(g[(i, j)], 10 * i + j);
                assert_eq!(g.row(i)[j], 10 * i + j);
            }
        }
        assert_eq!(g.get(4, 0), None);
        assert_eq!(g.get(0, 3), None);
        let mut h = g.clone();
        *h.get_mut(3, 2).unwrap() = 0;
        h.iter_mut().for_each(|v| *v += 1);
        assert_eq!((h[(3, 2)], h[(3, 1)]), (1, 32));
        assert!(h.get_mut(4, 0).is_none());
    }

    #[test]
    fn rows_and_columns_agree_with_at() {
        let g = sample();
        let rows: Vec<Vec<usize>> = g.rows().map(<[usize]>::to_vec).collect();
        assert_eq!(rows.len(), 4);
        assert_eq!(Grid::from_rows(rows).unwrap(), g);
        let cols: Vec<Vec<usize>> = g.cols().map(|c| c.copied().collect()).collect();
        assert_eq!(cols[2], vec![2, 12, 22, 32]);
        assert_eq!(g.col(1).len(), 4);
        assert_eq!(g.col(1).next_back(), Some(&31));
        assert_eq!(Grid::from_cols(cols).unwrap(), g);
        let idx: Vec<(usize, usize)> = g.indexed().map(|(ij, _)| ij).collect();
        assert_eq!(idx[4], (1, 1));
        assert_eq!(
            g.map_indexed(|i, j, v| v - 10 * i - j),
            Grid::from_fn(4, 3, |_, _| 0)
        );
    }

    #[test]
    fn constructors_check_the_shape() {
        assert_eq!(
            Grid::new(2, 3, vec![0; 5]),
            Err(GridError::Length {
                nt: 2,
                ns: 3,
                got: 5
            })
        );
        assert!(Grid::new(2, 3, vec![0; 6]).is_ok());
        assert!(matches!(
            Grid::from_rows(vec![vec![1, 2], vec![3]]),
            Err(GridError::Ragged {
                index: 1,
                got: 1,
                expected: 2
            })
        ));
        assert!(Grid::from_cols(vec![vec![1], vec![2, 3]]).is_err());
        assert!(matches!(
            Grid::<u8>::new(usize::MAX, 2, vec![]),
            Err(GridError::TooLarge { .. })
        ));
        let e = Grid::new(2, 2, vec![1]).unwrap_err().to_string();
        assert!(e.contains("2 x 2") && e.contains("got 1"), "{e}");
    }

    #[test]
    fn empty_grids_have_no_rows_or_values() {
        let g: Grid<f64> = Grid::from_fn(3, 0, |_, _| 1.0);
        assert!(g.is_empty());
        assert_eq!(g.rows().count(), 0);
        assert_eq!(g.cols().count(), 0);
        let g: Grid<f64> = Grid::from_fn(0, 2, |_, _| 1.0);
        assert_eq!(g.rows().count(), 0);
        assert_eq!(g.cols().map(|c| c.count()).sum::<usize>(), 0);
    }

    #[test]
    #[should_panic(expected = "out of range")]
    fn at_out_of_range_panics_with_the_shape() {
        let _ = sample().at(0, 3);
    }

    #[cfg(feature = "serde")]
    #[test]
    fn serde_round_trip_and_checked_read() {
        let g = sample();
        let text = serde_json::to_string(&g).unwrap();
        assert!(
            text.starts_with(r#"{"nt":4,"ns":3,"values":[0,1,2,10"#),
            "{text}"
        );
        let back: Grid<usize> = serde_json::from_str(&text).unwrap();
        assert_eq!(back, g);
        let bad = r#"{"nt":2,"ns":2,"values":[1,2,3]}"#;
        let e = serde_json::from_str::<Grid<usize>>(bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("needs 4 values"), "{e}");
    }
}

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
