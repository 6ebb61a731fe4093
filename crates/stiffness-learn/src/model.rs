//! Stage 6: the learned model and its serialised form ("stiffness-model",
//! version [`MODEL_VERSION`]), in CBOR or JSON ([`ModelFormat`]).
//!
//! The file is one map (the same fields in both encodings): `format`, `version`, then the model's fields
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
use crate::model_format::{self, ModelFormat};
use crate::{LearnError, Standardisation, ValidLearnSettings};

#[path = "model_check.rs"]
mod check;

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
/// Made only by [`learn`](crate::learn) or read by [`Model::from_bytes`]
/// (which validates every field), so its contents are always consistent
/// (sizes agree, numbers are finite, covariances positive definite).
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
        self.to_bytes(ModelFormat::Cbor)
    }

    /// Serialises to JSON text (compact, UTF-8): the same map of fields as
    /// the CBOR file, numbers written so that they read back exactly.
    ///
    /// # Errors
    /// [`LearnError::ModelFile`] if the encoder fails (not expected).
    pub fn to_json(&self) -> Result<String, LearnError> {
        let bytes = self.to_bytes(ModelFormat::Json)?;
        String::from_utf8(bytes)
            .map_err(|e| LearnError::ModelFile(format!("cannot encode as JSON: {e}")))
    }

    /// Serialises in `format`.
    ///
    /// # Errors
    /// [`LearnError::ModelFile`] if the encoder fails (not expected).
    pub fn to_bytes(&self, format: ModelFormat) -> Result<Vec<u8>, LearnError> {
        let file = FileOut {
            format: MODEL_FORMAT,
            version: MODEL_VERSION,
            model: self,
        };
        model_format::encode(&file, format)
    }

    /// Reads CBOR bytes (see [`Model::from_bytes`]; JSON text is refused here).
    ///
    /// # Errors
    /// [`LearnError::ModelFile`] saying what is wrong, in words.
    pub fn from_cbor(bytes: &[u8]) -> Result<Self, LearnError> {
        Self::from_bytes_as(bytes, Some(ModelFormat::Cbor))
    }

    /// Reads JSON text (see [`Model::from_bytes`]; a byte order mark is skipped).
    ///
    /// # Errors
    /// [`LearnError::ModelFile`] saying what is wrong, in words.
    pub fn from_json(text: &str) -> Result<Self, LearnError> {
        Self::from_bytes_as(text.as_bytes(), Some(ModelFormat::Json))
    }

    /// Reads a model file in either encoding, told by content
    /// ([`ModelFormat::sniff`]), not by a file name. The format must be
    /// "stiffness-model" and the version [`MODEL_VERSION`]; after reading,
    /// every field is validated: sizes against the grid, finite numbers,
    /// positive scales and lengths, a unit base quaternion (norm within 1e-6
    /// of 1), the grid axes and steps, covariances symmetric positive
    /// definite, the stored settings. Bytes after the model are refused in
    /// both encodings.
    ///
    /// # Errors
    /// [`LearnError::ModelFile`] saying what is wrong, in words, e.g. "not a
    /// stiffness model file: expected a map of fields, found a text string"
    /// or "not a stiffness model file: CBOR: the file ends early (truncated?)".
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, LearnError> {
        Self::from_bytes_as(bytes, None)
    }

    fn from_bytes_as(bytes: &[u8], expected: Option<ModelFormat>) -> Result<Self, LearnError> {
        let bad = |m: String| LearnError::ModelFile(m);
        if let (Some(want), Some(got)) = (expected, ModelFormat::sniff(bytes))
            && want != got
        {
            return Err(bad(format!(
                "{}: expected {}, found {}",
                model_format::NOT_A_MODEL,
                want.name().to_uppercase(),
                got.name().to_uppercase()
            )));
        }
        let tree = model_format::read_tree(bytes)?;
        match tree.header(MODEL_FORMAT)? {
            0 => return Err(bad("version 0 is not a valid version".into())),
            1 => {
                return Err(bad(
                    "model version 1 was written by an older stiffness; re-run learn".into(),
                ));
            }
            v if v > u64::from(MODEL_VERSION) => {
                return Err(bad(format!(
                    "model version {v} is newer than this program reads ({MODEL_VERSION})"
                )));
            }
            _ => {}
        }
        // The model's fields ignore `format` and `version`, read above.
        let model: Model = tree.into_value()?;
        model.check()?;
        Ok(model)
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
