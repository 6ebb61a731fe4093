//! Stage 6: the learned model and its CBOR serialisation ("stiffness-model", version 1).

use serde::{Deserialize, Serialize};

use crate::backend::MixtureParams;
use crate::encode::Standardisation;
use crate::{LearnError, LearnSettings};

/// Format name written into every model file.
pub const MODEL_FORMAT: &str = "stiffness-model";
/// Version written; reading a newer one is an error.
pub const MODEL_VERSION: u32 = 1;

/// Gains of one dynamical system over the grid, row-major 4 x 4 matrices in
/// standardised joint variables, `[i_t * ns + j_s]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainField {
    /// Stiffness Kp.
    pub kp: Vec<[f64; 16]>,
    /// Damping Kv.
    pub kv: Vec<[f64; 16]>,
    /// Step of the system's independent variable (seconds along t, arm index along s).
    pub step: f64,
}

/// Rigid base pose of the arm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BasePose {
    /// Position in metres.
    pub translation: [f64; 3],
    /// Orientation as a unit quaternion (w, x, y, z); the arm leaves along its local x.
    pub rotation: [f64; 4],
}

/// Everything `reproduce` (and the report) needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Model {
    /// Always [`MODEL_FORMAT`].
    pub format: String,
    /// Always [`MODEL_VERSION`] when written by this version.
    pub version: u32,
    /// Settings used to learn it.
    pub settings: LearnSettings,
    /// Number of links N.
    pub links: usize,
    /// Rest length in metres.
    pub rest_length: f64,
    /// Base pose.
    pub base: BasePose,
    /// Markers per sample in the recordings.
    pub markers: usize,
    /// Mean fraction of the arm's length at which each marker sits (base 0).
    pub marker_fractions: Vec<f64>,
    /// Mean demonstration duration in seconds (the controller's time scale).
    pub duration_s: f64,
    /// Number of demonstrations learned from.
    pub demos: usize,
    /// Grid t values (normalised, increasing).
    pub grid_t: Vec<f64>,
    /// Grid s values, one per link (increasing).
    pub grid_s: Vec<f64>,
    /// Standardisation of the GMM columns t, s, theta_x, theta_y, theta_z, dl.
    pub standardisation: Standardisation,
    /// The mixture, in standardised columns.
    pub gmm: MixtureParams,
    /// GMR mean joint variables, physical units (rad, m), `[(i_t * ns + j_s) * 4 + v]`.
    pub mean: Vec<f64>,
    /// GMR covariance in standardised joint variables, `[(i_t * ns + j_s) * 16 + 4 a + b]`.
    pub cov: Vec<f64>,
    /// Time-directed system (step in seconds).
    pub along_t: GainField,
    /// Arm-index-directed system (step in arm index).
    pub along_s: GainField,
}

#[derive(Deserialize)]
struct Header {
    format: String,
    version: u32,
}

impl Model {
    /// Number of grid points.
    pub fn grid_len(&self) -> usize {
        self.grid_t.len() * self.grid_s.len()
    }

    /// Serialises to CBOR bytes.
    pub fn to_cbor(&self) -> Result<Vec<u8>, LearnError> {
        let mut out = Vec::new();
        ciborium::into_writer(self, &mut out).map_err(|e| LearnError::Model(format!("cannot encode: {e}")))?;
        Ok(out)
    }

    /// Reads CBOR bytes: the format must be "stiffness-model" and the version
    /// at most [`MODEL_VERSION`]; then the contents are checked for consistency.
    pub fn from_cbor(bytes: &[u8]) -> Result<Self, LearnError> {
        let header: Header = ciborium::from_reader(bytes)
            .map_err(|e| LearnError::Model(format!("not a stiffness model (CBOR with format and version): {e}")))?;
        if header.format != MODEL_FORMAT {
            return Err(LearnError::Model(format!(
                "format is '{}', expected '{MODEL_FORMAT}'",
                header.format
            )));
        }
        if header.version > MODEL_VERSION {
            return Err(LearnError::Model(format!(
                "version {} is newer than this program reads ({MODEL_VERSION})",
                header.version
            )));
        }
        if header.version == 0 {
            return Err(LearnError::Model("version 0 is not a valid version".into()));
        }
        let model: Model = ciborium::from_reader(bytes)
            .map_err(|e| LearnError::Model(format!("malformed contents: {e}")))?;
        model.check()?;
        Ok(model)
    }

    /// Consistency of the sizes and finiteness of the numbers.
    pub fn check(&self) -> Result<(), LearnError> {
        let bad = |m: String| Err(LearnError::Model(m));
        let n = self.grid_len();
        if self.links == 0 || self.grid_s.len() != self.links {
            return bad(format!("{} links but {} grid s values", self.links, self.grid_s.len()));
        }
        if self.grid_t.len() < 2 {
            return bad("fewer than 2 grid t values".into());
        }
        if self.mean.len() != n * 4 || self.cov.len() != n * 16 {
            return bad("mean or covariance does not match the grid".into());
        }
        for (name, g) in [("along_t", &self.along_t), ("along_s", &self.along_s)] {
            if g.kp.len() != n || g.kv.len() != n {
                return bad(format!("{name} gains do not match the grid"));
            }
            if !(g.step.is_finite() && g.step > 0.0) {
                return bad(format!("{name} step {} is not positive", g.step));
            }
            if g.kp.iter().chain(&g.kv).flatten().any(|v| !v.is_finite()) {
                return bad(format!("{name} gains hold a non-finite number"));
            }
        }
        if self.standardisation.centre.len() != 6 || self.standardisation.scale.len() != 6 {
            return bad("standardisation must have 6 columns".into());
        }
        if self.standardisation.scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return bad("standardisation scales must be positive".into());
        }
        if self.marker_fractions.len() != self.markers {
            return bad("marker fractions do not match the marker count".into());
        }
        if !(self.rest_length.is_finite() && self.rest_length > 0.0) || !(self.duration_s.is_finite() && self.duration_s > 0.0) {
            return bad("rest length and duration must be positive".into());
        }
        if self.mean.iter().chain(&self.cov).chain(&self.grid_t).chain(&self.grid_s).any(|v| !v.is_finite()) {
            return bad("non-finite number in the grid, mean or covariance".into());
        }
        if self.base.translation.iter().chain(&self.base.rotation).any(|v| !v.is_finite()) {
            return bad("non-finite base pose".into());
        }
        Ok(())
    }
}
