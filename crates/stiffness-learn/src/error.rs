//! Errors of the learning pipeline.

use thiserror::Error;

/// Everything that can go wrong while learning, reproducing or reading a model.
///
/// Each variant says what was wrong and where (demo, sample, stage, value).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LearnError {
    /// The recordings cannot be learned from (empty, inconsistent, too short).
    #[error("invalid demonstrations: {0}")]
    InvalidDemos(String),
    /// A setting is out of range.
    #[error("invalid setting: {0}")]
    InvalidSettings(String),
    /// A stage of the pipeline failed (the stage is named in the message).
    #[error("{stage}: {message}")]
    Stage {
        /// The stage (joint variables, smoothing, GMM, GMR, gains, reproduction).
        stage: &'static str,
        /// What went wrong.
        message: String,
    },
    /// A serialised model could not be read or written.
    #[error("model file: {0}")]
    Model(String),
    /// A perturbation or reproduction request is invalid.
    #[error("invalid reproduction request: {0}")]
    InvalidRequest(String),
}

impl LearnError {
    /// A failure inside a named stage.
    pub(crate) fn stage(stage: &'static str, message: impl std::fmt::Display) -> Self {
        Self::Stage {
            stage,
            message: message.to_string(),
        }
    }

    /// Whether the error is the input's fault (bad demonstrations, settings,
    /// model file or request) rather than a numerical failure.
    pub fn is_input_error(&self) -> bool {
        !matches!(self, Self::Stage { .. })
    }
}
