//! Stage 7: reproduction by the learned controllers.
//!
//! Time-directed system (eq. 5 with a reference-velocity feed-forward term),
//! per link and in standardised joint variables z:
//! `z'' = Kp(t) (z_hat(t) - z) + Kv(t) (z_hat'(t) - z')`, from the mean initial
//! shape (plus an optional perturbation), integrated by semi-implicit Euler with
//! enough sub-steps per grid interval for the largest gain (gains and reference
//! linear between grid times). The damping acts on the velocity error rather
//! than the velocity itself, so that an unperturbed start follows the mean.
//!
//! Arm-index-directed system, at one t: the same law along s from the base,
//! `z'' = Kp_s(s) (z_hat(s) - z) + Kv_s(s) (z_hat'(s) - z')`, giving a static pose.

use std::str::FromStr;

use nalgebra::{Isometry3, Matrix4, Point3, Quaternion, Translation3, UnitQuaternion, Vector4};
use rayon::prelude::*;

use crate::backend::{self, ChainSpec, Joint};
use crate::gains::matrix_scalar;
use crate::model::{GainField, Model};
use crate::{LearnError, NormKind};

/// Names of the joint variables, in order.
pub const JOINT_NAMES: [&str; 4] = ["theta_x", "theta_y", "theta_z", "dl"];

/// An offset of the initial joint variables (radians, metres) on the links
/// whose arm index lies in `s_range`.
///
/// Syntax (`--perturb`): comma-separated `NAME=VALUE` pairs with NAME one of
/// `theta_x`, `theta_y`, `theta_z`, `dl`, optionally followed by `@S0:S1` to
/// restrict it to links with S0 <= s <= S1, e.g. `theta_y=0.1,dl=0.002@0.5:1`.
/// The range applies to the whole perturbation; the empty string is none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Perturbation {
    /// Offsets of theta_x, theta_y, theta_z (rad) and dl (m).
    pub offsets: [f64; 4],
    /// Arm-index range of the perturbed links.
    pub s_range: (f64, f64),
}

impl Default for Perturbation {
    fn default() -> Self {
        Self {
            offsets: [0.0; 4],
            s_range: (0.0, 1.0),
        }
    }
}

impl FromStr for Perturbation {
    type Err = LearnError;

    fn from_str(text: &str) -> Result<Self, LearnError> {
        let bad = |m: String| LearnError::InvalidRequest(format!("--perturb '{text}': {m}"));
        let mut p = Perturbation::default();
        let (pairs, range) = match text.split_once('@') {
            Some((a, b)) => (a, Some(b)),
            None => (text, None),
        };
        if let Some(r) = range {
            let (a, b) = r
                .split_once(':')
                .ok_or_else(|| bad("the range must read S0:S1".into()))?;
            let a: f64 = a
                .trim()
                .parse()
                .map_err(|_| bad(format!("'{a}' is not a number")))?;
            let b: f64 = b
                .trim()
                .parse()
                .map_err(|_| bad(format!("'{b}' is not a number")))?;
            if !(a.is_finite() && b.is_finite() && a <= b) {
                return Err(bad("the range needs finite S0 <= S1".into()));
            }
            p.s_range = (a, b);
        }
        for item in pairs.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| bad(format!("'{item}' is not NAME=VALUE")))?;
            let idx = JOINT_NAMES
                .iter()
                .position(|n| *n == name.trim())
                .ok_or_else(|| {
                    bad(format!(
                        "unknown joint variable '{}' (theta_x, theta_y, theta_z, dl)",
                        name.trim()
                    ))
                })?;
            let v: f64 = value
                .trim()
                .parse()
                .map_err(|_| bad(format!("'{value}' is not a number")))?;
            if !v.is_finite() {
                return Err(bad(format!("'{value}' is not finite")));
            }
            p.offsets[idx] += v;
        }
        Ok(p)
    }
}

/// The arm over time.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Normalised times.
    pub t: Vec<f64>,
    /// Times in seconds (t times the mean duration).
    pub time_s: Vec<f64>,
    /// Joint variables `[time][link]` in rad and m.
    pub joints: Vec<Vec<[f64; 4]>>,
    /// Link end points `[time][0..=N]`, base first, metres.
    pub points: Vec<Vec<[f64; 3]>>,
    /// Marker positions `[time][marker]`, metres.
    pub markers: Vec<Vec<[f64; 3]>>,
}

/// The chain of a model.
pub(crate) fn chain_of(model: &Model) -> ChainSpec {
    let r = model.base.rotation;
    let q = UnitQuaternion::from_quaternion(Quaternion::new(r[0], r[1], r[2], r[3]));
    let t = model.base.translation;
    ChainSpec {
        n_links: model.links,
        rest_length: model.rest_length,
        base: Isometry3::from_parts(Translation3::new(t[0], t[1], t[2]), q),
    }
}

fn m4(a: &[f64; 16]) -> Matrix4<f64> {
    Matrix4::from_row_slice(a)
}

/// Reference in standardised variables `[(i * ns + j)]` and its derivative
/// along the chosen axis by finite differences.
fn standardised_mean(model: &Model) -> Vec<Vector4<f64>> {
    let c = &model.standardisation.centre;
    let s = &model.standardisation.scale;
    model
        .mean
        .chunks_exact(4)
        .map(|m| Vector4::from_fn(|v, _| (m[v] - c[v + 2]) / s[v + 2]))
        .collect()
}

fn derivative(values: &[Vector4<f64>], x: &[f64], scale: f64) -> Vec<Vector4<f64>> {
    let n = values.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dx = (x[b] - x[a]) * scale;
            if dx > 0.0 {
                (values[b] - values[a]) / dx
            } else {
                Vector4::zeros()
            }
        })
        .collect()
}

/// Integrates `z'' = Kp (zr - z) + Kv (vr - z')` across the nodes `x` (scaled by
/// `scale` to the gains' units); returns z at every node.
fn integrate(
    x: &[f64],
    scale: f64,
    zr: &[Vector4<f64>],
    vr: &[Vector4<f64>],
    kp: &[Matrix4<f64>],
    kv: &[Matrix4<f64>],
    z0: Vector4<f64>,
) -> Vec<Vector4<f64>> {
    let n = x.len();
    let mut z = z0;
    let mut v = vr.first().copied().unwrap_or_else(Vector4::zeros);
    let mut out = Vec::with_capacity(n);
    out.push(z);
    for i in 0..n.saturating_sub(1) {
        let h = (x[i + 1] - x[i]) * scale;
        let wp = kp[i].norm().max(kp[i + 1].norm());
        let wv = kv[i].norm().max(kv[i + 1].norm());
        let m = (h * (4.0 * wp.sqrt() + 2.0 * wv)).ceil().clamp(1.0, 1e5) as usize;
        let hs = h / m as f64;
        for k in 0..m {
            let a = (k as f64 + 0.5) / m as f64;
            let p = kp[i] * (1.0 - a) + kp[i + 1] * a;
            let d = kv[i] * (1.0 - a) + kv[i + 1] * a;
            let r = zr[i] * (1.0 - a) + zr[i + 1] * a;
            let rv = vr[i] * (1.0 - a) + vr[i + 1] * a;
            v += (p * (r - z) + d * (rv - v)) * hs;
            z += v * hs;
        }
        out.push(z);
    }
    out
}

fn to_physical(model: &Model, z: &Vector4<f64>) -> [f64; 4] {
    let c = &model.standardisation.centre;
    let s = &model.standardisation.scale;
    [0, 1, 2, 3].map(|v| z[v] * s[v + 2] + c[v + 2])
}

fn p3(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// Link end points and marker positions.
pub(crate) type PointsAndMarkers = (Vec<[f64; 3]>, Vec<[f64; 3]>);

/// Link end points and marker positions of one shape.
pub(crate) fn shape_points(
    model: &Model,
    chain: &ChainSpec,
    joints: &[Joint],
) -> Result<PointsAndMarkers, LearnError> {
    let shape = backend::forward(chain, joints)?;
    let markers = model
        .marker_fractions
        .iter()
        .map(|&f| p3(&backend::point_at_fraction(&shape, f)))
        .collect();
    Ok((shape.points().iter().map(p3).collect(), markers))
}

/// Drives every link with the time-directed controller from the mean initial
/// shape plus `perturb`, and returns the arm at every grid time.
pub fn reproduce(model: &Model, perturb: &Perturbation) -> Result<Trajectory, LearnError> {
    model.check()?;
    let (nt, ns) = (model.grid_t.len(), model.grid_s.len());
    let zhat = standardised_mean(model);
    let scale = &model.standardisation.scale;
    let per_link: Vec<Vec<Vector4<f64>>> = (0..ns)
        .into_par_iter()
        .map(|j| {
            let zr: Vec<Vector4<f64>> = (0..nt).map(|i| zhat[i * ns + j]).collect();
            let vr = derivative(&zr, &model.grid_t, model.duration_s);
            let kp: Vec<Matrix4<f64>> =
                (0..nt).map(|i| m4(&model.along_t.kp[i * ns + j])).collect();
            let kv: Vec<Matrix4<f64>> =
                (0..nt).map(|i| m4(&model.along_t.kv[i * ns + j])).collect();
            let mut z0 = zr[0];
            let s = model.grid_s[j];
            if s >= perturb.s_range.0 - 1e-12 && s <= perturb.s_range.1 + 1e-12 {
                for v in 0..4 {
                    z0[v] += perturb.offsets[v] / scale[v + 2];
                }
            }
            integrate(&model.grid_t, model.duration_s, &zr, &vr, &kp, &kv, z0)
        })
        .collect();
    let poses: Vec<Vec<[f64; 4]>> = (0..nt)
        .map(|i| {
            per_link
                .iter()
                .map(|zs| to_physical(model, &zs[i]))
                .collect()
        })
        .collect();
    trajectory_of(model, poses, "arm")
}

/// The static pose at normalised time `t` (nearest grid time) integrated along
/// s from the base by the arm-index-directed system: joint variables per link.
pub fn static_pose(model: &Model, t: f64) -> Result<Vec<[f64; 4]>, LearnError> {
    model.check()?;
    if !(t.is_finite() && (0.0..=1.0).contains(&t)) {
        return Err(LearnError::InvalidRequest(format!(
            "t = {t} is outside [0, 1]"
        )));
    }
    let i = model
        .grid_t
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()))
        .map_or(0, |(i, _)| i);
    Ok(static_pose_at(
        model,
        &standardised_mean(model),
        i,
        &[0.0; 4],
    ))
}

fn static_pose_at(
    model: &Model,
    zhat: &[Vector4<f64>],
    i: usize,
    offset: &[f64; 4],
) -> Vec<[f64; 4]> {
    let ns = model.grid_s.len();
    let zr: Vec<Vector4<f64>> = (0..ns).map(|j| zhat[i * ns + j]).collect();
    let field: &GainField = &model.along_s;
    let ds_scale = if ns > 1 {
        field.step / ((model.grid_s[ns - 1] - model.grid_s[0]) / (ns - 1) as f64)
    } else {
        1.0
    };
    let vr = derivative(&zr, &model.grid_s, ds_scale);
    let kp: Vec<Matrix4<f64>> = (0..ns).map(|j| m4(&field.kp[i * ns + j])).collect();
    let kv: Vec<Matrix4<f64>> = (0..ns).map(|j| m4(&field.kv[i * ns + j])).collect();
    let sc = &model.standardisation.scale;
    let z0 = zr[0] + Vector4::from_fn(|v, _| offset[v] / sc[v + 2]);
    let z = integrate(&model.grid_s, ds_scale, &zr, &vr, &kp, &kv, z0);
    z.iter().map(|z| to_physical(model, z)).collect()
}

/// At every grid time, the static pose of the arm-index-directed system
/// integrated from the base, with `perturb`'s offsets added at the base link
/// (its arm-index range is ignored).
pub fn reproduce_static(model: &Model, perturb: &Perturbation) -> Result<Trajectory, LearnError> {
    model.check()?;
    let zhat = standardised_mean(model);
    let nt = model.grid_t.len();
    let poses: Vec<Vec<[f64; 4]>> = (0..nt)
        .into_par_iter()
        .map(|i| static_pose_at(model, &zhat, i, &perturb.offsets))
        .collect();
    trajectory_of(model, poses, "pose")
}

/// The arm at every grid time from its joint variables per (time, link):
/// an error naming the time if any value diverged, else the shape points.
fn trajectory_of(
    model: &Model,
    poses: Vec<Vec<[f64; 4]>>,
    what: &str,
) -> Result<Trajectory, LearnError> {
    let chain = chain_of(model);
    let nt = poses.len();
    let mut traj = Trajectory {
        t: model.grid_t.clone(),
        time_s: model.grid_t.iter().map(|t| t * model.duration_s).collect(),
        joints: Vec::with_capacity(nt),
        points: Vec::with_capacity(nt),
        markers: Vec::with_capacity(nt),
    };
    for (joints, &t) in poses.into_iter().zip(&model.grid_t) {
        if joints.iter().flatten().any(|v| !v.is_finite()) {
            return Err(LearnError::stage(
                "reproduction",
                format!("the {what} diverged at t = {t}"),
            ));
        }
        let (pts, mk) = shape_points(model, &chain, &joints)?;
        traj.joints.push(joints);
        traj.points.push(pts);
        traj.markers.push(mk);
    }
    Ok(traj)
}

/// Largest scalar of a gain field (for sizing plots and sub-steps).
pub fn max_scalar(field: &GainField, kind: NormKind) -> f64 {
    field
        .kp
        .iter()
        .map(|k| matrix_scalar(k, kind))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perturbation_syntax() {
        let p: Perturbation = "theta_y=0.1, dl=-0.002@0.5:1".parse().unwrap();
        assert_eq!(p.offsets, [0.0, 0.1, 0.0, -0.002]);
        assert_eq!(p.s_range, (0.5, 1.0));
        assert_eq!("".parse::<Perturbation>().unwrap(), Perturbation::default());
        for bad in [
            "theta_q=1",
            "theta_x",
            "theta_x=abc",
            "theta_x=1@0.5",
            "theta_x=1@1:0",
            "dl=inf",
        ] {
            assert!(bad.parse::<Perturbation>().is_err(), "{bad}");
        }
    }

    #[test]
    fn integrator_follows_reference_and_pulls_back_offsets() {
        let n = 51;
        let x: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
        let zr: Vec<Vector4<f64>> = x
            .iter()
            .map(|&t| Vector4::repeat((3.0 * t).sin()))
            .collect();
        let vr = derivative(&zr, &x, 2.0);
        let kp = vec![Matrix4::identity() * 400.0; n];
        let kv = vec![Matrix4::identity() * 40.0; n];
        let z = integrate(&x, 2.0, &zr, &vr, &kp, &kv, zr[0]);
        let err = z
            .iter()
            .zip(&zr)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(err < 0.02, "tracking error {err}");
        let z = integrate(&x, 2.0, &zr, &vr, &kp, &kv, zr[0] + Vector4::repeat(0.5));
        assert!(
            (z[n - 1] - zr[n - 1]).norm() < 0.01,
            "offset not pulled back"
        );
        assert!((z[0] - zr[0]).norm() > 0.9);
    }
}
