//! The chain of N links and its forward kinematics.

use crate::{KinematicsError, LinkJoint};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// Normalised arm index `s` of link `i` of `n`: `i / (n - 1)`, so the base
/// link has `s = 0` and the tip link `s = 1`. A single link (`n = 1`) has
/// `s = 0`. For `i >= n` the value exceeds 1 (no clamping).
pub fn link_s(i: usize, n: usize) -> f64 {
    if n <= 1 {
        0.0
    } else {
        i as f64 / (n - 1) as f64
    }
}

/// A continuum arm approximated by `n_links` rigid links (docs/method.md, "represent").
///
/// Link `i` turns by its joint's rotation `Rx Ry Rz` relative to the frame
/// of link `i - 1` (the base frame for link 0), then runs along its new
/// local x axis for `rest_length / n_links + dl`.
///
/// Built by [`Chain::new`] (or read back with the `serde` feature), which
/// checks it, so a value of this type always has at least one link, a
/// finite positive rest length and a finite base frame.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "ChainData", into = "ChainData"))]
pub struct Chain {
    n_links: usize,
    rest_length: f64,
    base: Isometry3<f64>,
}

/// The stored form of a [`Chain`] (checked when read back).
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct ChainData {
    n_links: usize,
    rest_length: f64,
    base: Isometry3<f64>,
}

#[cfg(feature = "serde")]
impl From<Chain> for ChainData {
    fn from(c: Chain) -> Self {
        Self {
            n_links: c.n_links,
            rest_length: c.rest_length,
            base: c.base,
        }
    }
}

#[cfg(feature = "serde")]
impl TryFrom<ChainData> for Chain {
    type Error = KinematicsError;
    fn try_from(d: ChainData) -> Result<Self, KinematicsError> {
        Chain::new(d.n_links, d.rest_length, d.base)
    }
}

impl Chain {
    /// A chain of `n_links` links of total rest length `rest_length`.
    ///
    /// Errors: `n_links == 0`, a rest length that is not finite and positive,
    /// a base with a non-finite entry.
    pub fn new(
        n_links: usize,
        rest_length: f64,
        base: Isometry3<f64>,
    ) -> Result<Self, KinematicsError> {
        if n_links == 0 {
            return Err(KinematicsError::NoLinks);
        }
        if !(rest_length.is_finite() && rest_length > 0.0) {
            return Err(KinematicsError::BadRestLength(rest_length));
        }
        if !(base.translation.vector.iter().all(|v| v.is_finite())
            && base.rotation.coords.iter().all(|v| v.is_finite()))
        {
            return Err(KinematicsError::BadBase);
        }
        Ok(Self {
            n_links,
            rest_length,
            base,
        })
    }

    /// Number of links N (>= 1).
    pub fn n_links(&self) -> usize {
        self.n_links
    }

    /// Rest length L0 of the whole arm, metres.
    pub fn rest_length(&self) -> f64 {
        self.rest_length
    }

    /// The base frame: origin at the arm's base, x axis along the arm.
    pub fn base(&self) -> &Isometry3<f64> {
        &self.base
    }

    /// Rest length of one link, `L0 / N`.
    pub fn link_rest_length(&self) -> f64 {
        self.rest_length / self.n_links as f64
    }

    /// Forward kinematics: the frame at the base and at the end of every link.
    ///
    /// Errors: a number of joints other than `n_links`, a non-finite joint
    /// variable, a link whose length `L0/N + dl` is not positive.
    pub fn forward(&self, joints: &[LinkJoint]) -> Result<ArmShape, KinematicsError> {
        if joints.len() != self.n_links {
            return Err(KinematicsError::JointCount {
                expected: self.n_links,
                found: joints.len(),
            });
        }
        let l0 = self.link_rest_length();
        let mut frames = Vec::with_capacity(joints.len() + 1);
        let mut arclengths = Vec::with_capacity(joints.len() + 1);
        let mut frame = self.base;
        let mut rot = self.base.rotation;
        let mut s = 0.0;
        frames.push(frame);
        arclengths.push(0.0);
        for (link, j) in joints.iter().enumerate() {
            for (name, value) in [
                ("theta_x", j.theta_x),
                ("theta_y", j.theta_y),
                ("theta_z", j.theta_z),
                ("dl", j.dl),
            ] {
                if !value.is_finite() {
                    return Err(KinematicsError::NonFiniteJoint { link, name, value });
                }
            }
            let length = l0 + j.dl;
            if length <= 0.0 {
                return Err(KinematicsError::NonPositiveLinkLength { link, length });
            }
            // Quaternions: no matrix-to-quaternion conversion per link, and
            // renormalising keeps the product a rotation over many links.
            rot = UnitQuaternion::new_normalize((rot * j.quaternion()).into_inner());
            let step = rot * Vector3::new(length, 0.0, 0.0);
            let p = frame.translation.vector + step;
            frame = Isometry3::from_parts(Translation3::from(p), rot);
            s += length;
            frames.push(frame);
            arclengths.push(s);
        }
        Ok(ArmShape { frames, arclengths })
    }
}

/// The shape of the arm: frames at the base and at the end of every link,
/// and the cumulative arc length (sum of link lengths) at each of them.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmShape {
    frames: Vec<Isometry3<f64>>,
    arclengths: Vec<f64>,
}

impl ArmShape {
    /// N + 1 frames: the base frame, then the frame at the end of each link,
    /// oriented as that link (x axis along the link).
    pub fn frames(&self) -> &[Isometry3<f64>] {
        &self.frames
    }

    /// N + 1 positions: the base, then the end of each link.
    pub fn points(&self) -> Vec<Point3<f64>> {
        self.frames
            .iter()
            .map(|f| Point3::from(f.translation.vector))
            .collect()
    }

    /// N + 1 cumulative arc lengths, `0` at the base up to [`ArmShape::length`].
    pub fn arclengths(&self) -> &[f64] {
        &self.arclengths
    }

    /// Total length of the arm (sum of the link lengths).
    pub fn length(&self) -> f64 {
        self.arclengths.last().copied().unwrap_or(0.0)
    }

    /// Index of the link holding arc length `sigma` and the fraction along it.
    fn locate(&self, sigma: f64) -> Option<(usize, f64)> {
        let n = self.arclengths.len().checked_sub(1)?;
        if n == 0 {
            return None;
        }
        // NaN and negative values go to the base, values past the tip to the tip.
        let sigma = if sigma > 0.0 {
            sigma.min(self.length())
        } else {
            0.0
        };
        let i = self
            .arclengths
            .partition_point(|&c| c <= sigma)
            .saturating_sub(1)
            .min(n - 1);
        let (a, b) = (self.arclengths[i], self.arclengths[i + 1]);
        let f = if b > a { (sigma - a) / (b - a) } else { 0.0 };
        Some((i, f.clamp(0.0, 1.0)))
    }

    /// The point at arc length `sigma` from the base, linear along the link
    /// that holds it. `sigma` is clamped to `[0, length]`; NaN gives the base.
    pub fn point_at_arclength(&self, sigma: f64) -> Point3<f64> {
        match self.locate(sigma) {
            Some((i, f)) => {
                let a = self.frames[i].translation.vector;
                let b = self.frames[i + 1].translation.vector;
                Point3::from(a + (b - a) * f)
            }
            None => self
                .frames
                .first()
                .map_or_else(Point3::origin, |f| Point3::from(f.translation.vector)),
        }
    }

    /// The frame along the arm at arc length `sigma` (the paper's Fig. 2,
    /// right): origin at [`ArmShape::point_at_arclength`], orientation of the
    /// link that holds the point (x axis = the arm's tangent there). Clamped
    /// like `point_at_arclength`.
    pub fn frame_at_arclength(&self, sigma: f64) -> Isometry3<f64> {
        match self.locate(sigma) {
            Some((i, _)) => Isometry3::from_parts(
                Translation3::from(self.point_at_arclength(sigma).coords),
                self.frames[i + 1].rotation,
            ),
            None => self
                .frames
                .first()
                .copied()
                .unwrap_or_else(Isometry3::identity),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn zero_joints_give_a_straight_arm_along_base_x() {
        let base = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.2, 0.4, -0.1));
        let chain = Chain::new(7, 0.42, base).unwrap();
        let shape = chain.forward(&[LinkJoint::default(); 7]).unwrap();
        assert_relative_eq!(shape.length(), 0.42, epsilon = 1e-15);
        let dir = base.rotation * Vector3::x();
        for (i, p) in shape.points().iter().enumerate() {
            let expect = base.translation.vector + dir * (0.06 * i as f64);
            assert_relative_eq!(p.coords, expect, epsilon = 1e-14);
        }
        for f in shape.frames() {
            assert_relative_eq!(f.rotation.angle_to(&base.rotation), 0.0, epsilon = 1e-7);
        }
    }

    #[test]
    fn quarter_circle_in_the_plane() {
        // N links each turning pi/(2N) about z: the chord polygon of a quarter circle.
        let n = 90;
        let step = std::f64::consts::FRAC_PI_2 / n as f64;
        let joints: Vec<_> = (0..n)
            .map(|_| LinkJoint {
                theta_z: step,
                ..Default::default()
            })
            .collect();
        let shape = Chain::new(n, 1.0, Isometry3::identity())
            .unwrap()
            .forward(&joints)
            .unwrap();
        let tip = shape.points()[n];
        // The tip link points along +y (up to the last half step).
        let r = 1.0 / (std::f64::consts::FRAC_PI_2);
        assert!(
            (tip.x - r).abs() < 1e-2 && (tip.y - r).abs() < 1e-2,
            "{tip}"
        );
        assert!(tip.z.abs() < 1e-15);
    }

    #[test]
    fn point_at_arclength_interpolates_and_clamps() {
        let mut joints = vec![LinkJoint::default(); 4];
        joints[1].theta_z = 0.5;
        joints[2].dl = 0.05;
        let shape = Chain::new(4, 0.4, Isometry3::identity())
            .unwrap()
            .forward(&joints)
            .unwrap();
        let c = shape.arclengths().to_vec();
        assert_relative_eq!(shape.length(), 0.45, epsilon = 1e-15);
        let pts = shape.points();
        for (ci, pi) in c.iter().zip(&pts) {
            assert_relative_eq!(
                shape.point_at_arclength(*ci).coords,
                pi.coords,
                epsilon = 1e-15
            );
        }
        let mid = shape.point_at_arclength(0.5 * (c[1] + c[2]));
        assert_relative_eq!(
            mid.coords,
            0.5 * (pts[1].coords + pts[2].coords),
            epsilon = 1e-15
        );
        assert_eq!(shape.point_at_arclength(-1.0), pts[0]);
        assert_eq!(shape.point_at_arclength(f64::NAN), pts[0]);
        assert_eq!(shape.point_at_arclength(9.0), pts[4]);
        let f = shape.frame_at_arclength(0.5 * (c[1] + c[2]));
        assert_relative_eq!(
            f.rotation * Vector3::x(),
            (pts[2] - pts[1]).normalize(),
            epsilon = 1e-12
        );
    }

    #[test]
    fn bad_arguments_are_errors() {
        let id = Isometry3::identity();
        assert_eq!(Chain::new(0, 1.0, id), Err(KinematicsError::NoLinks));
        assert!(Chain::new(2, 0.0, id).is_err());
        assert!(Chain::new(2, f64::NAN, id).is_err());
        let chain = Chain::new(2, 1.0, id).unwrap();
        assert!(matches!(
            chain.forward(&[LinkJoint::default()]),
            Err(KinematicsError::JointCount { .. })
        ));
        let bad = [
            LinkJoint::default(),
            LinkJoint {
                theta_y: f64::INFINITY,
                ..Default::default()
            },
        ];
        assert!(matches!(
            chain.forward(&bad),
            Err(KinematicsError::NonFiniteJoint { link: 1, .. })
        ));
        let short = [
            LinkJoint {
                dl: -0.5,
                ..Default::default()
            },
            LinkJoint::default(),
        ];
        assert!(matches!(
            chain.forward(&short),
            Err(KinematicsError::NonPositiveLinkLength { link: 0, .. })
        ));
    }

    #[cfg(feature = "serde")]
    #[test]
    fn chain_serialises_and_reads_back() {
        let base = Isometry3::new(Vector3::new(0.1, 0.0, -0.2), Vector3::new(0.0, 0.3, 0.1));
        let chain = Chain::new(12, 0.4, base).unwrap();
        let text = serde_json::to_string(&chain).unwrap();
        let back: Chain = serde_json::from_str(&text).unwrap();
        assert_eq!(back, chain);
        let j = LinkJoint {
            theta_x: 0.1,
            theta_y: -0.2,
            theta_z: 0.3,
            dl: 1e-3,
        };
        let back: LinkJoint = serde_json::from_str(&serde_json::to_string(&j).unwrap()).unwrap();
        assert_eq!(back, j);
        // A stored chain is checked like a new one.
        let bad = text.replace("\"n_links\":12", "\"n_links\":0");
        assert_ne!(bad, text);
        assert!(serde_json::from_str::<Chain>(&bad).is_err());
    }

    #[test]
    fn link_s_runs_from_base_to_tip() {
        assert_eq!(link_s(0, 1), 0.0);
        assert_eq!(link_s(0, 5), 0.0);
        assert_eq!(link_s(4, 5), 1.0);
        assert_eq!(link_s(2, 5), 0.5);
    }
}
