//! The controllers: what each link tracks and with which gains.
//!
//! Every controller tracks the learned mean shape: link `k` (arm index
//! `s_k = k / (N - 1)`) follows `q_hat(t, s_k)` and its time derivative
//! ([`Model::mean_at`]). They differ in the gains:
//!
//! * `learned`: the model's full 4 x 4 `Kp(t, s_k)`, `Kv(t, s_k)` of the
//!   time-directed system ([`Model::gains_at`]), changing along the task;
//! * `soft`, `stiff`: per link, the learned pair (Kp, Kv) at the grid time
//!   where the stiffness's largest singular value is smallest (`soft`) or
//!   largest (`stiff`), held constant (a pair taken together stays a
//!   consistent LQR pair, which an entry-wise minimum would not);
//! * `mean`: per link, the entry-wise time average of Kp and of Kv over the
//!   grid times.
//!
//! The gains are what the model says they are, accelerations: the command on
//! link `k` is `a_k = Kp (q_hat - q_k) + Kv (q_hat' - q_k')` in the joint
//! variables (rad/s^2, m/s^2). The simulator applies it as a change of the
//! joint velocities over each step ([`crate::simulate`]): a computed-torque
//! controller (generalized force `M(q) a`), without gravity compensation. The
//! arm-index-directed gains (`kp_s`, `kv_s`) are not used: they describe
//! how the learned shape varies along the arm, not a dynamics in time.

use nalgebra::{Matrix4, Vector4};
use stiffness_learn::{Model, NormKind, matrix_scalar};

use crate::SimError;

/// One of the four controllers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ControllerKind {
    /// The learned time-varying gains.
    Learned,
    /// Per link, the learned gains at their softest moment.
    Soft,
    /// Per link, the learned gains at their stiffest moment.
    Stiff,
    /// Per link, the time average of the learned gains.
    Mean,
}

impl ControllerKind {
    /// All four, in the order of the outputs.
    pub const ALL: [ControllerKind; 4] = [Self::Learned, Self::Soft, Self::Stiff, Self::Mean];

    /// The name in the command line and the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Self::Learned => "learned",
            Self::Soft => "soft",
            Self::Stiff => "stiff",
            Self::Mean => "mean",
        }
    }

    /// The kind named `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// What link `k` tracks at one moment and with which gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkTarget {
    /// Reference joint variables (rad, m).
    pub q: Vector4<f64>,
    /// Their rate (rad/s, m/s).
    pub dq: Vector4<f64>,
    /// Stiffness (1/s^2).
    pub kp: Matrix4<f64>,
    /// Damping (1/s).
    pub kv: Matrix4<f64>,
}

/// A source of link targets over time.
pub trait Reference {
    /// Number of links.
    fn links(&self) -> usize;
    /// The target of `link` at simulation time `time_s` (seconds, >= 0).
    ///
    /// # Errors
    /// Whatever the source refuses.
    fn target(&self, time_s: f64, link: usize) -> Result<LinkTarget, SimError>;
}

/// A constant target for every link (tests, and a reference for checks).
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantReference {
    /// One target per link.
    pub targets: Vec<LinkTarget>,
}

impl Reference for ConstantReference {
    fn links(&self) -> usize {
        self.targets.len()
    }
    fn target(&self, _time_s: f64, link: usize) -> Result<LinkTarget, SimError> {
        self.targets
            .get(link)
            .copied()
            .ok_or_else(|| SimError::Internal(format!("no target for link {link}")))
    }
}

/// A controller built from a learned model: the mean shape with one of the
/// four gain schedules. Past the task's end (`t > duration`) the reference
/// holds its final value (zero rate) with the final gains.
#[derive(Debug, Clone)]
pub struct ModelController<'m> {
    model: &'m Model,
    kind: ControllerKind,
    /// Arm index of every link.
    s: Vec<f64>,
    /// Per link (Kp, Kv) of a constant controller; empty for `learned`.
    constant: Vec<(Matrix4<f64>, Matrix4<f64>)>,
}

impl<'m> ModelController<'m> {
    /// The controller `kind` on the model's links.
    ///
    /// # Errors
    /// [`SimError::Model`] when the model refuses a query.
    pub fn new(model: &'m Model, kind: ControllerKind) -> Result<Self, SimError> {
        let n = model.links();
        let s: Vec<f64> = (0..n).map(|k| continuum_kinematics::link_s(k, n)).collect();
        let constant = match kind {
            ControllerKind::Learned => Vec::new(),
            _ => s
                .iter()
                .enumerate()
                .map(|(k, &sk)| constant_gains(model, kind, k, sk))
                .collect::<Result<_, _>>()?,
        };
        Ok(Self {
            model,
            kind,
            s,
            constant,
        })
    }

    /// Which controller.
    pub fn kind(&self) -> ControllerKind {
        self.kind
    }

    /// The normalised time of simulation time `time_s` (held at 1 after the
    /// task).
    pub fn normalised(&self, time_s: f64) -> f64 {
        (time_s / self.model.duration_s()).clamp(0.0, 1.0)
    }
}

/// The constant (Kp, Kv) of link `k` for a constant controller.
fn constant_gains(
    model: &Model,
    kind: ControllerKind,
    k: usize,
    s: f64,
) -> Result<(Matrix4<f64>, Matrix4<f64>), SimError> {
    let mut all = Vec::with_capacity(model.grid_t().len());
    for &t in model.grid_t() {
        let g = model
            .gains_at(t, s)
            .map_err(|source| SimError::Model { link: k, t, source })?;
        all.push((g.kp_t, g.kv_t));
    }
    let size = |m: &Matrix4<f64>| matrix_scalar(m, NormKind::Spectral);
    let pick = |better: fn(f64, f64) -> bool| {
        let mut best = all[0];
        for g in &all[1..] {
            if better(size(&g.0), size(&best.0)) {
                best = *g;
            }
        }
        best
    };
    Ok(match kind {
        ControllerKind::Soft => pick(|a, b| a < b),
        ControllerKind::Stiff => pick(|a, b| a > b),
        _ => {
            let m = all.len() as f64;
            let kp = all.iter().fold(Matrix4::zeros(), |acc, g| acc + g.0) / m;
            let kv = all.iter().fold(Matrix4::zeros(), |acc, g| acc + g.1) / m;
            (kp, kv)
        }
    })
}

impl Reference for ModelController<'_> {
    fn links(&self) -> usize {
        self.s.len()
    }

    fn target(&self, time_s: f64, link: usize) -> Result<LinkTarget, SimError> {
        let t = self.normalised(time_s);
        let s = *self
            .s
            .get(link)
            .ok_or_else(|| SimError::Internal(format!("no link {link}")))?;
        let err = |source| SimError::Model { link, t, source };
        let mean = self.model.mean_at(t, s).map_err(err)?;
        let dq = if time_s > self.model.duration_s() {
            Vector4::zeros()
        } else {
            mean.dq_dt
        };
        let (kp, kv) = match self.constant.get(link) {
            Some(&(kp, kv)) => (kp, kv),
            None => {
                let g = self.model.gains_at(t, s).map_err(err)?;
                (g.kp_t, g.kv_t)
            }
        };
        Ok(LinkTarget {
            q: mean.q,
            dq,
            kp,
            kv,
        })
    }
}
