//! What the report is made from: plain numbers, no dependency on the pipeline.
//!
//! `stiffness-learn` (or anyone else) fills a [`ReportInput`]; this crate turns
//! it into figures and one HTML page. All grids are row-major over
//! (t index, s index): `values[i_t * ns + j_s]`.

use serde::{Deserialize, Serialize};

/// A scalar field sampled on the regular (t, s) grid of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Number of t samples (rows).
    pub nt: usize,
    /// Number of s samples (columns).
    pub ns: usize,
    /// `nt * ns` values, row-major: `values[i_t * ns + j_s]`.
    pub values: Vec<f64>,
}

/// One joint variable (theta_x, theta_y, theta_z or dL) over the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointVariable {
    /// Name, e.g. "theta_y".
    pub name: String,
    /// Unit, e.g. "rad" or "m".
    pub unit: String,
    /// GMR mean over the grid.
    pub mean: Grid,
    /// GMR standard deviation (square root of the conditional variance) over the grid.
    pub std: Grid,
    /// Each demonstration's smoothed surface over the same grid (one Grid per demo).
    pub demos: Vec<Grid>,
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
    /// The summary numbers (summary.json), shown as a table.
    pub summary: serde_json::Value,
    /// Settings used (links, components, smoother, horizon, r, ...), shown as a table.
    pub settings: serde_json::Value,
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
    pub kp_t_norm: Grid,
    /// Spectral norm of Kp of the arm-index-directed system, over the grid.
    pub kp_s_norm: Grid,
    /// Unit label of kp_s_norm (e.g. "1/s²" or "per unit s²").
    pub kp_s_unit: String,
    /// Mean arm shape (from the GMR mean) at several times, coloured by kp_t_norm.
    pub arm_snapshots: Vec<ArmSnapshot>,
    /// The learned controller's reproduction over time (markers or points along the arm).
    pub reproduction: Vec<ArmSnapshot>,
    /// Normalised time where the exploration phase is believed to end, if known (drawn as a line).
    pub explore_end: Option<f64>,
}
