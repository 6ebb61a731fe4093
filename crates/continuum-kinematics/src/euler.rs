//! Joint variables of one link and the intrinsic x-y-z Euler angles.
//!
//! `R = Rx(theta_x) Ry(theta_y) Rz(theta_z)` (docs/continuum-kinematics.md, conventions): the
//! local x axis is the arm's tangent, so `theta_x` is torsion and `theta_y`,
//! `theta_z` are bending about the local y and z axes.

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
/// The four joint variables of one link: three Euler angles (radians) of the
/// link's rotation relative to the previous link's frame (or the base frame
/// for link 0), and the elongation `dl` (metres) of the link over its rest
/// length `L0 / N`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LinkJoint {
    /// Rotation about the local x axis (torsion), radians.
    pub theta_x: f64,
    /// Rotation about the local y axis (bending), radians.
    pub theta_y: f64,
    /// Rotation about the local z axis (bending), radians.
    pub theta_z: f64,
    /// Elongation over the rest length `L0 / N`, metres.
    pub dl: f64,
}

impl LinkJoint {
    /// The link's relative rotation `Rx(theta_x) Ry(theta_y) Rz(theta_z)`.
    pub fn rotation(&self) -> Rotation3<f64> {
        rotation_from_euler(self.theta_x, self.theta_y, self.theta_z)
    }

    /// The link's relative rotation as a unit quaternion,
    /// `qx(theta_x) qy(theta_y) qz(theta_z)`.
    pub fn quaternion(&self) -> UnitQuaternion<f64> {
        let (sa, ca) = (0.5 * self.theta_x).sin_cos();
        let (sb, cb) = (0.5 * self.theta_y).sin_cos();
        let (sc, cc) = (0.5 * self.theta_z).sin_cos();
        UnitQuaternion::new_unchecked(Quaternion::new(
            ca * cb * cc - sa * sb * sc,
            sa * cb * cc + ca * sb * sc,
            ca * sb * cc - sa * cb * sc,
            ca * cb * sc + sa * sb * cc,
        ))
    }

    /// The four variables as an array `[theta_x, theta_y, theta_z, dl]`.
    pub fn to_array(&self) -> [f64; 4] {
        [self.theta_x, self.theta_y, self.theta_z, self.dl]
    }

    /// The inverse of [`LinkJoint::to_array`].
    pub fn from_array(v: [f64; 4]) -> Self {
        Self {
            theta_x: v[0],
            theta_y: v[1],
            theta_z: v[2],
            dl: v[3],
        }
    }
}

/// `Rx(a) Ry(b) Rz(c)`, intrinsic x-y-z Euler angles.
pub fn rotation_from_euler(a: f64, b: f64, c: f64) -> Rotation3<f64> {
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let (sc, cc) = c.sin_cos();
    Rotation3::from_matrix_unchecked(Matrix3::new(
        cb * cc,
        -cb * sc,
        sb,
        ca * sc + sa * sb * cc,
        ca * cc - sa * sb * sc,
        -sa * cb,
        sa * sc - ca * sb * cc,
        sa * cc + ca * sb * sc,
        ca * cb,
    ))
}

/// The intrinsic x-y-z Euler angles `(a, b, c)` with `R = Rx(a) Ry(b) Rz(c)`,
/// `b` in `[-pi/2, pi/2]`, `a` and `c` in `(-pi, pi]`.
///
/// Small rotations give small angles (no jumps near zero). At `b = ±pi/2`
/// (gimbal lock, a 90° bend between neighbouring links) only `a + c` or
/// `a - c` is defined; then `c = 0` is returned.
pub fn euler_from_rotation(r: &Rotation3<f64>) -> (f64, f64, f64) {
    let m = r.matrix();
    let sb = m[(0, 2)].clamp(-1.0, 1.0);
    let cb = m[(0, 0)].hypot(m[(0, 1)]);
    let b = sb.atan2(cb);
    if cb > 1e-12 {
        let a = (-m[(1, 2)]).atan2(m[(2, 2)]);
        let c = (-m[(0, 1)]).atan2(m[(0, 0)]);
        (a, b, c)
    } else {
        // Gimbal lock: R = Rx(a) Ry(±pi/2) with c folded into a.
        let a = m[(2, 1)].atan2(m[(1, 1)]);
        (a, b, 0.0)
    }
}

/// The rotation of least angle that turns the x axis onto the direction of
/// `v` (rotation axis `x × v`, perpendicular to x: no twist about x). `v` is
/// normalised first; a zero or non-finite `v` gives the identity.
///
/// For `v` along `-x` (a link folding back onto the previous one) the axis is not
/// unique; the rotation by pi about z is returned.
pub(crate) fn minimal_rotation_from_x(v: &Vector3<f64>) -> Rotation3<f64> {
    let norm = v.norm();
    if !(norm > 0.0 && norm.is_finite()) {
        return Rotation3::identity();
    }
    let v = v / norm;
    let c = v.x;
    if c <= -1.0 + 1e-14 {
        return Rotation3::from_matrix_unchecked(Matrix3::new(
            -1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0,
        ));
    }
    // Rodrigues with k = x × v = (0, -v.z, v.y): R = I + K + K² / (1 + c).
    let (ky, kz) = (-v.z, v.y);
    // 1 / (1 + c), without cancellation when c is near -1.
    let s2 = ky * ky + kz * kz;
    let f = if c >= 0.0 {
        1.0 / (1.0 + c)
    } else {
        (1.0 - c) / s2
    };
    Rotation3::from_matrix_unchecked(Matrix3::new(
        c,
        -kz,
        ky,
        kz,
        1.0 - kz * kz * f,
        ky * kz * f,
        -ky,
        ky * kz * f,
        1.0 - ky * ky * f,
    ))
}

/// [`minimal_rotation_from_x`] of `v` and its Euler angles
/// ([`euler_from_rotation`]), the angles read directly from `v` (the hot
/// loop of joint extraction: no matrix, three `atan2`).
pub(crate) fn minimal_rotation_with_euler(v: &Vector3<f64>) -> (Rotation3<f64>, (f64, f64, f64)) {
    let norm = v.norm();
    let u = v / norm;
    let cb = (u.x * u.x + u.y * u.y).sqrt();
    if !(norm.is_finite() && norm > 0.0 && cb > 1e-12 && u.x > -1.0 + 1e-14) {
        let r = minimal_rotation_from_x(v);
        let angles = euler_from_rotation(&r);
        return (r, angles);
    }
    let s2 = u.y * u.y + u.z * u.z;
    let f = if u.x >= 0.0 {
        1.0 / (1.0 + u.x)
    } else {
        (1.0 - u.x) / s2
    };
    let (ky, kz) = (-u.z, u.y);
    let r = Rotation3::from_matrix_unchecked(Matrix3::new(
        u.x,
        -kz,
        ky,
        kz,
        1.0 - kz * kz * f,
        ky * kz * f,
        -ky,
        ky * kz * f,
        1.0 - ky * ky * f,
    ));
    let a = (u.y * u.z * f).atan2(1.0 - u.z * u.z * f);
    let b = (-u.z).atan2(cb);
    let c = u.y.atan2(u.x);
    (r, (a, b, c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn axis(i: usize, angle: f64) -> Rotation3<f64> {
        let ax = [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()];
        Rotation3::from_axis_angle(&ax[i], angle)
    }

    proptest! {
        #[test]
        fn euler_matches_axis_products(a in -3.1..3.1f64, b in -1.5..1.5f64, c in -3.1..3.1f64) {
            let r = rotation_from_euler(a, b, c);
            let expect = axis(0, a) * axis(1, b) * axis(2, c);
            prop_assert!((r.matrix() - expect.matrix()).norm() < 1e-12);
            let q = LinkJoint { theta_x: a, theta_y: b, theta_z: c, dl: 0.0 }.quaternion();
            prop_assert!((q.to_rotation_matrix().matrix() - expect.matrix()).norm() < 1e-12);
            let (a2, b2, c2) = euler_from_rotation(&r);
            prop_assert!((a - a2).abs() < 1e-9 && (b - b2).abs() < 1e-9 && (c - c2).abs() < 1e-9);
        }

        #[test]
        fn minimal_rotation_maps_x_to_v_without_twist(x in -1.0..1.0f64, y in -1.0..1.0f64, z in -1.0..1.0f64) {
            let v = Vector3::new(x, y, z);
            prop_assume!(v.norm() > 1e-3 && (v.normalize() + Vector3::x()).norm() > 1e-3);
            let v = v.normalize();
            let r = minimal_rotation_from_x(&v);
            prop_assert!((r * Vector3::x() - v).norm() < 1e-12);
            prop_assert!((r.matrix().transpose() * r.matrix() - Matrix3::identity()).norm() < 1e-12);
            prop_assert!((r.matrix().determinant() - 1.0).abs() < 1e-12);
            // The rotation axis is perpendicular to x.
            if let Some((ax, _)) = r.axis_angle() {
                prop_assert!(ax.x.abs() < 1e-9);
            }
        }
    }

    proptest! {
        #[test]
        fn direct_angles_match_the_matrix_reading(x in -1.0..1.0f64, y in -1.0..1.0f64, z in -1.0..1.0f64) {
            let v = Vector3::new(x, y, z);
            prop_assume!(v.norm() > 1e-3);
            let (r, (a, b, c)) = minimal_rotation_with_euler(&v);
            let (a2, b2, c2) = euler_from_rotation(&minimal_rotation_from_x(&v));
            prop_assert!((a - a2).abs() < 1e-9 && (b - b2).abs() < 1e-9 && (c - c2).abs() < 1e-9);
            prop_assert!((rotation_from_euler(a, b, c).matrix() - r.matrix()).norm() < 1e-9);
        }
    }

    #[test]
    fn gimbal_lock_reads_back_the_same_rotation() {
        let r = rotation_from_euler(0.3, std::f64::consts::FRAC_PI_2, -0.2);
        let (a, b, c) = euler_from_rotation(&r);
        assert_relative_eq!(
            rotation_from_euler(a, b, c).matrix(),
            r.matrix(),
            epsilon = 1e-12
        );
    }

    #[test]
    fn fold_back_is_a_half_turn() {
        let r = minimal_rotation_from_x(&-Vector3::x());
        assert_relative_eq!(r * Vector3::x(), -Vector3::x(), epsilon = 1e-15);
    }
}
