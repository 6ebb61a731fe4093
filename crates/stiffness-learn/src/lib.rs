//! Learning the stiffness of a soft continuum arm from demonstrations
//! (PAPER.md, sections 3-4): from recorded marker positions along the arm to
//! the stiffness every part of the arm should have at every moment of the task.
//!
//! The pipeline ([`learn`]), with no file I/O:
//!
//! 1. **Joint variables.** Each demo's time is rescaled to t in [0, 1]; every
//!    sample's markers become the joint variables (theta_x, theta_y, theta_z,
//!    dL) of an N-link chain (section 3), with the rest length and base
//!    estimated from the data unless given.
//! 2. **Surfaces.** Per demo, a smooth surface over (t, s) for each joint
//!    variable (P-splines with GCV by default, or the paper's degree-7
//!    polynomial), sampled on a regular grid. `fit_rmse` rebuilds the markers
//!    by forward kinematics from the surfaces.
//! 3. **GMM** (section 2.1) on rows [t, s, theta_x, theta_y, theta_z, dL] of
//!    all demos on the grid, each column standardised, EM from the
//!    deterministic time-based initialisation.
//! 4. **GMR**, eq. (1)-(4): conditioning on (t, s) gives the mean joint
//!    variables and their covariance Sigma_hat everywhere (exact moment
//!    matching with the conditional means).
//! 5. **Minimal-intervention gains**, eq. (5)-(7): a double integrator in the
//!    standardised joint variables with Q = Sigma_hat^-1 and R = r I, along t
//!    for each s (time-directed system: impedance of each point of the arm)
//!    and along s for each t (arm-index-directed system: resistance to bending
//!    and elongation); finite horizon with zero terminal cost (eq. 6) or
//!    infinite horizon (eq. 7).
//! 6. **The model** ([`Model`]) in CBOR, format "stiffness-model" version 1.
//! 7. **Reproduction** ([`reproduce()`], [`static_pose`]): eq. (5) drives every
//!    link from the mean initial shape; `reproduction_rmse` compares the
//!    resulting markers with the demos' mean.
//!
//! [`synthetic`] generates demonstrations of the paper's reaching task.
//!
//! ```
//! use stiffness_learn::{learn, LearnSettings, synthetic};
//! let demos = synthetic::generate(&synthetic::SyntheticConfig {
//!     demos: 4, markers: 5, rate_hz: 20.0, ..Default::default()
//! }).unwrap();
//! let settings = LearnSettings { links: 6, grid_t: 30, components: 6, ..Default::default() };
//! let learned = learn(&demos.recordings, &settings, &mut |_stage| {}).unwrap();
//! assert_eq!(learned.kp_t_norm.len(), 30 * 6);
//! assert!(learned.stats.fit_rmse < 0.02);
//! let bytes = learned.model.to_cbor().unwrap();
//! let back = stiffness_learn::Model::from_cbor(&bytes).unwrap();
//! assert_eq!(back, learned.model);
//! ```

mod backend;
mod encode;
mod error;
mod gains;
mod model;
mod pipeline;
mod prepare;
mod regress;
mod report;
mod reproduce;
mod settings;
mod smooth;
pub mod synthetic;

pub use backend::{Demo, MixtureParams, Recordings};
pub use encode::{COLUMNS, Standardisation, effective_components};
pub use error::LearnError;
pub use gains::{contrast, matrix_scalar, window_mean};
pub use model::{BasePose, GainField, MODEL_FORMAT, MODEL_VERSION, Model};
pub use pipeline::{LearnStats, Learned, StageSeconds, learn, min_samples, validate};
pub use prepare::MIN_SAMPLES;
pub use report::{report_input, stiffness_table};
pub use reproduce::{JOINT_NAMES, Perturbation, Trajectory, max_scalar, reproduce, reproduce_static, static_pose};
pub use settings::{HorizonKind, LearnSettings, NormKind, SmootherKind};
