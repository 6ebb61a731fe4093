//! The one error type of the crate.

use thiserror::Error;

/// What went wrong in building or running a simulation, and where.
#[derive(Debug, Error)]
pub enum SimError {
    /// A setting is out of its range (`what` names it, `why` says the range).
    #[error("simulation setting {what} = {value}: {why}")]
    BadSetting {
        /// The setting.
        what: &'static str,
        /// Its value, formatted.
        value: String,
        /// The valid range.
        why: &'static str,
    },
    /// The learned model refused a query (a (t, s) outside [0, 1], ...).
    #[error("learned model at link {link}, t = {t}: {source}")]
    Model {
        /// The link asked about.
        link: usize,
        /// The normalised time asked about.
        t: f64,
        /// The model's error.
        #[source]
        source: stiffness_learn::LearnError,
    },
    /// The arm's chain could not be built or evaluated.
    #[error("arm kinematics: {0}")]
    Kinematics(#[from] continuum_kinematics::KinematicsError),
    /// A link reached a 90 degree bend between neighbours (the Euler angles'
    /// singularity), so its joint rates are undefined.
    #[error("link {link} bent to the Euler singularity (theta_y = {theta_y} rad) at t = {t} s")]
    Singular {
        /// The link.
        link: usize,
        /// Its bend about y.
        theta_y: f64,
        /// Simulation time, seconds.
        t: f64,
    },
    /// The 4 x 4 implicit controller step was singular.
    #[error(
        "controller of link {link}: the implicit step matrix I + dt Kv + dt^2 Kp is singular at t = {t} s"
    )]
    SingularStep {
        /// The link.
        link: usize,
        /// Simulation time, seconds.
        t: f64,
    },
    /// The engine's state became non-finite (a diverging simulation).
    #[error("the simulation diverged at t = {t} s ({what})")]
    Diverged {
        /// Simulation time, seconds.
        t: f64,
        /// What was found non-finite.
        what: &'static str,
    },
    /// An internal inconsistency (a missing body or joint): a bug.
    #[error("internal error: {0}")]
    Internal(String),
}
