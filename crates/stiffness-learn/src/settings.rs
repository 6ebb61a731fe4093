//! Settings of the pipeline, with the defaults that decide the result (DESIGN.md).

use serde::{Deserialize, Serialize};

use crate::LearnError;

/// Which smoother turns each demo's joint variables into surfaces over (t, s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum SmootherKind {
    /// Tensor-product P-splines with a roughness penalty chosen by GCV per joint
    /// variable (the default: rebuilt markers land near the recording noise).
    PSpline {
        /// Segments along t (default 36).
        segments_t: usize,
        /// Segments along s (default 9).
        segments_s: usize,
    },
    /// The paper's least-squares polynomial surface of total degree `degree` (7).
    Polynomial {
        /// Total degree.
        degree: usize,
    },
}

/// Horizon of the minimal-intervention controller (DESIGN.md, LQR).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum HorizonKind {
    /// Finite horizon, discrete backward recursion from a zero terminal cost (eq. 6).
    Finite,
    /// Infinite horizon at each grid point with its own weight alone (eq. 7).
    Infinite,
}

/// Scalar shown for a 4 x 4 stiffness matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum NormKind {
    /// Largest singular value (the default, CONTRACT.md).
    Spectral,
    /// Trace.
    Trace,
    /// Fourth root of the determinant (geometric mean of the eigenvalues).
    DetRoot,
    /// Largest eigenvalue of the symmetric part.
    MaxEig,
}

impl NormKind {
    /// Name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Spectral => "spectral",
            Self::Trace => "trace",
            Self::DetRoot => "det",
            Self::MaxEig => "max-eig",
        }
    }
}

/// Everything the pipeline needs besides the recordings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnSettings {
    /// Number of links N of the chain (default 20).
    pub links: usize,
    /// GMM components K (default 25, capped at a twentieth of the rows).
    pub components: usize,
    /// Smoother of the joint-variable surfaces.
    pub smoother: SmootherKind,
    /// Horizon of the controller.
    pub horizon: HorizonKind,
    /// Control weight r of R = r I in standardised joint variables, time in
    /// seconds (default 1e-2; see the crate docs on why it matters).
    pub r: f64,
    /// Number of t values of the regular grid (default 100).
    pub grid_t: usize,
    /// Number of s values of the grid the GMM is trained on (default: at most 10,
    /// evenly picked among the links); GMR and gains use every link.
    pub train_s: usize,
    /// Scalar of the stiffness maps (default spectral norm).
    pub norm: NormKind,
    /// Seed (only used by a non-deterministic GMM initialisation; default 0).
    pub seed: u64,
    /// Rest length of the arm in metres, estimated from the data when `None`.
    pub rest_length: Option<f64>,
    /// Normalised time where the exploration ends, for the contrast figure (default 0.45).
    pub explore_end: f64,
    /// Maximum EM iterations (default 100).
    pub max_iter: usize,
    /// EM tolerance on the average log-likelihood (default 1e-3).
    pub tol: f64,
    /// EM covariance regulariser in standardised units (default 1e-4).
    pub reg: f64,
}

impl Default for LearnSettings {
    fn default() -> Self {
        Self {
            links: 20,
            components: 25,
            smoother: SmootherKind::PSpline {
                segments_t: 36,
                segments_s: 9,
            },
            horizon: HorizonKind::Finite,
            r: 1e-2,
            grid_t: 100,
            train_s: 10,
            norm: NormKind::Spectral,
            seed: 0,
            rest_length: None,
            explore_end: 0.45,
            max_iter: 100,
            tol: 1e-3,
            reg: 1e-4,
        }
    }
}

impl LearnSettings {
    /// Checks every setting's range; the error names the setting and value.
    pub fn validate(&self) -> Result<(), LearnError> {
        let bad = |m: String| Err(LearnError::InvalidSettings(m));
        if self.links == 0 {
            return bad("links must be at least 1".into());
        }
        if self.components == 0 {
            return bad("components must be at least 1".into());
        }
        if self.grid_t < 2 {
            return bad(format!("grid-t must be at least 2 (got {})", self.grid_t));
        }
        if self.train_s == 0 {
            return bad("train-s must be at least 1".into());
        }
        if !(self.r.is_finite() && self.r > 0.0) {
            return bad(format!("r must be a positive number (got {})", self.r));
        }
        if let Some(l) = self.rest_length
            && !(l.is_finite() && l > 0.0)
        {
            return bad(format!("rest length must be positive (got {l})"));
        }
        if !(self.explore_end.is_finite() && self.explore_end > 0.0 && self.explore_end < 0.8) {
            return bad(format!(
                "explore-end must lie in (0, 0.8) (got {})",
                self.explore_end
            ));
        }
        if self.max_iter == 0 {
            return bad("max-iter must be at least 1".into());
        }
        if !(self.tol.is_finite() && self.tol >= 0.0) {
            return bad(format!("tol must be >= 0 (got {})", self.tol));
        }
        if !(self.reg.is_finite() && self.reg > 0.0) {
            return bad(format!("reg must be positive (got {})", self.reg));
        }
        match self.smoother {
            SmootherKind::PSpline {
                segments_t,
                segments_s,
            } => {
                if segments_t == 0 || segments_s == 0 {
                    return bad("P-spline segments must be at least 1".into());
                }
            }
            SmootherKind::Polynomial { degree } => {
                if degree > 15 {
                    return bad(format!("degree must be at most 15 (got {degree})"));
                }
            }
        }
        Ok(())
    }
}
