//! The learned gains drive an arm on a physics engine: closed-loop evaluation
//! of a learned stiffness model against constant-stiffness controllers.
//!
//! The arm is the model's own chain (continuum-kinematics: N links, the rest
//! length, three rotations and an elongation per link) built as a
//! reduced-coordinate multibody on [rapier](https://rapier.rs)
//! (`rapier3d-f64`), its base clamped, with optional gravity, capsule
//! colliders and an optional fixed obstacle ([`ArmSim`]; the joint layout
//! and the conversion of Euler-angle rates to rapier's angular velocities are
//! in the `arm` module docs). rapier was chosen because it is maintained, pure
//! Rust (no C++ toolchain for CI), has reduced-coordinate multibodies (the
//! joint variables are the model's, with no constraint drift) and reports
//! contact impulses.
//!
//! The controllers ([`ControllerKind`], [`ModelController`]) track the GMR
//! mean shape `q_hat(t, s)` of every link (eq. 1-4 of the paper, through
//! [`stiffness_learn::Model::mean_at`]) with the gains of eq. (5)-(7),
//! `u = Kp (q_hat - q) + Kv (q_hat' - q')`, applied as what they are:
//! accelerations of the joint variables ([`simulate`] states the implicit
//! step). `learned` uses the model's full 4 x 4 Kp(t, s), Kv(t, s) along t
//! ([`stiffness_learn::Model::gains_at`]); `soft`, `stiff` and `mean` hold,
//! per link, the learned pair at its softest and stiffest moment, or the time
//! average. [`Scenario`] derives the evaluation (no disturbance, two pushes
//! on the tip, an obstacle on the path) from the model, and
//! [`run_controller`] measures it. The crate depends on stiffness-learn's
//! public API only; nothing depends on it but the command line.
//!
//! # Example
//! ```
//! use arm_sim::{ControllerKind, Disturbances, ModelController, RunSettings, Scenario,
//!     ScenarioOptions, simulate};
//! # use stiffness_learn::{GmmSettings, GridSettings, LearnSettings, learn, synthetic};
//! # let demos = synthetic::generate(&synthetic::SyntheticConfig {
//! #     demos: 4, markers: 5, rate_hz: 20.0, ..Default::default() })?;
//! # let settings = LearnSettings { links: 6,
//! #     grid: GridSettings { grid_t: 30, ..GridSettings::default() },
//! #     gmm: GmmSettings { components: 6, ..GmmSettings::default() },
//! #     ..LearnSettings::default() }.check()?;
//! # let model = learn(&demos.recordings, &settings, &mut |_| {})?.model().clone();
//! let scenario = Scenario::from_model(&model, &ScenarioOptions::default())?;
//! let controller = ModelController::new(&model, ControllerKind::Learned)?;
//! let run = RunSettings { arm: scenario.arm.clone(), end_s: 0.05, sample_every: 10 };
//! let trace = simulate(&controller, &run, &Disturbances::default())?;
//! assert_eq!(trace.step_t.len(), 51);
//! // The tip follows the mean shape's tip.
//! let err = (trace.step_tip[50] - trace.step_reference_tip[50]).norm();
//! assert!(err < 0.01 * model.rest_length(), "{err}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod arm;
mod controller;
mod error;
mod scenario;
mod simulate;

pub use arm::{ArmSim, ArmSpec, euler_rate_derivative, euler_rate_matrix};
pub use controller::{ConstantReference, ControllerKind, LinkTarget, ModelController, Reference};
pub use error::SimError;
pub use scenario::{ControllerResult, FINAL_PHASE, Scenario, ScenarioOptions, run_controller};
pub use simulate::{
    Disturbances, Divergence, Obstacle, Push, RunSettings, Sample, Trace, command, simulate,
};
