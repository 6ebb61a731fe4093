//! Joint variables from the markers of one sample.
//!
//! 1. A cubic spline in chord length through the base origin and markers
//!    1.. M-1 ([`MarkerCurve`]): marker 0 is taken to sit at the (clamped)
//!    base, so the chain starts where forward kinematics starts it; the curve
//!    leaves the base along the base frame's x axis (clamped start) and has
//!    zero curvature at the tip (natural end): the defaults, for an arm
//!    clamped at its base and moved by a force at its tip; either end can be
//!    switched to not-a-knot.
//! 2. N + 1 points equally spaced in arc length along it.
//! 3. Minimal-twist frames: each link's frame is the previous one turned by
//!    the rotation of least angle that maps the previous tangent onto the
//!    link's chord (discrete parallel transport), starting from the base frame.
//! 4. Each relative rotation read as intrinsic x-y-z Euler angles; the link's
//!    chord length minus `L0 / N` as the elongation `dl`.
//!
//! Forward kinematics of the result gives the N + 1 resampled points back to
//! rounding. Torsion is not observable from positions: minimal-twist frames
//! give `theta_x` of second order in the bending angles (exactly zero for
//! planar motion).

use nalgebra::{Isometry3, Point3, Rotation3, Vector3};

use crate::euler::minimal_rotation_with_euler;
use crate::recordings::base_curve;
use crate::{Chain, KinematicsError, LinkJoint, MarkerCurve};

/// The joint variables of one sample.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleJoints {
    /// The N link joints, base first.
    pub joints: Vec<LinkJoint>,
    /// Arc length of each marker (metres from the base) along the extracted
    /// chain: where [`crate::ArmShape::point_at_arclength`] of the rebuilt
    /// chain should land on the marker. Marker 0 is at 0.
    pub marker_arclengths: Vec<f64>,
}

/// Turns marker positions into the joint variables of an N-link chain.
#[derive(Clone, Debug, PartialEq)]
pub struct JointExtractor {
    chain: Chain,
    clamp_base_tangent: bool,
    natural_tip: bool,
}

impl JointExtractor {
    /// An extractor for a chain of `n_links` links of total rest length
    /// `rest_length`, based at `base`. Errors as [`Chain::new`].
    pub fn new(
        n_links: usize,
        rest_length: f64,
        base: Isometry3<f64>,
    ) -> Result<Self, KinematicsError> {
        Ok(Self {
            chain: Chain::new(n_links, rest_length, base)?,
            clamp_base_tangent: true,
            natural_tip: true,
        })
    }

    /// Whether the marker curve leaves the base along the base frame's x
    /// axis (a clamped base, the default) or with the direction the markers
    /// alone give (not-a-knot start; for an arm whose base can turn).
    pub fn with_clamped_base_tangent(mut self, clamp: bool) -> Self {
        self.clamp_base_tangent = clamp;
        self
    }

    /// Whether the marker curve has zero curvature at the tip (the default:
    /// a tip moved by a hand or free carries no bending moment, and the
    /// not-a-knot end would pass the last markers' noise to the tip link) or
    /// the not-a-knot end (for a tip loaded by a moment).
    pub fn with_natural_tip(mut self, natural: bool) -> Self {
        self.natural_tip = natural;
        self
    }

    /// See [`JointExtractor::with_natural_tip`].
    pub fn natural_tip(&self) -> bool {
        self.natural_tip
    }

    /// See [`JointExtractor::with_clamped_base_tangent`].
    pub fn clamps_base_tangent(&self) -> bool {
        self.clamp_base_tangent
    }

    /// The chain the joint variables belong to (for forward kinematics).
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// One sample: `markers` base first (at least 3). Returns the N link
    /// joints and the arc length of each marker along the chain.
    ///
    /// Errors: fewer than 3 markers, a non-finite coordinate, consecutive
    /// markers that coincide (also marker 1 with the base origin).
    pub fn extract(&self, markers: &[Point3<f64>]) -> Result<SampleJoints, KinematicsError> {
        let mut scratch = Vec::new();
        self.extract_with(markers, &mut scratch)
    }

    /// As [`JointExtractor::extract`], reusing `scratch` for the resampled
    /// points (no allocation beyond the result once it has grown).
    pub fn extract_with(
        &self,
        markers: &[Point3<f64>],
        scratch: &mut Vec<Point3<f64>>,
    ) -> Result<SampleJoints, KinematicsError> {
        let origin = Point3::from(self.chain.base().translation.vector);
        let x = self.chain.base().rotation * Vector3::x();
        let tangent = self.clamp_base_tangent.then_some(&x);
        let curve = base_curve(&origin, tangent, self.natural_tip, markers, scratch)?;
        Ok(self.extract_from_curve(&curve, scratch))
    }

    /// Joint variables from a sample's curve that starts at the base origin
    /// (as [`base_curve`] makes it; a curve starting elsewhere is taken as if
    /// translated there). Never fails: the curve is already validated.
    pub fn extract_from_curve(
        &self,
        curve: &MarkerCurve,
        scratch: &mut Vec<Point3<f64>>,
    ) -> SampleJoints {
        let n = self.chain.n_links();
        let l0 = self.chain.link_rest_length();
        let base = self.chain.base();
        curve.resample_into(n, scratch);

        let mut joints = Vec::with_capacity(n);
        let mut cumulative = Vec::with_capacity(n + 1);
        cumulative.push(0.0);
        let mut rot: Rotation3<f64> = base.rotation.to_rotation_matrix();
        let mut s = 0.0;
        for w in scratch.windows(2) {
            let v = w[1] - w[0];
            let length = v.norm();
            // A zero-length chord (a curve doubling back exactly) keeps the frame.
            let (rel, (theta_x, theta_y, theta_z)) = if length > 0.0 {
                minimal_rotation_with_euler(&(rot.inverse() * v))
            } else {
                (Rotation3::identity(), (0.0, 0.0, 0.0))
            };
            rot *= rel;
            s += length;
            cumulative.push(s);
            joints.push(LinkJoint {
                theta_x,
                theta_y,
                theta_z,
                dl: length - l0,
            });
        }

        // Marker arc lengths: along the spline, mapped linearly within each
        // resampling interval onto the chain's chords.
        let h = curve.length() / n as f64;
        let marker_arclengths = curve
            .marker_arclengths()
            .iter()
            .map(|&sigma| {
                let x = sigma / h;
                let k = (x.floor().max(0.0) as usize).min(n - 1);
                let frac = (x - k as f64).clamp(0.0, 1.0);
                cumulative[k] + frac * (cumulative[k + 1] - cumulative[k])
            })
            .collect();
        SampleJoints {
            joints,
            marker_arclengths,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn straight_markers_give_zero_angles() {
        let markers: Vec<_> = (0..5)
            .map(|i| Point3::new(0.1 * i as f64, 0.0, 0.0))
            .collect();
        let ex = JointExtractor::new(8, 0.4, Isometry3::identity()).unwrap();
        let out = ex.extract(&markers).unwrap();
        for j in &out.joints {
            assert_relative_eq!(j.theta_x, 0.0, epsilon = 1e-12);
            assert_relative_eq!(j.theta_y, 0.0, epsilon = 1e-12);
            assert_relative_eq!(j.theta_z, 0.0, epsilon = 1e-12);
            assert_relative_eq!(j.dl, 0.0, epsilon = 1e-12);
        }
        for (i, s) in out.marker_arclengths.iter().enumerate() {
            assert_relative_eq!(*s, 0.1 * i as f64, epsilon = 1e-12);
        }
    }

    #[test]
    fn stretched_straight_arm_has_uniform_elongation() {
        let markers: Vec<_> = (0..4)
            .map(|i| Point3::new(0.0, 0.15 * i as f64, 0.0))
            .collect();
        // Base pointing along +y.
        let base = Isometry3::new(Vector3::zeros(), Vector3::z() * std::f64::consts::FRAC_PI_2);
        let ex = JointExtractor::new(9, 0.4, base).unwrap();
        let out = ex.extract(&markers).unwrap();
        for j in &out.joints {
            assert_relative_eq!(j.dl, 0.05 / 9.0, epsilon = 1e-12);
            assert!(j.theta_y.abs() < 1e-9 && j.theta_z.abs() < 1e-9);
        }
    }

    #[test]
    fn the_chain_rebuilds_the_markers() {
        let markers: Vec<_> = (0..7)
            .map(|i| {
                let a = 0.2 * i as f64;
                Point3::new(0.3 * a.sin(), 0.3 * (1.0 - a.cos()), 0.02 * a * a)
            })
            .collect();
        let ex = JointExtractor::new(60, 0.4, Isometry3::identity()).unwrap();
        let out = ex.extract(&markers).unwrap();
        let shape = ex.chain().forward(&out.joints).unwrap();
        for (m, s) in markers.iter().zip(&out.marker_arclengths) {
            let e = (shape.point_at_arclength(*s) - m).norm();
            assert!(e < 1e-4, "{e}");
        }
    }

    #[test]
    fn marker_one_on_the_base_is_an_error() {
        let base = Isometry3::translation(0.1, 0.0, 0.0);
        let markers = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.1, 0.0, 0.0),
            Point3::new(0.2, 0.0, 0.0),
        ];
        let ex = JointExtractor::new(3, 0.2, base).unwrap();
        assert!(matches!(
            ex.extract(&markers),
            Err(KinematicsError::MarkersCoincide {
                first: 0,
                second: 1,
                ..
            })
        ));
    }
}
