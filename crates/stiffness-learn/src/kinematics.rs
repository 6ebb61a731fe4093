//! The arm (continuum-kinematics): the chain of a model, forward kinematics
//! from joint variables as `Vector4` (theta_x, theta_y, theta_z in rad, dL in
//! m), and joint variables from markers.

use continuum_kinematics::{ArmShape, Chain, JointExtractor, KinematicsError, LinkJoint};
use nalgebra::{Isometry3, Point3, Vector4};

use crate::error::Stage;
use crate::{BaseFrame, LearnError, Recordings};

/// One link's joint variables: theta_x, theta_y, theta_z (rad), dL (m).
pub(crate) type Joint = Vector4<f64>;

/// Maps a kinematics error into a [`LearnError`] with its stage and context.
pub(crate) fn kin_error(
    stage: Stage,
    context: impl Into<String>,
) -> impl FnOnce(KinematicsError) -> LearnError {
    move |source| LearnError::Kinematics {
        stage,
        context: context.into(),
        source,
    }
}

/// Forward kinematics of `chain`.
pub(crate) fn forward(
    chain: &Chain,
    joints: &[Joint],
    stage: Stage,
    context: impl FnOnce() -> String,
) -> Result<ArmShape, LearnError> {
    let j: Vec<LinkJoint> = joints
        .iter()
        .map(|a| LinkJoint::from_array([a[0], a[1], a[2], a[3]]))
        .collect();
    chain.forward(&j).map_err(|source| LearnError::Kinematics {
        stage,
        context: context(),
        source,
    })
}

/// Point at fraction `frac` of the arm's length.
pub(crate) fn point_at_fraction(shape: &ArmShape, frac: f64) -> Point3<f64> {
    shape.point_at_arclength(frac * shape.length())
}

/// Rest length estimated from the recordings.
pub(crate) fn estimate_rest_length(rec: &Recordings) -> Result<f64, LearnError> {
    continuum_kinematics::estimate_rest_length(rec)
        .map_err(kin_error(Stage::JointVariables, "rest length"))
}

/// The base pose: `frame`'s when given, else estimated from the recordings.
pub(crate) fn base_pose(rec: &Recordings, frame: &BaseFrame) -> Result<Isometry3<f64>, LearnError> {
    match frame.given()? {
        Some(b) => Ok(b),
        None => continuum_kinematics::estimate_base(rec)
            .map_err(kin_error(Stage::JointVariables, "base pose")),
    }
}

/// Joint variables from markers for one chain.
pub(crate) struct Extractor {
    inner: JointExtractor,
    scratch: Vec<Point3<f64>>,
}

impl Extractor {
    pub(crate) fn new(chain: &Chain) -> Result<Self, LearnError> {
        let inner = JointExtractor::new(chain.n_links(), chain.rest_length(), *chain.base())
            .map_err(kin_error(Stage::JointVariables, "the chain"))?;
        Ok(Self {
            inner,
            scratch: Vec::new(),
        })
    }

    /// The joints of one sample and each marker's fraction of the arm's length.
    pub(crate) fn extract(
        &mut self,
        markers: &[Point3<f64>],
    ) -> Result<(Vec<Joint>, Vec<f64>), KinematicsError> {
        let sj = self.inner.extract_with(markers, &mut self.scratch)?;
        let l0 = self.inner.chain().link_rest_length();
        let length: f64 = sj.joints.iter().map(|j| l0 + j.dl).sum();
        let fracs = sj
            .marker_arclengths
            .iter()
            .map(|a| if length > 0.0 { a / length } else { 0.0 })
            .collect();
        let joints = sj
            .joints
            .iter()
            .map(|j| Vector4::from(j.to_array()))
            .collect();
        Ok((joints, fracs))
    }
}
