//! A soft continuum arm as a chain of N rigid links, each with three Euler
//! angles and an elongation (PAPER.md, section 3): forward kinematics, frames
//! along the arm, and the joint variables of the chain from marker positions
//! recorded along a real arm.
//!
//! PAPER.md numbers no equation of this part; the model is its section 3:
//! "a kinematic chain with a high number of revolute joints alternated with
//! prismatic joints describing the local elongation", with joint variables
//! `theta_x, theta_y, theta_z, dL` for each arm index `s` in `[0, 1]`
//! (`s = 0` base, `s = 1` tip) and the Frenet-like frames of Fig. 2 (right).
//!
//! Conventions (DESIGN.md):
//! - intrinsic x-y-z Euler angles, `R_i = Rx(theta_x) Ry(theta_y) Rz(theta_z)`,
//!   relative to the previous link's frame (the base frame for link 0);
//! - each link's local x axis is the arm's tangent; the link runs along it for
//!   `L0 / N + dl`;
//! - frame of link i: `F_i = F_{i-1} · Rot(R_i) · Trans(L0/N + dl_i, 0, 0)`, `F_{-1}` = base.
//!
//! Joint variables from markers ([`JointExtractor`]): a cubic spline in chord
//! length through the base and the markers ([`MarkerCurve`]; leaving the base
//! along its x axis, not-a-knot at the tip), resampled at N + 1
//! points equally spaced in arc length, minimal-twist (parallel transport)
//! frames, relative rotations read as Euler angles, chord lengths minus
//! `L0 / N` as elongations. [`estimate_rest_length`] and [`estimate_base`]
//! get `L0` and the base frame from the recordings when they are not known;
//! [`extract_recordings`] does all of it for a whole set of recordings, in
//! parallel on rayon's global pool.
//!
//! ```
//! use continuum_kinematics::{Chain, JointExtractor, LinkJoint};
//! use nalgebra::{Isometry3, Point3};
//!
//! // A chain of 20 links, 0.4 m long, based at the origin along +x, bent in the plane.
//! let chain = Chain::new(20, 0.4, Isometry3::identity())?;
//! let joints: Vec<LinkJoint> = (0..20)
//!     .map(|i| LinkJoint { theta_z: 0.05 + 0.002 * i as f64, ..Default::default() })
//!     .collect();
//! let shape = chain.forward(&joints)?;
//! assert_eq!(shape.points().len(), 21);
//!
//! // Markers at 6 equally spaced points, then the joint variables back.
//! let markers: Vec<Point3<f64>> =
//!     (0..6).map(|j| shape.point_at_arclength(0.08 * j as f64)).collect();
//! let extractor = JointExtractor::new(20, 0.4, Isometry3::identity())?;
//! let sample = extractor.extract(&markers)?;
//! let rebuilt = extractor.chain().forward(&sample.joints)?;
//! for (m, s) in markers.iter().zip(&sample.marker_arclengths) {
//!     assert!((rebuilt.point_at_arclength(*s) - m).norm() < 1e-4);
//! }
//! # Ok::<(), continuum_kinematics::KinematicsError>(())
//! ```

mod chain;
mod curve;
mod error;
mod euler;
mod extract;
mod recordings;

pub use chain::{ArmShape, Chain, link_s};
pub use curve::{COINCIDE_FRACTION, MarkerCurve, check_markers};
pub use error::KinematicsError;
pub use euler::{
    LinkJoint, euler_from_rotation, minimal_rotation_from_x, minimal_rotation_with_euler,
    rotation_from_euler,
};
pub use extract::{JointExtractor, SampleJoints};
pub use recordings::{
    Demo, RecordingJoints, Recordings, base_curve, estimate_base, estimate_base_and_rest_length,
    estimate_rest_length, extract_recordings, median,
};
