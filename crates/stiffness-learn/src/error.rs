//! Errors of the learning pipeline: [`LearnError`], with the stage it arose in.

use std::fmt;

use continuum_kinematics::KinematicsError;
use gmm_em::GmmError;
use gmr::GmrError;
use riccati::RiccatiError;
use surface_fit::SurfaceError;
use thiserror::Error;
use time_align::AlignError;

/// The part of the work an error arose in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Putting the demonstrations on a common timeline.
    Alignment,
    /// Rest length, base pose and joint variables from the markers.
    JointVariables,
    /// The joint-variable surfaces and the fit error.
    Smoothing,
    /// EM on the training rows.
    Gmm,
    /// Conditioning the mixture on (t, s).
    Gmr,
    /// The gains along t.
    GainsAlongT,
    /// The gains along s.
    GainsAlongS,
    /// Driving the arm with a learned controller, or drawing a shape.
    Reproduction,
    /// Generating synthetic demonstrations.
    Synthetic,
}

impl Stage {
    /// The stage's name in messages.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Alignment => "alignment",
            Self::JointVariables => "joint variables",
            Self::Smoothing => "smoothing",
            Self::Gmm => "GMM",
            Self::Gmr => "GMR",
            Self::GainsAlongT => "gains along t",
            Self::GainsAlongS => "gains along s",
            Self::Reproduction => "reproduction",
            Self::Synthetic => "synthetic demonstrations",
        }
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Everything that can go wrong while learning, reproducing or reading a model.
///
/// A failure inside a sibling crate keeps that crate's error as its
/// [`source`](std::error::Error::source), with the stage and what was being
/// done (demo, sample, grid index); the message repeats the source's text so
/// that one line says it all. [`LearnError::is_input_error`] tells bad input
/// from a numerical failure by the cause.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LearnError {
    /// The recordings cannot be learned from (empty, inconsistent, too short).
    #[error("invalid demonstrations: {0}")]
    InvalidDemos(String),
    /// A setting is out of range.
    #[error("invalid setting {setting}: {reason}")]
    InvalidSetting {
        /// The setting, as the command line names it (`links`, `r`, ...).
        setting: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
    /// A perturbation or reproduction request is invalid.
    #[error("invalid reproduction request: {0}")]
    InvalidRequest(String),
    /// A serialised model could not be read (format, version, contents) or written.
    #[error("model file: {0}")]
    ModelFile(String),
    /// continuum-kinematics failed.
    #[error("{stage} ({context}): {source}")]
    Kinematics {
        /// Where.
        stage: Stage,
        /// What was being done (demo, sample, ...).
        context: String,
        /// The cause.
        #[source]
        source: KinematicsError,
    },
    /// time-align failed.
    #[error("{stage} ({context}): {source}")]
    Align {
        /// Where.
        stage: Stage,
        /// What was being done (which demo).
        context: String,
        /// The cause.
        #[source]
        source: AlignError,
    },
    /// surface-fit failed.
    #[error("{stage} ({context}): {source}")]
    Surface {
        /// Where.
        stage: Stage,
        /// What was being done.
        context: String,
        /// The cause.
        #[source]
        source: SurfaceError,
    },
    /// gmm-em failed.
    #[error("{stage} ({context}): {source}")]
    Gmm {
        /// Where.
        stage: Stage,
        /// What was being done.
        context: String,
        /// The cause.
        #[source]
        source: GmmError,
    },
    /// gmr failed.
    #[error("{stage} ({context}): {source}")]
    Gmr {
        /// Where.
        stage: Stage,
        /// What was being done.
        context: String,
        /// The cause.
        #[source]
        source: GmrError,
    },
    /// riccati failed.
    #[error("{stage} ({context}): {source}")]
    Riccati {
        /// Where.
        stage: Stage,
        /// What was being done (which s or t index).
        context: String,
        /// The cause.
        #[source]
        source: RiccatiError,
    },
    /// A result of this crate's own arithmetic is not finite (a diverged
    /// reproduction, a non-finite prediction).
    #[error("{stage}: {what}")]
    NonFinite {
        /// Where.
        stage: Stage,
        /// What diverged, and where.
        what: String,
    },
}

impl LearnError {
    /// Whether the error is the input's fault (bad demonstrations, settings,
    /// model file or request, and sibling errors whose cause is the data or a
    /// parameter the caller chose) rather than a numerical failure.
    pub fn is_input_error(&self) -> bool {
        match self {
            Self::InvalidDemos(_)
            | Self::InvalidSetting { .. }
            | Self::InvalidRequest(_)
            | Self::ModelFile(_) => true,
            Self::Kinematics { source, .. } => kinematics_is_input(source),
            Self::Surface { source, .. } => surface_is_input(source),
            Self::Align { source, .. } => !matches!(source, AlignError::InvalidWarp(_)),
            Self::Gmm { source, .. } => gmm_is_input(source),
            Self::Riccati { source, .. } => matches!(source, RiccatiError::InvalidParameter { .. }),
            Self::Gmr { .. } | Self::NonFinite { .. } => false,
        }
    }
}

/// Markers, chain parameters and link lengths come from the caller; a
/// non-finite joint or a joint count is this crate's arithmetic.
fn kinematics_is_input(e: &KinematicsError) -> bool {
    match e {
        KinematicsError::InSample { source, .. } => kinematics_is_input(source),
        KinematicsError::JointCount { .. } | KinematicsError::NonFiniteJoint { .. } => false,
        _ => true,
    }
}

/// Too few or degenerate samples and bad options are the data's or the
/// caller's; shapes, lengths and numerical trouble are this crate's.
fn surface_is_input(e: &SurfaceError) -> bool {
    matches!(
        e,
        SurfaceError::NonFinite { .. }
            | SurfaceError::InvalidOption { .. }
            | SurfaceError::Underdetermined { .. }
            | SurfaceError::RankDeficient { .. }
            | SurfaceError::InvalidModel(_)
    )
}

/// Data and configuration that EM cannot work with are the input's; a
/// covariance that collapses during EM is numerical.
fn gmm_is_input(e: &GmmError) -> bool {
    !matches!(e, GmmError::SingularCovariance { .. })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error as _;

    #[test]
    fn sibling_errors_keep_their_source_and_are_classified_by_cause() {
        let data = LearnError::Kinematics {
            stage: Stage::JointVariables,
            context: "demo 3, sample 4".into(),
            source: KinematicsError::TooFewMarkers(2),
        };
        assert!(data.is_input_error());
        assert!(data.source().is_some());
        let text = data.to_string();
        assert!(
            text.starts_with("joint variables (demo 3, sample 4): "),
            "{text}"
        );
        let ours = LearnError::Kinematics {
            stage: Stage::Reproduction,
            context: "t = 0.5".into(),
            source: KinematicsError::NonFiniteJoint {
                link: 1,
                name: "dl",
                value: f64::NAN,
            },
        };
        assert!(!ours.is_input_error());
        let numeric = LearnError::Riccati {
            stage: Stage::GainsAlongT,
            context: "s index 2".into(),
            source: RiccatiError::NotPositiveDefinite {
                name: "sigmas[3]".into(),
            },
        };
        assert!(!numeric.is_input_error());
        assert_eq!(
            numeric.source().map(ToString::to_string).as_deref(),
            Some("sigmas[3] is not positive definite")
        );
        let param = LearnError::Riccati {
            stage: Stage::GainsAlongS,
            context: "t index 0".into(),
            source: RiccatiError::InvalidParameter {
                name: "dt".into(),
                value: 0.0,
                reason: "must be > 0".into(),
            },
        };
        assert!(param.is_input_error());
    }
}
