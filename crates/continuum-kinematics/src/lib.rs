#![doc = include_str!("../README.md")]
//!
//! ## API
//!
//! * [`Chain`] (links, rest length, base frame) and its
//!   [`forward`](Chain::forward) kinematics from one [`LinkJoint`] per link,
//!   giving an [`ArmShape`] (frames, points, arc lengths, interpolation
//!   along the arm); [`link_s`] is the arm index of a link;
//!   [`rotation_from_euler`] and [`euler_from_rotation`] are the angle
//!   convention.
//! * [`JointExtractor`] reads the joint variables of one sample of markers
//!   ([`SampleJoints`]) through a [`MarkerCurve`] ([`check_markers`] and
//!   [`base_curve`] are its first steps).
//! * [`Recordings`] of [`Demo`]s: [`estimate_base`], [`estimate_rest_length`]
//!   (or both at once, [`estimate_base_and_rest_length`]) and
//!   [`extract_recordings`], everything `stiffness joints` computes, as
//!   [`RecordingJoints`].
//! * Every failure is a [`KinematicsError`] naming the link, marker, demo or
//!   sample at fault.

#![deny(missing_docs)]

mod chain;
mod curve;
mod error;
mod euler;
mod extract;
mod recordings;

pub use chain::{ArmShape, Chain, link_s};
pub use curve::{COINCIDE_FRACTION, MarkerCurve, check_markers};
pub use error::KinematicsError;
pub use euler::{LinkJoint, euler_from_rotation, rotation_from_euler};
pub use extract::{JointExtractor, SampleJoints};
pub use recordings::{
    Demo, RecordingJoints, Recordings, base_curve, base_from_axes, estimate_base,
    estimate_base_and_rest_length, estimate_rest_length, extract_recordings, extract_recordings_in,
};
