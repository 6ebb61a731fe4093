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
    /// Optional local frame at each point (rotation matrix, columns = the frame's x, y, z
    /// axes in world coordinates), drawn as small axis triads in the 3-D view; empty if none.
    #[serde(default)]
    pub frames: Vec<[[f64; 3]; 3]>,
}

/// A component of the Gaussian mixture in all its dimensions, in physical units:
/// (t, s, then one entry per joint variable, in the order of
/// [`ReportInput::joints`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Component {
    /// Mixing weight.
    pub weight: f64,
    /// Mean, `2 + joints` values.
    pub mean: Vec<f64>,
    /// Covariance, `(2 + joints)²` values, row-major.
    pub cov: Vec<f64>,
}

impl Component {
    /// The 2 x 2 block of dimensions `a` and `b` (mean and covariance), if both exist.
    #[must_use]
    pub fn project(&self, a: usize, b: usize) -> Option<Ellipse2> {
        let d = self.mean.len();
        let c = |i: usize, j: usize| self.cov.get(i * d + j).copied();
        Some(Ellipse2 {
            mean: [*self.mean.get(a)?, *self.mean.get(b)?],
            cov: [[c(a, a)?, c(a, b)?], [c(b, a)?, c(b, b)?]],
            weight: self.weight,
        })
    }
}

/// The controller's settings that shape the stiffness maps, in the command line's
/// names (e.g. horizon `finite`, terminal `zero`); empty strings when unknown.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Controller {
    /// `finite`, `finite-continuous` or `infinite`.
    pub horizon: String,
    /// Terminal cost of a finite horizon: `stationary` or `zero`.
    pub terminal: String,
}

impl Controller {
    /// Whether the horizon is infinite (the gains are then the stationary ones and the
    /// two systems differ only in their step).
    #[must_use]
    pub fn is_infinite(&self) -> bool {
        self.horizon == "infinite"
    }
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
    /// Warnings of the run (e.g. learn's `warnings`), shown in a box at the top of the page.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// The GMR variability over the grid that sets the stiffness, in standardised
    /// units: the measure the stiffness norm follows (for the spectral norm the square
    /// root of the smallest eigenvalue of the GMR covariance; `stiffness.csv`'s
    /// `variability`); drawn once beside the stiffness maps when given.
    #[serde(default)]
    pub variability: Option<Grid<f64>>,
    /// The GMM components in all dimensions (physical units), for the view in
    /// (t, joint variable); empty if not given.
    #[serde(default)]
    pub gmm: Vec<Component>,
    /// Diagonal of Kp of the time-directed system, one grid per joint variable (in the
    /// order of `joints`, 1/s²); empty if not given.
    #[serde(default)]
    pub kp_t_diag: Vec<Grid<f64>>,
    /// Diagonal of Kp of the arm-index-directed system, one grid per joint variable
    /// (unit `kp_s_unit`); empty if not given.
    #[serde(default)]
    pub kp_s_diag: Vec<Grid<f64>>,
    /// The GMR mean arm shape at every grid time (its tip is the GMR mean path).
    #[serde(default)]
    pub mean_path: Vec<ArmSnapshot>,
    /// The controller settings, for the captions of the stiffness figures.
    #[serde(default)]
    pub controller: Controller,
    /// The demonstrations' warps onto a common timeline, when they were
    /// aligned (figure `alignment`; absent without alignment).
    #[serde(default)]
    pub alignment: Option<AlignmentInput>,
    /// The criterion of every K tried, when K was chosen from the data
    /// (figure `component_selection`; absent otherwise).
    #[serde(default)]
    pub selection: Option<SelectionInput>,
}

/// How the demonstrations were put on a common timeline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlignmentInput {
    /// The method's name, e.g. `landmarks`.
    pub method: String,
    /// One entry per demonstration.
    pub demos: Vec<DemoTiming>,
}

/// One demonstration's warp and its tip's approach, before and after.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemoTiming {
    /// Demo id as in DEMOS.csv.
    pub id: i64,
    /// Points (own normalised time, aligned time) of the warp, increasing.
    pub warp: Vec<[f64; 2]>,
    /// Own normalised time of each sample.
    pub own_t: Vec<f64>,
    /// Aligned time of each sample.
    pub aligned_t: Vec<f64>,
    /// The tip's distance to its final position at each sample (metres).
    pub tip_distance: Vec<f64>,
}

/// The scores behind a number of components chosen from the data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SelectionInput {
    /// The criterion's name, e.g. `bic`.
    pub criterion: String,
    /// (K, score) for every K tried, increasing K.
    pub scores: Vec<(usize, f64)>,
    /// The K chosen.
    pub chosen: usize,
}
