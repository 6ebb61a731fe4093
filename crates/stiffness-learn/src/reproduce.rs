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

use continuum_kinematics::Chain;
use nalgebra::{Matrix4, Point3, Vector4};
use rayon::prelude::*;
use ts_grid::Grid;

use crate::error::Stage;
use crate::kinematics::{self, Joint};
use crate::{LearnError, Model};

/// Names of the joint variables, in order.
pub const JOINT_NAMES: [&str; 4] = ["theta_x", "theta_y", "theta_z", "dl"];

/// An offset of the joint variables (radians, metres) on the links whose arm
/// index lies in `s_range`, added to the arm's state at the normalised time
/// `onset` (a push that displaces the arm at that instant; 0 = the start).
///
/// Syntax (`--perturb`): comma-separated `NAME=VALUE` pairs with NAME one of
/// `theta_x`, `theta_y`, `theta_z`, `dl`, optionally followed by `@S0:S1` to
/// restrict it to links with S0 <= s <= S1 and by `@t=T` for the onset
/// (normalised time, 0 <= T <= 1; applied at the first grid time >= T), e.g.
/// `theta_y=0.1,dl=0.002@0.5:1@t=0.9`. The range and the onset apply to the
/// whole perturbation; the empty string is none. Both belong to the
/// time-directed system ([`reproduce()`]); [`reproduce_static`] refuses them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Perturbation {
    /// Offsets of theta_x, theta_y, theta_z (rad) and dl (m).
    pub offsets: [f64; 4],
    /// Arm-index range of the perturbed links.
    pub s_range: (f64, f64),
    /// Normalised time at which the offsets are added to the arm's state.
    pub onset: f64,
}

impl Default for Perturbation {
    fn default() -> Self {
        Self {
            offsets: [0.0; 4],
            s_range: (0.0, 1.0),
            onset: 0.0,
        }
    }
}

impl Perturbation {
    /// Whether a link range or an onset is given (what only the
    /// time-directed system can honour).
    pub fn is_localised(&self) -> bool {
        self.s_range != (0.0, 1.0) || self.onset != 0.0
    }
}

impl FromStr for Perturbation {
    type Err = LearnError;

    fn from_str(text: &str) -> Result<Self, LearnError> {
        use crate::model_format::shorten;
        let bad =
            |m: String| LearnError::InvalidRequest(format!("--perturb '{}': {m}", shorten(text)));
        let mut p = Perturbation::default();
        let mut sections = text.split('@');
        let pairs = sections.next().unwrap_or_default();
        let (mut range, mut onset) = (None, None);
        for section in sections {
            let section = section.trim();
            if let Some(t) = section.strip_prefix("t=") {
                if onset.replace(t).is_some() {
                    return Err(bad("the onset @t=T is given twice".into()));
                }
            } else if range.replace(section).is_some() {
                return Err(bad("the link range @S0:S1 is given twice".into()));
            }
        }
        if let Some(t) = onset {
            let t: f64 = t
                .trim()
                .parse()
                .map_err(|_| bad(format!("onset '{}' is not a number", shorten(t))))?;
            if !(t.is_finite() && (0.0..=1.0).contains(&t)) {
                return Err(bad(format!(
                    "the onset t={} is outside [0, 1] (normalised time)",
                    crate::model_format::show(t)
                )));
            }
            p.onset = t;
        }
        if let Some(r) = range {
            let (a, b) = r
                .split_once(':')
                .ok_or_else(|| bad("the range must read S0:S1".into()))?;
            let a: f64 = a
                .trim()
                .parse()
                .map_err(|_| bad(format!("'{}' is not a number", shorten(a))))?;
            let b: f64 = b
                .trim()
                .parse()
                .map_err(|_| bad(format!("'{}' is not a number", shorten(b))))?;
            if !(a.is_finite() && b.is_finite() && a <= b) {
                return Err(bad("the range needs finite S0 <= S1".into()));
            }
            p.s_range = (a, b);
        }
        for item in pairs.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| bad(format!("'{}' is not NAME=VALUE", shorten(item))))?;
            let idx = JOINT_NAMES
                .iter()
                .position(|n| *n == name.trim())
                .ok_or_else(|| {
                    bad(format!(
                        "unknown joint variable '{}' (theta_x, theta_y, theta_z, dl)",
                        shorten(name.trim())
                    ))
                })?;
            let v: f64 = value
                .trim()
                .parse()
                .map_err(|_| bad(format!("'{}' is not a number", shorten(value))))?;
            if !v.is_finite() {
                return Err(bad(format!("'{}' is not finite", shorten(value))));
            }
            p.offsets[idx] += v;
        }
        Ok(p)
    }
}

/// Why [`reproduce_static`] refuses a link range or an onset.
pub const STATIC_LOCALISED: &str = "--perturb: a link range (@S0:S1) or an onset (@t=T) applies to \
     --system time only; --system arm-index perturbs the base link of the static pose at every t";

/// The arm over time.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Normalised times.
    pub t: Vec<f64>,
    /// Times in seconds (t times the mean duration).
    pub time_s: Vec<f64>,
    /// Joint variables `[time][link]` (theta_x, theta_y, theta_z in rad, dL in m).
    pub joints: Vec<Vec<Vector4<f64>>>,
    /// Link end points `[time][0..=N]`, base first, metres.
    pub points: Vec<Vec<[f64; 3]>>,
    /// Marker positions `[time][marker]`, metres.
    pub markers: Vec<Vec<[f64; 3]>>,
}

/// The arm's shape at one instant: link end points (base first) and the
/// markers at their mean fractions of the arm's length, in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmPoints {
    /// Link end points, base first (N + 1 of them).
    pub points: Vec<[f64; 3]>,
    /// Marker positions (one per marker of the recordings).
    pub markers: Vec<[f64; 3]>,
}

/// The mean shape at one grid time.
#[derive(Debug, Clone, PartialEq)]
pub struct MeanShape {
    /// The grid t index (the grid time nearest the requested t).
    pub t_index: usize,
    /// That grid time.
    pub t: f64,
    /// The GMR mean joint variables of every link there (rad, m).
    pub joints: Vec<Vector4<f64>>,
    /// The shape of those joints.
    pub shape: ArmPoints,
}

impl Model {
    /// The mean arm shape (GMR mean joint variables through forward kinematics)
    /// at the grid time nearest `t`.
    ///
    /// # Errors
    /// [`LearnError::InvalidRequest`] for a t that is not finite;
    /// [`LearnError::Kinematics`] if the shape cannot be built (a non-positive
    /// link length).
    pub fn arm_shape(&self, t: f64) -> Result<MeanShape, LearnError> {
        if !t.is_finite() {
            return Err(LearnError::InvalidRequest(format!("t = {t} is not finite")));
        }
        let i = self.nearest_t_index(t);
        let joints: Vec<Vector4<f64>> = self.mean().row(i).to_vec();
        let chain = chain_of(self)?;
        let shape = shape_points(self, &chain, &joints, || {
            format!("mean shape at t index {i}")
        })?;
        Ok(MeanShape {
            t_index: i,
            t: self.grid_t()[i],
            joints,
            shape,
        })
    }
}

/// The validated chain of a model.
fn chain_of(model: &Model) -> Result<Chain, LearnError> {
    model
        .chain()
        .map_err(kinematics::kin_error(Stage::Reproduction, "the chain"))
}

/// Reference in standardised variables.
fn standardised_mean(model: &Model) -> Grid<Vector4<f64>> {
    let c = model.standardisation().centre();
    let s = model.standardisation().scale();
    model
        .mean()
        .map(|m| Vector4::from_fn(|v, _| (m[v] - c[v + 2]) / s[v + 2]))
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

/// One sequence the controller follows: nodes, reference, gains.
struct Course<'a> {
    /// Nodes of the independent variable.
    x: &'a [f64],
    /// Factor from `x` to the gains' units.
    scale: f64,
    /// Reference and its derivative at the nodes.
    zr: Vec<Vector4<f64>>,
    vr: Vec<Vector4<f64>>,
    /// Gains at the nodes.
    kp: Vec<Matrix4<f64>>,
    kv: Vec<Matrix4<f64>>,
}

/// Integrates `z'' = Kp (zr - z) + Kv (vr - z')` across the course's nodes
/// from `z0`, with `kick = (node, offset)` added to z on reaching that node;
/// returns z at every node.
fn integrate(
    c: &Course<'_>,
    z0: Vector4<f64>,
    kick: Option<(usize, Vector4<f64>)>,
) -> Vec<Vector4<f64>> {
    let n = c.x.len();
    let mut z = z0;
    let mut v = c.vr.first().copied().unwrap_or_else(Vector4::zeros);
    let mut out = Vec::with_capacity(n);
    let kick_at = |i: usize, z: &mut Vector4<f64>| {
        if let Some((_, offset)) = kick.filter(|k| k.0 == i) {
            *z += offset;
        }
    };
    kick_at(0, &mut z);
    out.push(z);
    for i in 0..n.saturating_sub(1) {
        let h = (c.x[i + 1] - c.x[i]) * c.scale;
        let wp = c.kp[i].norm().max(c.kp[i + 1].norm());
        let wv = c.kv[i].norm().max(c.kv[i + 1].norm());
        let m = (h * (4.0 * wp.sqrt() + 2.0 * wv)).ceil().clamp(1.0, 1e5) as usize;
        let hs = h / m as f64;
        for k in 0..m {
            let a = (k as f64 + 0.5) / m as f64;
            let p = c.kp[i] * (1.0 - a) + c.kp[i + 1] * a;
            let d = c.kv[i] * (1.0 - a) + c.kv[i + 1] * a;
            let r = c.zr[i] * (1.0 - a) + c.zr[i + 1] * a;
            let rv = c.vr[i] * (1.0 - a) + c.vr[i + 1] * a;
            v += (p * (r - z) + d * (rv - v)) * hs;
            z += v * hs;
        }
        kick_at(i + 1, &mut z);
        out.push(z);
    }
    out
}

fn to_physical(model: &Model, z: &Vector4<f64>) -> Vector4<f64> {
    let c = model.standardisation().centre();
    let s = model.standardisation().scale();
    Vector4::from_fn(|v, _| z[v] * s[v + 2] + c[v + 2])
}

fn p3(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// Link end points and marker positions of one shape.
fn shape_points(
    model: &Model,
    chain: &Chain,
    joints: &[Joint],
    context: impl FnOnce() -> String,
) -> Result<ArmPoints, LearnError> {
    let shape = kinematics::forward(chain, joints, Stage::Reproduction, context)?;
    let markers = model
        .marker_fractions()
        .iter()
        .map(|&f| p3(&kinematics::point_at_fraction(&shape, f)))
        .collect();
    Ok(ArmPoints {
        points: shape.points().iter().map(p3).collect(),
        markers,
    })
}

/// Drives every link with the time-directed controller from the mean initial
/// shape plus `perturb`, and returns the arm at every grid time.
///
/// # Errors
/// [`LearnError::NonFinite`] if the motion diverges, [`LearnError::Kinematics`]
/// if a shape cannot be built (e.g. a perturbation that makes a link length
/// non-positive).
pub fn reproduce(model: &Model, perturb: &Perturbation) -> Result<Trajectory, LearnError> {
    let zhat = standardised_mean(model);
    let scale = model.standardisation().scale();
    let gains = model.along_t();
    let per_link: Vec<Vec<Vector4<f64>>> = (0..zhat.ns())
        .into_par_iter()
        .map(|j| {
            let zr: Vec<Vector4<f64>> = zhat.col(j).copied().collect();
            let course = Course {
                x: model.grid_t(),
                scale: model.duration_s(),
                vr: derivative(&zr, model.grid_t(), model.duration_s()),
                zr,
                kp: gains.kp().col(j).copied().collect(),
                kv: gains.kv().col(j).copied().collect(),
            };
            let s = model.grid_s()[j];
            let kick =
                (s >= perturb.s_range.0 - 1e-12 && s <= perturb.s_range.1 + 1e-12).then(|| {
                    let at = course.x.partition_point(|&x| x < perturb.onset - 1e-12);
                    let offset = Vector4::from_fn(|v, _| perturb.offsets[v] / scale[v + 2]);
                    (at.min(course.x.len() - 1), offset)
                });
            integrate(&course, course.zr[0], kick)
        })
        .collect();
    let poses: Vec<Vec<Vector4<f64>>> = (0..zhat.nt())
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
///
/// # Errors
/// [`LearnError::InvalidRequest`] for a t outside [0, 1].
pub fn static_pose(model: &Model, t: f64) -> Result<Vec<Vector4<f64>>, LearnError> {
    if !(t.is_finite() && (0.0..=1.0).contains(&t)) {
        return Err(LearnError::InvalidRequest(format!(
            "t = {t} is outside [0, 1]"
        )));
    }
    let i = model.nearest_t_index(t);
    Ok(static_pose_at(
        model,
        &standardised_mean(model),
        i,
        &[0.0; 4],
    ))
}

fn static_pose_at(
    model: &Model,
    zhat: &Grid<Vector4<f64>>,
    i: usize,
    offset: &[f64; 4],
) -> Vec<Vector4<f64>> {
    let grid_s = model.grid_s();
    let ns = grid_s.len();
    let field = model.along_s();
    let ds_scale = if ns > 1 {
        field.step() / ((grid_s[ns - 1] - grid_s[0]) / (ns - 1) as f64)
    } else {
        1.0
    };
    let zr: Vec<Vector4<f64>> = zhat.row(i).to_vec();
    let course = Course {
        x: grid_s,
        scale: ds_scale,
        vr: derivative(&zr, grid_s, ds_scale),
        zr,
        kp: field.kp().row(i).to_vec(),
        kv: field.kv().row(i).to_vec(),
    };
    let sc = model.standardisation().scale();
    let kick = (0, Vector4::from_fn(|v, _| offset[v] / sc[v + 2]));
    integrate(&course, course.zr[0], Some(kick))
        .iter()
        .map(|z| to_physical(model, z))
        .collect()
}

/// At every grid time, the static pose of the arm-index-directed system
/// integrated from the base, with `perturb`'s offsets added at the base link.
///
/// # Errors
/// [`LearnError::InvalidRequest`] for a perturbation with a link range or an
/// onset (the static pose starts at the base at every t: neither has a
/// meaning there); otherwise as [`reproduce()`].
pub fn reproduce_static(model: &Model, perturb: &Perturbation) -> Result<Trajectory, LearnError> {
    if perturb.is_localised() {
        return Err(LearnError::InvalidRequest(STATIC_LOCALISED.into()));
    }
    let zhat = standardised_mean(model);
    let poses: Vec<Vec<Vector4<f64>>> = (0..zhat.nt())
        .into_par_iter()
        .map(|i| static_pose_at(model, &zhat, i, &perturb.offsets))
        .collect();
    trajectory_of(model, poses, "pose")
}

/// The arm at every grid time from its joint variables per (time, link):
/// an error naming the time if any value diverged, else the shape points.
fn trajectory_of(
    model: &Model,
    poses: Vec<Vec<Vector4<f64>>>,
    what: &str,
) -> Result<Trajectory, LearnError> {
    let chain = chain_of(model)?;
    let nt = poses.len();
    let grid_t = model.grid_t();
    let mut traj = Trajectory {
        t: grid_t.to_vec(),
        time_s: grid_t.iter().map(|t| t * model.duration_s()).collect(),
        joints: Vec::with_capacity(nt),
        points: Vec::with_capacity(nt),
        markers: Vec::with_capacity(nt),
    };
    for (joints, &t) in poses.into_iter().zip(grid_t) {
        if joints.iter().any(|j| j.iter().any(|v| !v.is_finite())) {
            return Err(LearnError::NonFinite {
                stage: Stage::Reproduction,
                what: format!("the {what} diverged at t = {t}"),
            });
        }
        let shape = shape_points(model, &chain, &joints, || format!("the {what} at t = {t}"))?;
        traj.joints.push(joints);
        traj.points.push(shape.points);
        traj.markers.push(shape.markers);
    }
    Ok(traj)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_perturbation_is_echoed_shortened() {
        let long = format!("theta_x={}", "7".repeat(100_000));
        let e = long.parse::<Perturbation>().unwrap_err().to_string();
        // 'theta_x=777...' is not finite: both echoes shortened.
        assert!(e.len() < 300, "{} characters", e.len());
        assert!(
            e.contains("(100008 characters)") && e.contains("(100000 characters)"),
            "{e}"
        );
        let e = format!("theta_x=1@{}", "x".repeat(5000))
            .parse::<Perturbation>()
            .unwrap_err()
            .to_string();
        assert!(
            e.len() < 300 && e.ends_with("the range must read S0:S1"),
            "{e}"
        );
    }

    #[test]
    fn perturbation_syntax() {
        let p: Perturbation = "theta_y=0.1, dl=-0.002@0.5:1".parse().unwrap();
        assert_eq!(p.offsets, [0.0, 0.1, 0.0, -0.002]);
        assert_eq!(p.s_range, (0.5, 1.0));
        assert_eq!(p.onset, 0.0);
        assert!(p.is_localised());
        let p: Perturbation = "theta_x=0.2@t=0.9".parse().unwrap();
        assert_eq!((p.offsets[0], p.s_range, p.onset), (0.2, (0.0, 1.0), 0.9));
        let p: Perturbation = "theta_x=0.2@t=0.5@0:0.5".parse().unwrap();
        assert_eq!((p.s_range, p.onset), ((0.0, 0.5), 0.5));
        assert_eq!("".parse::<Perturbation>().unwrap(), Perturbation::default());
        assert!(!Perturbation::default().is_localised());
        for bad in [
            "theta_q=1",
            "theta_x",
            "theta_x=abc",
            "theta_x=1@0.5",
            "theta_x=1@1:0",
            "dl=inf",
            "theta_x=1@t=1.5",
            "theta_x=1@t=-0.1",
            "theta_x=1@t=x",
            "theta_x=1@t=0.2@t=0.3",
            "theta_x=1@0:1@0:0.5",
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
        let course = Course {
            x: &x,
            scale: 2.0,
            vr: derivative(&zr, &x, 2.0),
            zr: zr.clone(),
            kp: vec![Matrix4::identity() * 400.0; n],
            kv: vec![Matrix4::identity() * 40.0; n],
        };
        let z = integrate(&course, zr[0], None);
        let err = z
            .iter()
            .zip(&zr)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(err < 0.02, "tracking error {err}");
        let z = integrate(&course, zr[0], Some((0, Vector4::repeat(0.5))));
        assert!(
            (z[n - 1] - zr[n - 1]).norm() < 0.01,
            "offset not pulled back"
        );
        assert!((z[0] - zr[0]).norm() > 0.9);
        // A kick at node 30: the arm tracks until then, jumps by the offset
        // there, and is pulled back before the end.
        let z = integrate(&course, zr[0], Some((30, Vector4::repeat(0.5))));
        assert!((z[29] - zr[29]).norm() < 0.02, "moved before the onset");
        assert!((z[30] - zr[30]).norm() > 0.9, "no jump at the onset");
        assert!(
            (z[n - 1] - zr[n - 1]).norm() < 0.2,
            "onset offset not pulled back"
        );
    }
}
