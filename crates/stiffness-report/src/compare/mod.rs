//! The page of `stiffness compare`: two learning runs side by side.
//!
//! A caller fills a [`CompareInput`] with each run's stiffness maps over its
//! own (t, s) grid and the two runs' summaries and settings as
//! [`CompareRow`]s; [`render_compare`] puts both runs on one grid
//! ([`common_grid`]: the runs' own axes when they agree, otherwise the denser
//! run's, the other run resampled bilinearly with [`resample`]), computes the
//! differences ([`Comparison`]) and returns one self-contained HTML page (no
//! script, nothing loaded from the network) with these figures, each also as
//! `figures/<name>.svg` ([`COMPARE_FIGURES`]):
//!
//! 1. `kp_t_norm_difference`: run A's and run B's `kp_t_norm` over (t, s) on
//!    one colour scale, and B - A on a diverging scale (white = no difference);
//! 2. `kp_s_norm_difference`: the same for `kp_s_norm`;
//! 3. `proximal_distal`: the mean stiffness of the proximal (s < 0.5) and
//!    distal (s >= 0.5) halves over t, both systems, run A solid, B dashed;
//! 4. `joint_stiffness`: the diagonal of Kp per joint variable, proximal and
//!    distal, both systems, run A solid, B dashed.
//!
//! Then the two summaries and the two settings tables side by side, with the
//! rows that differ highlighted.
//!
//! ```
//! use stiffness_report::compare::{CompareInput, CompareRow, Cell, render_compare};
//!
//! let mut input = CompareInput::example(12, 5);
//! input.summary = vec![CompareRow::new("fit_rmse", Cell::Number(0.01), Cell::Number(0.012))];
//! let page = render_compare(&input)?;
//! assert!(page.html.starts_with("<!DOCTYPE html>") && page.html.contains("fit_rmse"));
//! assert_eq!(page.files.len(), stiffness_report::compare::COMPARE_FIGURES.len());
//! // Run B is run A here: no difference anywhere.
//! assert_eq!(page.comparison.kp_t_norm.max_abs, 0.0);
//! # Ok::<(), stiffness_report::ReportError>(())
//! ```

mod figures;
mod grid;
mod page;

use serde::{Deserialize, Serialize};
use ts_grid::Grid;

pub use grid::{AxisSource, CommonGrid, MapDifference, common_grid, resample};

use crate::error::ReportError;

/// The file stems of the compare page's figures, in page order.
pub const COMPARE_FIGURES: [&str; 4] = [
    "kp_t_norm_difference",
    "kp_s_norm_difference",
    "proximal_distal",
    "joint_stiffness",
];

/// One learning run: its stiffness maps over its own grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompareRun {
    /// How the page names the run's source (e.g. its folder).
    pub name: String,
    /// The t values of its grid (normalised, increasing).
    pub grid_t: Vec<f64>,
    /// The s values of its grid (0 = base, 1 = tip, increasing).
    pub grid_s: Vec<f64>,
    /// Normalised time where its exploration phase ends, if known.
    pub explore_end: Option<f64>,
    /// Norm of Kp of the time-directed system (1/s²) over its grid.
    pub kp_t_norm: Grid<f64>,
    /// Norm of Kp of the arm-index-directed system over its grid.
    pub kp_s_norm: Grid<f64>,
    /// Diagonal of the time-directed Kp, one grid per joint variable (in the
    /// order of [`CompareInput::joint_names`]).
    pub kp_t_diag: Vec<Grid<f64>>,
    /// Diagonal of the arm-index-directed Kp, likewise.
    pub kp_s_diag: Vec<Grid<f64>>,
}

/// One value of a table row: missing (the run has no such key), a number or
/// text.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Cell {
    /// The run has no value under this name.
    Missing,
    /// A number.
    Number(f64),
    /// Anything else, as it is shown.
    Text(String),
}

/// One row of a side-by-side table: a name and each run's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompareRow {
    /// What the value is, e.g. `fit_rmse` or `--links`.
    pub name: String,
    /// Run A's value.
    pub a: Cell,
    /// Run B's value.
    pub b: Cell,
    /// A wall-clock time: differs between any two runs, so it is shown but
    /// never highlighted as a difference.
    pub timing: bool,
}

impl CompareRow {
    /// A row that is not a timing.
    pub fn new(name: impl Into<String>, a: Cell, b: Cell) -> Self {
        Self {
            name: name.into(),
            a,
            b,
            timing: false,
        }
    }

    /// Whether the two values differ (a number exactly, text as text; a
    /// value missing in one run differs).
    #[must_use]
    pub fn differs(&self) -> bool {
        self.a != self.b
    }

    /// `b - a` when both values are numbers.
    #[must_use]
    pub fn difference(&self) -> Option<f64> {
        match (&self.a, &self.b) {
            (Cell::Number(a), Cell::Number(b)) => Some(b - a),
            _ => None,
        }
    }
}

/// Everything the compare page shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompareInput {
    /// Page title.
    pub title: String,
    /// Names of the joint variables of the diagonals (e.g. theta_x, ..., dL).
    pub joint_names: Vec<String>,
    /// Unit label of kp_s_norm.
    pub kp_s_unit: String,
    /// Run A.
    pub a: CompareRun,
    /// Run B.
    pub b: CompareRun,
    /// The two summaries, row by row.
    pub summary: Vec<CompareRow>,
    /// The two runs' settings, row by row.
    pub settings: Vec<CompareRow>,
    /// Warnings about the comparison (e.g. different norms), shown at the top.
    pub warnings: Vec<String>,
}

/// The two runs on the common grid.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct OnGrid {
    pub kp_t_norm: Grid<f64>,
    pub kp_s_norm: Grid<f64>,
    pub kp_t_diag: Vec<Grid<f64>>,
    pub kp_s_diag: Vec<Grid<f64>>,
}

/// How the two runs differ on the common grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// The grid the maps are compared on.
    pub grid: CommonGrid,
    /// `kp_t_norm` of B minus that of A.
    pub kp_t_norm: MapDifference,
    /// `kp_s_norm` of B minus that of A.
    pub kp_s_norm: MapDifference,
}

/// A rendered compare page.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareReport {
    /// The page (self-contained, figures inline), e.g. `compare.html`.
    pub html: String,
    /// `figures/<name>.svg` per figure, in [`COMPARE_FIGURES`] order.
    pub files: Vec<(String, Vec<u8>)>,
    /// The numbers of the comparison (as the page shows them).
    pub comparison: Comparison,
}

fn check_run(side: &str, run: &CompareRun, joints: usize) -> Result<(), ReportError> {
    grid::check_axis(&format!("{side}.grid_t"), &run.grid_t)?;
    grid::check_axis(&format!("{side}.grid_s"), &run.grid_s)?;
    let shape = (run.grid_t.len(), run.grid_s.len());
    let mut maps = vec![
        ("kp_t_norm".to_string(), &run.kp_t_norm),
        ("kp_s_norm".to_string(), &run.kp_s_norm),
    ];
    for (name, diag) in [("kp_t_diag", &run.kp_t_diag), ("kp_s_diag", &run.kp_s_diag)] {
        if !diag.is_empty() && diag.len() != joints {
            return Err(ReportError::invalid(
                format!("{side}.{name}"),
                format!("{} grids for {joints} joint variables", diag.len()),
            ));
        }
        maps.extend(
            diag.iter()
                .enumerate()
                .map(|(k, g)| (format!("{name}[{k}]"), g)),
        );
    }
    for (name, map) in maps {
        if map.shape() != shape {
            return Err(ReportError::invalid(
                format!("{side}.{name}"),
                format!(
                    "{} x {} values for a grid of {} x {}",
                    map.nt(),
                    map.ns(),
                    shape.0,
                    shape.1
                ),
            ));
        }
        if let Some(((i, j), v)) = map.indexed().find(|(_, v)| !v.is_finite()) {
            return Err(ReportError::invalid(
                format!("{side}.{name}[{i}, {j}]"),
                format!("{v} is not a finite number"),
            ));
        }
    }
    if let Some(e) = run.explore_end
        && !e.is_finite()
    {
        return Err(ReportError::invalid(
            format!("{side}.explore_end"),
            "not a finite number",
        ));
    }
    Ok(())
}

/// Run `run`'s maps on `grid` (resampled unless its axes are the grid's).
fn on_grid(side: &str, run: &CompareRun, grid: &CommonGrid) -> Result<OnGrid, ReportError> {
    let from = (run.grid_t.as_slice(), run.grid_s.as_slice());
    let onto = (grid.t.as_slice(), grid.s.as_slice());
    let same = run.grid_t == grid.t && run.grid_s == grid.s;
    let map = |name: &str, g: &Grid<f64>| {
        if same {
            Ok(g.clone())
        } else {
            resample(&format!("{side}.{name}"), from, g, onto)
        }
    };
    let diag = |name: &str, d: &[Grid<f64>]| -> Result<Vec<Grid<f64>>, ReportError> {
        d.iter()
            .enumerate()
            .map(|(k, g)| map(&format!("{name}[{k}]"), g))
            .collect()
    };
    Ok(OnGrid {
        kp_t_norm: map("kp_t_norm", &run.kp_t_norm)?,
        kp_s_norm: map("kp_s_norm", &run.kp_s_norm)?,
        kp_t_diag: diag("kp_t_diag", &run.kp_t_diag)?,
        kp_s_diag: diag("kp_s_diag", &run.kp_s_diag)?,
    })
}

/// Validate `input`, put both runs on the common grid, compare them and
/// render the page.
///
/// # Errors
/// [`ReportError::Invalid`] naming the field when a grid axis is empty, not
/// finite or not increasing, a map does not match its grid or holds a
/// non-finite value, a diagonal list does not match the joint variables, or
/// the runs' axes span different ranges (they cannot be compared);
/// [`ReportError::Draw`] if the plotting library fails on a figure.
pub fn render_compare(input: &CompareInput) -> Result<CompareReport, ReportError> {
    let joints = input.joint_names.len();
    check_run("a", &input.a, joints)?;
    check_run("b", &input.b, joints)?;
    let grid = common_grid(
        (&input.a.grid_t, &input.a.grid_s),
        (&input.b.grid_t, &input.b.grid_s),
    )?;
    let a = on_grid("a", &input.a, &grid)?;
    let b = on_grid("b", &input.b, &grid)?;
    let (dt, kp_t_norm) = grid::difference(&grid, &a.kp_t_norm, &b.kp_t_norm);
    let (ds, kp_s_norm) = grid::difference(&grid, &a.kp_s_norm, &b.kp_s_norm);
    let comparison = Comparison {
        grid,
        kp_t_norm,
        kp_s_norm,
    };
    let maps = figures::Maps {
        input,
        grid: &comparison.grid,
        a: &a,
        b: &b,
        kp_t_difference: &dt,
        kp_s_difference: &ds,
    };
    let mut drawn = Vec::with_capacity(COMPARE_FIGURES.len());
    for spec in &figures::FIGURES {
        let svg = (spec.draw)(&maps).map_err(|e| ReportError::Draw {
            figure: spec.name.to_string(),
            message: e.0,
        })?;
        drawn.push((spec, svg));
    }
    let html = page::page(input, &comparison, &drawn);
    let files = drawn
        .into_iter()
        .map(|(spec, svg)| (format!("figures/{}.svg", spec.name), svg.into_bytes()))
        .collect();
    Ok(CompareReport {
        html,
        files,
        comparison,
    })
}

impl CompareInput {
    /// A small input for examples and tests: one synthetic run on an
    /// `nt x ns` grid compared with itself.
    #[must_use]
    pub fn example(nt: usize, ns: usize) -> Self {
        let axis = |n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| i as f64 / n.saturating_sub(1).max(1) as f64)
                .collect()
        };
        let (t, s) = (axis(nt), axis(ns));
        let field = |k: f64| {
            Grid::from_fn(nt, ns, |i, j| {
                1.0 + k * t[i] * t[i] * (1.0 + s[j]) + 0.5 * (6.0 * t[i] + k).sin().abs()
            })
        };
        let run = CompareRun {
            name: "run".into(),
            grid_t: t.clone(),
            grid_s: s.clone(),
            explore_end: Some(0.45),
            kp_t_norm: field(4.0),
            kp_s_norm: field(2.0),
            kp_t_diag: (0..4).map(|k| field(1.0 + k as f64)).collect(),
            kp_s_diag: (0..4).map(|k| field(0.5 + k as f64)).collect(),
        };
        Self {
            title: "Comparing two learning runs".into(),
            joint_names: ["theta_x", "theta_y", "theta_z", "dL"]
                .iter()
                .map(|n| (*n).to_string())
                .collect(),
            kp_s_unit: "1/(unit arm index)²".into(),
            a: CompareRun {
                name: "run-a".into(),
                ..run.clone()
            },
            b: CompareRun {
                name: "run-b".into(),
                ..run
            },
            summary: Vec::new(),
            settings: Vec::new(),
            warnings: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_on_different_grids_are_resampled_and_differences_found() {
        let mut input = CompareInput::example(20, 6);
        let other = CompareInput::example(31, 9);
        input.b = CompareRun {
            name: "b".into(),
            ..other.b
        };
        for g in input.b.kp_t_diag.iter_mut().chain([&mut input.b.kp_t_norm]) {
            g.iter_mut().for_each(|v| *v *= 2.0);
        }
        let page = render_compare(&input).unwrap();
        let c = &page.comparison;
        assert_eq!((c.grid.t.len(), c.grid.s.len()), (31, 9));
        assert_eq!(
            (c.grid.t_from, c.grid.s_from),
            (AxisSource::B, AxisSource::B)
        );
        // B doubled kp_t_norm: the mean difference is about the mean of A.
        assert!((c.kp_t_norm.mean_b - 2.0 * c.kp_t_norm.mean_a).abs() < 0.1 * c.kp_t_norm.mean_a);
        assert!(c.kp_t_norm.max_abs > 0.0 && c.kp_s_norm.max_abs < 0.2);
        assert_eq!(page.files.len(), COMPARE_FIGURES.len());
        for ((path, svg), name) in page.files.iter().zip(COMPARE_FIGURES) {
            assert_eq!(path, &format!("figures/{name}.svg"));
            let text = String::from_utf8_lossy(svg);
            assert!(text.contains("<svg") && !text.contains("NaN"), "{name}");
        }
        assert!(page.html.contains("resampled"), "the page says so");
    }

    #[test]
    fn bad_input_names_the_field() {
        let mut input = CompareInput::example(6, 4);
        *input.b.kp_s_norm.get_mut(2, 1).unwrap() = f64::NAN;
        let e = render_compare(&input).unwrap_err().to_string();
        assert!(e.contains("b.kp_s_norm[2, 1]"), "{e}");
        let mut input = CompareInput::example(6, 4);
        input.a.kp_t_diag.pop();
        let e = render_compare(&input).unwrap_err().to_string();
        assert!(e.contains("a.kp_t_diag"), "{e}");
        let mut input = CompareInput::example(6, 4);
        input.a.kp_t_norm = Grid::from_fn(6, 3, |_, _| 1.0);
        let e = render_compare(&input).unwrap_err().to_string();
        assert!(e.contains("a.kp_t_norm") && e.contains("6 x 3"), "{e}");
    }

    #[test]
    fn rows_differ_exactly() {
        let same = CompareRow::new("x", Cell::Number(1.0), Cell::Number(1.0));
        assert!(!same.differs() && same.difference() == Some(0.0));
        let other = CompareRow::new("x", Cell::Number(1.0), Cell::Missing);
        assert!(other.differs() && other.difference().is_none());
        let text = CompareRow::new("x", Cell::Text("a".into()), Cell::Text("b".into()));
        assert!(text.differs());
    }
}
