//! What the report is made from: plain numbers, no dependency on the pipeline.
//!
//! A caller (the `stiffness` command line, from a model learned by
//! `stiffness-learn`, or anyone else) fills a [`ReportInput`]; this crate turns
//! it into figures and one HTML page. Every field over the (t, s) grid is a
//! [`Grid<f64>`] with `grid_t.len()` rows and `grid_s.len()` columns.

use serde::{Deserialize, Serialize};
use ts_grid::Grid;

/// One labelled value of a table on the page (the summary, the settings).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Row {
    /// What the value is, e.g. `fit_rmse` or `smoother.kind`.
    pub name: String,
    /// The value as it is shown (the caller formats it; long values are cut).
    pub value: String,
}

impl Row {
    /// A row from anything printable.
    pub fn new(name: impl Into<String>, value: impl std::fmt::Display) -> Self {
        Self {
            name: name.into(),
            value: value.to_string(),
        }
    }
}

/// One joint variable (theta_x, theta_y, theta_z or dL) over the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointVariable {
    /// Name, e.g. "theta_y".
    pub name: String,
    /// Unit, e.g. "rad" or "m".
    pub unit: String,
    /// GMR mean over the grid.
    pub mean: Grid<f64>,
    /// GMR standard deviation (square root of the conditional variance) over the grid.
    pub std: Grid<f64>,
    /// Each demonstration's smoothed surface over the same grid (one grid per demo).
    pub demos: Vec<Grid<f64>>,
}

/// A Gaussian component projected on the (t, s) plane, for drawing its ellipse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ellipse2 {
    /// Mean (t, s).
    pub mean: [f64; 2],
    /// Covariance [[tt, ts], [ts, ss]].
    pub cov: [[f64; 2]; 2],
    /// Mixing weight.
    pub weight: f64,
}

/// Positions of points along the arm at one instant (base first).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmSnapshot {
    /// Normalised task time t in [0, 1].
    pub t: f64,
    /// Points along the arm, base first, in metres.
    pub points: Vec<[f64; 3]>,
    /// Optional scalar per point (e.g. kp_t_norm at that s) used for colouring; empty if none.
    pub stiffness: Vec<f64>,
}

/// One demonstration's recorded markers over time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemoMarkers {
    /// Demo id as in DEMOS.csv.
    pub id: i64,
    /// Normalised time of each sample.
    pub t: Vec<f64>,
    /// `markers[sample][marker]` = (x, y, z) in metres, marker 0 at the base.
    pub markers: Vec<Vec<[f64; 3]>>,
}

/// Everything the report shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportInput {
    /// Page title.
    pub title: String,
    /// The summary numbers of the run, shown as a table (empty: "None given.").
    pub summary: Vec<Row>,
    /// Settings used (links, components, smoother, horizon, r, ...), shown as a table.
    pub settings: Vec<Row>,
    /// The t values of the grid (normalised, increasing).
    pub grid_t: Vec<f64>,
    /// The s values of the grid (0 = base, 1 = tip, increasing).
    pub grid_s: Vec<f64>,
    /// Mean task duration in seconds (to label time axes in seconds as well).
    pub duration_s: f64,
    /// The recorded demonstrations.
    pub demos: Vec<DemoMarkers>,
    /// The four joint variables: GMR mean, std, and the demos' surfaces.
    pub joints: Vec<JointVariable>,
    /// GMM components projected on (t, s).
    pub components: Vec<Ellipse2>,
    /// Spectral norm of Kp of the time-directed system (1/s²), over the grid.
    pub kp_t_norm: Grid<f64>,
    /// Spectral norm of Kp of the arm-index-directed system, over the grid.
    pub kp_s_norm: Grid<f64>,
    /// Unit label of kp_s_norm (e.g. "1/s²" or "per unit s²").
    pub kp_s_unit: String,
    /// Mean arm shape (from the GMR mean) at several times, coloured by kp_t_norm.
    pub arm_snapshots: Vec<ArmSnapshot>,
    /// The learned controller's reproduction over time (markers or points along the arm).
    pub reproduction: Vec<ArmSnapshot>,
    /// Normalised time where the exploration phase is believed to end, if known (drawn as a line).
    pub explore_end: Option<f64>,
    /// What the run warned about (one sentence each), shown in a box at the
    /// top of the page; empty: no box.
    #[serde(default)]
    pub warnings: Vec<String>,
}
