//! Stage 6: the learned model and its serialised form ("stiffness-model",
//! version [`MODEL_VERSION`]).
//!
//! The file is one map: `format`, `version`, then the model's fields
//! (`settings`, `links`, `rest_length`, `base`, `markers`,
//! `marker_fractions`, `duration_s`, `demos`, `grid_t`, `grid_s`,
//! `standardisation`, `gmm` in gmm-em's own schema, `mean`, `cov`,
//! `along_t`, `along_s`). Every grid is `{"nt", "ns", "values"}` with the
//! values row-major over (t index, s index); a 4-vector is
//! `[theta_x, theta_y, theta_z, dl]`, a 4 x 4 matrix 16 numbers row-major.
//! docs/stiffness-learn.md describes every field.

use continuum_kinematics::Chain;
use gmm_em::GaussianMixture;
use nalgebra::{Isometry3, Matrix4, Quaternion, Translation3, UnitQuaternion, Vector4};
use serde::{Deserialize, Serialize};
use ts_grid::Grid;

use crate::gains::GainField;
use crate::{LearnError, Standardisation, ValidLearnSettings};

/// Format name written into every model file.
pub const MODEL_FORMAT: &str = "stiffness-model";
/// Version written; version 1 (before the typed seams) and newer ones are
/// refused with a message saying what to do.
pub const MODEL_VERSION: u32 = 2;

/// Rigid base pose of the arm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BasePose {
    /// Position in metres.
    pub translation: [f64; 3],
    /// Orientation as a unit quaternion (w, x, y, z); the arm leaves along its local x.
    pub rotation: [f64; 4],
}

impl BasePose {
    /// The pose of an isometry.
    pub(crate) fn of(iso: &Isometry3<f64>) -> Self {
        let q = iso.rotation.quaternion();
        let t = iso.translation.vector;
        Self {
            translation: [t.x, t.y, t.z],
            rotation: [q.w, q.i, q.j, q.k],
        }
    }

    /// The isometry (the quaternion normalised).
    pub fn isometry(&self) -> Isometry3<f64> {
        let r = self.rotation;
        let q = UnitQuaternion::from_quaternion(Quaternion::new(r[0], r[1], r[2], r[3]));
        let t = self.translation;
        Isometry3::from_parts(Translation3::new(t[0], t[1], t[2]), q)
    }
}

/// Everything `reproduce` and the report need: the chain, the grid, the
/// mixture, the GMR mean and covariance, and the gains of both systems.
///
/// Made only by [`learn`](crate::learn) or read by [`Model::from_cbor`], so
/// its contents are always consistent (sizes agree, numbers are finite).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Model {
    settings: ValidLearnSettings,
    links: usize,
    rest_length: f64,
    base: BasePose,
    markers: usize,
    marker_fractions: Vec<f64>,
    duration_s: f64,
    demos: usize,
    grid_t: Vec<f64>,
    grid_s: Vec<f64>,
    standardisation: Standardisation,
    gmm: GaussianMixture,
    #[serde(with = "vectors")]
    mean: Grid<Vector4<f64>>,
    #[serde(with = "matrices")]
    cov: Grid<Matrix4<f64>>,
    along_t: GainField,
    along_s: GainField,
}

/// The parts of a model, as the pipeline assembles them.
pub(crate) struct ModelParts {
    pub settings: ValidLearnSettings,
    pub chain: Chain,
    pub markers: usize,
    pub marker_fractions: Vec<f64>,
    pub duration_s: f64,
    pub demos: usize,
    pub grid_t: Vec<f64>,
    pub grid_s: Vec<f64>,
    pub standardisation: Standardisation,
    pub gmm: GaussianMixture,
    pub mean: Grid<Vector4<f64>>,
    pub cov: Grid<Matrix4<f64>>,
    pub along_t: GainField,
    pub along_s: GainField,
}

#[derive(Serialize)]
struct FileOut<'a> {
    format: &'a str,
    version: u32,
    #[serde(flatten)]
    model: &'a Model,
}

#[derive(Deserialize)]
struct Header {
    format: String,
    version: u32,
}

/// Words for a CBOR reading error (never a serde debug string).
fn cbor_read_error(e: ciborium::de::Error<std::io::Error>) -> String {
    match e {
        ciborium::de::Error::Io(_) => "the file ends early (truncated?)".to_string(),
        ciborium::de::Error::Syntax(at) => format!("not CBOR (syntax error at byte {at})"),
        ciborium::de::Error::Semantic(_, what) => what,
        ciborium::de::Error::RecursionLimitExceeded => "nested too deeply".to_string(),
    }
}

impl Model {
    /// Assembles a model from the pipeline's parts.
    pub(crate) fn from_parts(p: ModelParts) -> Self {
        Self {
            settings: p.settings,
            links: p.chain.n_links(),
            rest_length: p.chain.rest_length(),
            base: BasePose::of(p.chain.base()),
            markers: p.markers,
            marker_fractions: p.marker_fractions,
            duration_s: p.duration_s,
            demos: p.demos,
            grid_t: p.grid_t,
            grid_s: p.grid_s,
            standardisation: p.standardisation,
            gmm: p.gmm,
            mean: p.mean,
            cov: p.cov,
            along_t: p.along_t,
            along_s: p.along_s,
        }
    }

    /// Settings used to learn it (`gmm.components` is the K used).
    pub fn settings(&self) -> &ValidLearnSettings {
        &self.settings
    }

    /// Number of links N.
    pub fn links(&self) -> usize {
        self.links
    }

    /// Rest length in metres.
    pub fn rest_length(&self) -> f64 {
        self.rest_length
    }

    /// Base pose.
    pub fn base(&self) -> &BasePose {
        &self.base
    }

    /// The chain (links, rest length, base), checked by [`Chain::new`].
    pub fn chain(&self) -> Result<Chain, continuum_kinematics::KinematicsError> {
        Chain::new(self.links, self.rest_length, self.base.isometry())
    }

    /// Markers per sample in the recordings.
    pub fn markers(&self) -> usize {
        self.markers
    }

    /// Mean fraction of the arm's length at which each marker sits (base 0).
    pub fn marker_fractions(&self) -> &[f64] {
        &self.marker_fractions
    }

    /// Mean demonstration duration in seconds (the controller's time scale).
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Number of demonstrations learned from.
    pub fn demos(&self) -> usize {
        self.demos
    }

    /// Grid t values (normalised, increasing).
    pub fn grid_t(&self) -> &[f64] {
        &self.grid_t
    }

    /// Grid s values, one per link (increasing).
    pub fn grid_s(&self) -> &[f64] {
        &self.grid_s
    }

    /// Standardisation of the GMM columns t, s, theta_x, theta_y, theta_z, dl.
    pub fn standardisation(&self) -> &Standardisation {
        &self.standardisation
    }

    /// The mixture, in standardised columns.
    pub fn gmm(&self) -> &GaussianMixture {
        &self.gmm
    }

    /// GMR mean joint variables in physical units (rad, m).
    pub fn mean(&self) -> &Grid<Vector4<f64>> {
        &self.mean
    }

    /// GMR covariance of the joint variables, standardised.
    pub fn cov(&self) -> &Grid<Matrix4<f64>> {
        &self.cov
    }

    /// GMR standard deviation of each joint variable in physical units (rad, m).
    pub fn joint_std(&self) -> Grid<Vector4<f64>> {
        let sc = self.standardisation.scale();
        self.cov
            .map(|c| Vector4::from_fn(|v, _| c[(v, v)].max(0.0).sqrt() * sc[v + 2]))
    }

    /// Time-directed system (step in seconds).
    pub fn along_t(&self) -> &GainField {
        &self.along_t
    }

    /// Arm-index-directed system (step in arm index).
    pub fn along_s(&self) -> &GainField {
        &self.along_s
    }

    /// Index of the grid time nearest to `t`.
    pub fn nearest_t_index(&self, t: f64) -> usize {
        self.grid_t
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()))
            .map_or(0, |(i, _)| i)
    }

    /// Serialises to CBOR bytes.
    ///
    /// # Errors
    /// [`LearnError::ModelFile`] if the encoder fails (not expected).
    pub fn to_cbor(&self) -> Result<Vec<u8>, LearnError> {
        let mut out = Vec::new();
        let file = FileOut {
            format: MODEL_FORMAT,
            version: MODEL_VERSION,
            model: self,
        };
        ciborium::into_writer(&file, &mut out)
            .map_err(|e| LearnError::ModelFile(format!("cannot encode: {e}")))?;
        Ok(out)
    }

    /// Reads CBOR bytes: the format must be "stiffness-model" and the version
    /// [`MODEL_VERSION`]; every part is checked while reading (settings, the
    /// mixture, the grids' shapes) and then the whole for consistency.
    ///
    /// # Errors
    /// [`LearnError::ModelFile`] saying what is wrong, in words.
    pub fn from_cbor(bytes: &[u8]) -> Result<Self, LearnError> {
        let bad = |m: String| LearnError::ModelFile(m);
        let header: Header = ciborium::from_reader(bytes).map_err(|e| {
            bad(format!(
                "not a stiffness model (a CBOR map with format and version): {}",
                cbor_read_error(e)
            ))
        })?;
        if header.format != MODEL_FORMAT {
            return Err(bad(format!(
                "format is '{}', expected '{MODEL_FORMAT}'",
                header.format
            )));
        }
        match header.version {
            0 => return Err(bad("version 0 is not a valid version".into())),
            1 => {
                return Err(bad(
                    "model version 1 was written by an older stiffness; re-run learn".into(),
                ));
            }
            v if v > MODEL_VERSION => {
                return Err(bad(format!(
                    "model version {v} is newer than this program reads ({MODEL_VERSION})"
                )));
            }
            _ => {}
        }
        // The model's fields ignore `format` and `version`, read above.
        let model: Model = ciborium::from_reader(bytes)
            .map_err(|e| bad(format!("malformed contents: {}", cbor_read_error(e))))?;
        model.check()?;
        Ok(model)
    }

    /// Consistency of the sizes and finiteness of the numbers.
    fn check(&self) -> Result<(), LearnError> {
        let bad = |m: String| Err(LearnError::ModelFile(m));
        let shape = (self.grid_t.len(), self.grid_s.len());
        if self.links == 0 || self.grid_s.len() != self.links {
            return bad(format!(
                "{} links but {} grid s values",
                self.links,
                self.grid_s.len()
            ));
        }
        if self.grid_t.len() < 2 {
            return bad("fewer than 2 grid t values".into());
        }
        if self.mean.shape() != shape || self.cov.shape() != shape {
            return bad("mean or covariance does not match the grid".into());
        }
        for (name, g) in [("along_t", &self.along_t), ("along_s", &self.along_s)] {
            if !g.is_consistent(shape) {
                return bad(format!(
                    "{name} gains do not match the grid, hold a non-finite number or have no positive step"
                ));
            }
        }
        if !self.standardisation.is_valid() {
            return bad("standardisation scales must be positive and finite".into());
        }
        if self.gmm.dim() != crate::COLUMNS.len() {
            return bad(format!(
                "the mixture has {} dimensions, expected {}",
                self.gmm.dim(),
                crate::COLUMNS.len()
            ));
        }
        if self.marker_fractions.len() != self.markers {
            return bad("marker fractions do not match the marker count".into());
        }
        if !(self.rest_length.is_finite()
            && self.rest_length > 0.0
            && self.duration_s.is_finite()
            && self.duration_s > 0.0)
        {
            return bad("rest length and duration must be positive".into());
        }
        let finite = |v: &f64| v.is_finite();
        if !(self.mean.iter().all(|m| m.iter().all(finite))
            && self.cov.iter().all(|m| m.iter().all(finite))
            && self.grid_t.iter().all(finite)
            && self.grid_s.iter().all(finite)
            && self.marker_fractions.iter().all(finite))
        {
            return bad("non-finite number in the grid, mean or covariance".into());
        }
        if !self
            .base
            .translation
            .iter()
            .chain(&self.base.rotation)
            .all(finite)
        {
            return bad("non-finite base pose".into());
        }
        Ok(())
    }
}

/// Serde of a grid of 4 x 4 matrices as a grid of 16 numbers, row-major.
pub(crate) mod matrices {
    use nalgebra::Matrix4;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    use ts_grid::Grid;

    pub(crate) fn serialize<S: Serializer>(
        g: &Grid<Matrix4<f64>>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        g.map(|m| std::array::from_fn::<f64, 16, _>(|k| m[(k / 4, k % 4)]))
            .serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Grid<Matrix4<f64>>, D::Error> {
        Ok(Grid::<[f64; 16]>::deserialize(d)?.map(|a| Matrix4::from_row_slice(a)))
    }
}

/// Serde of a grid of 4-vectors as a grid of 4 numbers.
pub(crate) mod vectors {
    use nalgebra::Vector4;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    use ts_grid::Grid;

    pub(crate) fn serialize<S: Serializer>(
        g: &Grid<Vector4<f64>>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        g.map(|v| [v[0], v[1], v[2], v[3]]).serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Grid<Vector4<f64>>, D::Error> {
        Ok(Grid::<[f64; 4]>::deserialize(d)?.map(|a| Vector4::from(*a)))
    }
}
