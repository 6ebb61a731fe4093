//! Learning the stiffness of a soft continuum arm from demonstrations: from
//! recorded marker positions along the arm to the stiffness every part of the
//! arm should have at every moment of the task: the method of the paper
//! "Learning the stiffness of a continuous soft manipulator from multiple
//! demonstrations" (STIFF-FLOP project), stated in docs/method.md of the
//! repository; equation numbers below are the paper's. docs/stiffness-learn.md
//! has the details, the defaults and the model file's schema.
//!
//! The pipeline ([`learn`]), with no file I/O:
//!
//! 0. **Alignment** ([`AlignSettings`], default none): every demo's samples
//!    are retimed by a smooth monotone warp onto a common timeline, found on
//!    the tip marker by landmarks (approach start, arrival) or by DTW
//!    (time-align); [`Learned::alignment`] has the warps. (The paper assumes
//!    equal normalised time is the same moment of the task.)
//! 1. **Joint variables.** Each demo's time is rescaled to t in [0, 1]
//!    ([`normalised_times`]); every sample's markers become the joint variables
//!    (theta_x, theta_y, theta_z, dL) of an N-link chain, with the rest length
//!    and base estimated from the data unless given ([`BaseFrame`]: the base
//!    frame's direction and roll both come from the recordings, so a rigid
//!    motion of the recordings changes no joint variable and no stiffness).
//! 2. **Surfaces.** Per demo, a smooth surface over (t, s) for each joint
//!    variable ([`SmootherKind`]: P-splines with GCV by default, or the paper's
//!    degree-7 polynomial), sampled on the regular grid. `fit_rmse` rebuilds
//!    the markers by forward kinematics from the surfaces.
//! 3. **GMM** (section 2.1, `P(ξ) = Σ_k π_k N(ξ | μ_k, Σ_k)`) on rows
//!    [t, s, theta_x, theta_y, theta_z, dL] of all demos on the grid, each column
//!    standardised ([`Standardisation`]), EM from the deterministic time-based
//!    initialisation; K is capped by the data ([`effective_components`]: at most
//!    one component per 60 training rows and one per two grid times), or
//!    chosen by BIC over a [`ComponentRange`] ([`GmmSettings::auto`]).
//! 4. **GMR**, eq. (1)-(4): conditioning on (t, s) gives the mean joint
//!    variables and their covariance Σ̂ everywhere (exact moment matching with
//!    the conditional means).
//! 5. **Minimal-intervention gains**, eq. (5)-(7): a double integrator in the
//!    standardised joint variables, `u = Kp (x̂ − x) − Kv ẋ`, with
//!    `Q = blockdiag(Σ̂⁻¹, 0)` and `R = r I`, along t for each s (time-directed
//!    system: the impedance of each point of the arm) and along s for each t
//!    (arm-index-directed system: the resistance to bending and elongation);
//!    a finite horizon (eq. 6) from a stationary or a zero terminal cost
//!    ([`Terminal`]), or the infinite horizon (eq. 7).
//! 6. **The model** ([`Model`]), serialised as "stiffness-model" version
//!    [`MODEL_VERSION`] in CBOR or JSON ([`Model::to_bytes`], [`ModelFormat`]),
//!    read back by content and validated field by field ([`Model::from_bytes`]).
//!    [`Model::gains_at`] gives Kp and Kv of both systems at any (t, s) in
//!    physical units, `Kp = D Kp_z D^-1` with `D` the joint variables' scales
//!    ([`PhysicalGains`]), for a controller to call every tick;
//!    [`Model::mean_at`] the mean joint variables it tracks and their time
//!    derivative ([`MeanState`]).
//! 7. **Reproduction** ([`reproduce()`], [`reproduce_static`], [`static_pose`]):
//!    eq. (5) drives every link from the mean initial shape;
//!    [`reproduction_metrics`] compares the resulting markers with the demos'
//!    mean: all markers over the whole task (`reproduction_rmse`) and the tip
//!    by phase (`tip_error_final` over t >= 0.8, `tip_error_end` at t = 1),
//!    each beside the demos' own spread.
//!
//! A run that succeeds may still have met problems (K capped by the data, EM
//! stopped before converging, a rest length that hints at millimetres, a
//! degenerate GMM component): [`LearnWarning`]s in
//! [`LearnStats::warnings`].
//!
//! [`synthetic`] generates demonstrations of the paper's reaching task.
//! Everything over the (t, s) grid is a [`Grid`] (rows: t, columns: s); the
//! 4 x 4 covariances and gains are nalgebra's [`Matrix4`].
//!
//! # Settings
//! [`LearnSettings`] holds one sub-settings struct per stage (align, smoother,
//! gmm, lqr, grid); [`LearnSettings::check`] validates it once into the
//! [`ValidLearnSettings`] that [`learn`] takes. The defaults are the ones that
//! decide the result; docs/stiffness-learn.md explains each.
//!
//! # Threads
//! The library never builds a thread pool: its parallel loops (demos, grid
//! columns and rows, links) run on rayon's *current* pool, so the caller
//! decides (the `stiffness` command line sizes rayon's global pool with
//! `--threads`; `ThreadPool::install` runs one call on a pool of your own).
//! Results are bit-identical for any thread count.
//!
//! # Example
//! ```
//! use stiffness_learn::{GmmSettings, GridSettings, LearnSettings, learn, synthetic};
//! let demos = synthetic::generate(&synthetic::SyntheticConfig {
//!     demos: 4, markers: 5, rate_hz: 20.0, ..Default::default()
//! })?;
//! let settings = LearnSettings {
//!     links: 6,
//!     grid: GridSettings { grid_t: 30, ..GridSettings::default() },
//!     gmm: GmmSettings { components: 6, ..GmmSettings::default() },
//!     ..LearnSettings::default()
//! }
//! .check()?;
//! let learned = learn(&demos.recordings, &settings, &mut |_stage| {})?;
//! assert_eq!(learned.kp_t_norm().shape(), (30, 6));
//! assert!(learned.stats().fit_rmse < 0.02);
//! let bytes = learned.model().to_cbor()?;
//! let back = stiffness_learn::Model::from_cbor(&bytes)?;
//! assert_eq!(back.to_cbor()?, bytes);
//! # Ok::<(), stiffness_learn::LearnError>(())
//! ```
#![deny(missing_docs)]

mod align;
mod components;
mod encode;
mod error;
mod gains;
mod gains_at;
mod kinematics;
mod mean_at;
mod metrics;
mod model;
mod model_format;
mod pipeline;
mod prepare;
pub mod ranges;
mod regress;
mod reproduce;
mod settings;
mod smooth;
pub mod synthetic;
mod table;
mod warnings;

pub use align::{AlignMethod, AlignSettings, Alignment, DemoWarp, NEAR_FRACTION};
pub use components::{ComponentRange, ComponentSelection, DEFAULT_COMPONENT_RANGE};
pub use continuum_kinematics::{Demo, Recordings};
pub use encode::{COLUMNS, EmStart, Standardisation, effective_components, restart_seed};
pub use error::{LearnError, Stage};
pub use gains::{GainField, contrast, matrix_scalar, variability, window_mean};
pub use gains_at::PhysicalGains;
pub use mean_at::MeanState;
pub use metrics::{FINAL_PHASE_START, ReproductionMetrics, reproduction_metrics};
pub use model::{BasePose, MODEL_FORMAT, MODEL_VERSION, Model};
pub use model_format::{MAX_ECHO, ModelFormat, shorten, show};
pub use nalgebra::{Matrix4, Point3, Vector4};
pub use pipeline::{
    AlignmentStats, DemoQuartiles, LearnStats, Learned, StageSeconds, check_recordings, learn,
};
pub use prepare::{MIN_SAMPLES, normalised_times};
pub use reproduce::{
    ArmPoints, JOINT_NAMES, MeanShape, Perturbation, STATIC_LOCALISED, Trajectory, reproduce,
    reproduce_static, static_pose,
};
pub use riccati::double_integrator::{Horizon, Terminal};
pub use settings::{
    BaseFrame, DEFAULT_BOUNDARY_BAND, DEFAULT_EXPLORE_END, DEFAULT_N_INIT, GmmInit, GmmSettings,
    GridSettings, LearnSettings, LqrSettings, MAX_DEGREE, MAX_N_INIT, NormKind, PSplineSettings,
    PolynomialSettings, SmootherKind, ValidLearnSettings,
};
pub use table::stiffness_table;
pub use time_align::Warp;
pub use ts_grid::Grid;
pub use warnings::{
    DEGENERATE_FACTOR, DegenerateComponent, LearnWarning, REST_LENGTH_RANGE, degenerate_components,
};

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
