//! The evaluation scenario, derived from the model before anything is
//! measured, and the measures of every controller (docs/closed-loop.md).
//!
//! Three runs per controller, each from the mean shape at t = 0:
//!
//! * (a) **undisturbed**: the final-phase tip error, RMS over normalised
//!   t in [0.8, 1] of the tip's distance to the tip of the learned mean shape;
//! * (b) **pushes**: a constant force on the tip at normalised t = 0.3
//!   (exploration) and t = 0.9 (final hold), each held for the settling time
//!   of the slowest (softest) controller; the peak distance of the tip from
//!   the undisturbed run's, per push, from the push's start until twice its
//!   duration later (or the next push);
//! * (c) **obstacle**: a fixed ball beside the mean tip's path at normalised
//!   t = 0.3, cutting into the path by a fixed depth; the peak contact force.
//!
//! After the task (t > 1) the reference holds the final shape, so the last
//! push is followed to its end.

use nalgebra::{Point3, Vector3};
use stiffness_learn::Model;

use crate::{
    ArmSpec, ControllerKind, Disturbances, Divergence, ModelController, Obstacle, Push, Reference,
    RunSettings, SimError, Trace, simulate,
};

/// The scenario's free choices, each documented with its default.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioOptions {
    /// Mass per metre of rest length, kg/m (default 1).
    pub mass_per_metre: f64,
    /// Radius of the links as a fraction of the rest length (default 0.02).
    pub radius_fraction: f64,
    /// Gravity along the world's -z, m/s^2 (default 0: none).
    pub gravity: f64,
    /// Young's modulus of the arm's material, Pa: the passive axial
    /// stiffness of the elongations ([`ArmSpec::youngs_modulus`]; default
    /// 3e5, the soft rod of the fixtures' demonstrations; 0: none).
    pub youngs_modulus: f64,
    /// Time step, seconds (default 0.001).
    pub dt: f64,
    /// Engine substeps per step (default 1: the controller commands once per
    /// step; rapier's own default is 4, about 3.4 times slower).
    pub substeps: usize,
    /// Normalised times of the pushes (default 0.3 and 0.9).
    pub push_times: Vec<f64>,
    /// Push force, N (default: 10 % of the arm's weight, `0.1 m 9.81`).
    pub push_force_n: Option<f64>,
    /// Normalised time at which the obstacle meets the mean tip's path
    /// (default 0.3; `None`: no obstacle run).
    pub obstacle_time: Option<f64>,
    /// Obstacle radius as a fraction of the rest length (default 0.05).
    pub obstacle_radius_fraction: f64,
    /// How deep the obstacle cuts into the mean tip's path, as a fraction of
    /// the rest length (default 0.02).
    pub obstacle_depth_fraction: f64,
    /// Record every this many steps (default 10).
    pub sample_every: usize,
}

impl Default for ScenarioOptions {
    fn default() -> Self {
        Self {
            mass_per_metre: 1.0,
            radius_fraction: 0.02,
            gravity: 0.0,
            youngs_modulus: 3e5,
            dt: 0.001,
            substeps: 1,
            push_times: vec![0.3, 0.9],
            push_force_n: None,
            obstacle_time: Some(0.3),
            obstacle_radius_fraction: 0.05,
            obstacle_depth_fraction: 0.02,
            sample_every: 10,
        }
    }
}

/// The scenario as run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The arm.
    pub arm: ArmSpec,
    /// The pushes of run (b), in time order.
    pub pushes: Vec<Push>,
    /// The obstacle of run (c).
    pub obstacle: Option<Obstacle>,
    /// Simulated time of every run, seconds.
    pub end_s: f64,
    /// The task's duration, seconds.
    pub task_s: f64,
    /// Record every this many steps.
    pub sample_every: usize,
}

/// Standard gravity, m/s^2 (for the default push force).
const G0: f64 = 9.81;

/// The slowest decay rate of the scalar PD error dynamics `e'' + kv e' + kp e = 0`.
fn slowest_rate(kp: f64, kv: f64) -> f64 {
    let disc = kv * kv - 4.0 * kp;
    if disc >= 0.0 {
        0.5 * (kv - disc.sqrt())
    } else {
        0.5 * kv
    }
}

/// A unit vector perpendicular to `v` and to the world's z axis (the x axis
/// instead when `v` is along z).
fn sideways(v: &Vector3<f64>) -> Vector3<f64> {
    let c = v.cross(&Vector3::z());
    if c.norm() > 1e-9 * v.norm().max(1e-300) {
        c.normalize()
    } else {
        let c = v.cross(&Vector3::x());
        if c.norm() > 0.0 {
            c.normalize()
        } else {
            Vector3::y()
        }
    }
}

fn check_fraction(what: &'static str, v: f64, why: &'static str, ok: bool) -> Result<(), SimError> {
    if ok && v.is_finite() {
        Ok(())
    } else {
        Err(SimError::BadSetting {
            what,
            value: format!("{v}"),
            why,
        })
    }
}

impl Scenario {
    /// The scenario for `model` (module docs).
    ///
    /// # Errors
    /// An option out of range ([`SimError::BadSetting`]), the model refusing
    /// a query.
    pub fn from_model(model: &Model, o: &ScenarioOptions) -> Result<Self, SimError> {
        check_fraction(
            "radius_fraction",
            o.radius_fraction,
            "must lie in (0, 0.5]",
            o.radius_fraction > 0.0 && o.radius_fraction <= 0.5,
        )?;
        check_fraction(
            "gravity",
            o.gravity,
            "must lie in [-100, 100] m/s^2",
            o.gravity.abs() <= 100.0,
        )?;
        for &t in &o.push_times {
            check_fraction(
                "push_times",
                t,
                "each must lie in [0, 1]",
                (0.0..=1.0).contains(&t),
            )?;
        }
        if o.push_times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(SimError::BadSetting {
                what: "push_times",
                value: format!("{:?}", o.push_times),
                why: "must increase",
            });
        }
        if let Some(f) = o.push_force_n {
            check_fraction(
                "push_force_n",
                f,
                "must lie in (0, 1e6] N",
                f > 0.0 && f <= 1e6,
            )?;
        }
        if let Some(t) = o.obstacle_time {
            check_fraction(
                "obstacle_time",
                t,
                "must lie in [0, 1]",
                (0.0..=1.0).contains(&t),
            )?;
        }
        check_fraction(
            "obstacle_radius_fraction",
            o.obstacle_radius_fraction,
            "must lie in (0, 1]",
            o.obstacle_radius_fraction > 0.0 && o.obstacle_radius_fraction <= 1.0,
        )?;
        check_fraction(
            "obstacle_depth_fraction",
            o.obstacle_depth_fraction,
            "must lie in [0, 0.5]",
            (0.0..=0.5).contains(&o.obstacle_depth_fraction),
        )?;
        let l = model.rest_length();
        let arm = ArmSpec {
            links: model.links(),
            rest_length: l,
            base: model.base().isometry(),
            mass_per_metre: o.mass_per_metre,
            radius: o.radius_fraction * l,
            gravity: Vector3::new(0.0, 0.0, -o.gravity),
            youngs_modulus: o.youngs_modulus,
            dt: o.dt,
            substeps: o.substeps,
        };
        arm.check()?;
        let task_s = model.duration_s();
        // Settling time of the softest controller: 4 time constants of its
        // slowest diagonal error dynamics, between 5 % and 25 % of the task.
        let soft = ModelController::new(model, ControllerKind::Soft)?;
        let mut rate = f64::INFINITY;
        for k in 0..arm.links {
            let g = soft.target(0.0, k)?;
            for i in 0..4 {
                if g.kp[(i, i)] > 0.0 && g.kv[(i, i)] > 0.0 {
                    rate = rate.min(slowest_rate(g.kp[(i, i)], g.kv[(i, i)]));
                }
            }
        }
        let settle = if rate.is_finite() && rate > 0.0 {
            4.0 / rate
        } else {
            f64::INFINITY
        };
        let duration = settle.clamp(0.05 * task_s, 0.25 * task_s);
        let force = o.push_force_n.unwrap_or(0.1 * arm.total_mass() * G0);
        let learned = ModelController::new(model, ControllerKind::Learned)?;
        let chain = continuum_kinematics::Chain::new(arm.links, l, arm.base)?;
        let shape_at = |t: f64| -> Result<continuum_kinematics::ArmShape, SimError> {
            let joints = (0..arm.links)
                .map(|k| {
                    let q = learned.target(t * task_s, k)?.q;
                    Ok(continuum_kinematics::LinkJoint::from_array([
                        q[0], q[1], q[2], q[3],
                    ]))
                })
                .collect::<Result<Vec<_>, SimError>>()?;
            Ok(chain.forward(&joints)?)
        };
        let mut pushes = Vec::with_capacity(o.push_times.len());
        for &t in &o.push_times {
            let shape = shape_at(t)?;
            let tip = shape.frames().last().copied().unwrap_or(arm.base);
            let tangent = tip.rotation * Vector3::x();
            pushes.push(Push {
                start_s: t * task_s,
                duration_s: duration,
                force: sideways(&tangent) * force,
            });
        }
        let obstacle = match o.obstacle_time {
            None => None,
            Some(t) => {
                let tip_at = |t: f64| -> Result<Point3<f64>, SimError> {
                    let s = shape_at(t.clamp(0.0, 1.0))?;
                    Ok(Point3::from(
                        s.frames()
                            .last()
                            .copied()
                            .unwrap_or(arm.base)
                            .translation
                            .vector,
                    ))
                };
                let p = tip_at(t)?;
                let h = 0.01;
                let mut v = tip_at(t + h)? - tip_at(t - h)?;
                if v.norm() < 1e-12 {
                    let shape = shape_at(t)?;
                    v = shape.frames().last().copied().unwrap_or(arm.base).rotation * Vector3::x();
                }
                let r = o.obstacle_radius_fraction * l;
                let depth = o.obstacle_depth_fraction * l;
                Some(Obstacle {
                    centre: p + sideways(&v) * (r + arm.radius - depth),
                    radius: r,
                })
            }
        };
        let end_s = pushes
            .iter()
            .map(|p| p.start_s + 2.0 * p.duration_s)
            .fold(task_s, f64::max);
        Ok(Self {
            arm,
            pushes,
            obstacle,
            end_s,
            task_s,
            sample_every: o.sample_every.max(1),
        })
    }

    fn settings(&self) -> RunSettings {
        RunSettings {
            arm: self.arm.clone(),
            end_s: self.end_s,
            sample_every: self.sample_every,
        }
    }
}

/// The three runs of one controller and their measures.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerResult {
    /// Which controller.
    pub kind: ControllerKind,
    /// Run (a).
    pub undisturbed: Trace,
    /// Run (b).
    pub pushed: Trace,
    /// Run (c) (`None` without an obstacle).
    pub obstacle: Option<Trace>,
    /// Run (a)'s tip error over normalised t in [0.8, 1], RMS, metres.
    pub final_tip_rms_m: f64,
    /// Per push, the peak distance of run (b)'s tip from run (a)'s, metres.
    pub push_peak_deviation_m: Vec<f64>,
    /// Run (c)'s peak contact force, N (0 without an obstacle).
    pub contact_peak_force_n: f64,
    /// The largest commanded angular acceleration over the three runs, rad/s^2.
    pub peak_actuation: f64,
}

impl ControllerResult {
    /// The runs that stopped early, by name (`undisturbed`, `pushes`,
    /// `obstacle`), in that order; the measures above cover what each run
    /// simulated before.
    pub fn divergences(&self) -> Vec<(&'static str, &Divergence)> {
        [
            ("undisturbed", Some(&self.undisturbed)),
            ("pushes", Some(&self.pushed)),
            ("obstacle", self.obstacle.as_ref()),
        ]
        .into_iter()
        .filter_map(|(name, t)| t.and_then(|t| t.diverged.as_ref()).map(|d| (name, d)))
        .collect()
    }

    /// The earliest time any of the three runs diverged, seconds (`None`: all
    /// ran to the end).
    pub fn diverged_at_s(&self) -> Option<f64> {
        self.divergences()
            .iter()
            .map(|(_, d)| d.t_s)
            .reduce(f64::min)
    }
}

/// Start of the final phase, normalised time.
pub const FINAL_PHASE: f64 = 0.8;

/// Runs the scenario for one controller. A run that diverges stops there
/// ([`ControllerResult::divergences`]); the measures cover what was
/// simulated (a push whose window was not reached has deviation 0).
///
/// # Errors
/// A bad setting or the model refusing a query ([`simulate`]).
pub fn run_controller(
    model: &Model,
    kind: ControllerKind,
    scenario: &Scenario,
) -> Result<ControllerResult, SimError> {
    let controller = ModelController::new(model, kind)?;
    let settings = scenario.settings();
    let undisturbed = simulate(&controller, &settings, &Disturbances::default())?;
    let pushed = simulate(
        &controller,
        &settings,
        &Disturbances {
            pushes: scenario.pushes.clone(),
            obstacle: None,
        },
    )?;
    let obstacle = match scenario.obstacle {
        Some(o) => Some(simulate(
            &controller,
            &settings,
            &Disturbances {
                pushes: Vec::new(),
                obstacle: Some(o),
            },
        )?),
        None => None,
    };
    let (lo, hi) = (FINAL_PHASE * scenario.task_s, scenario.task_s);
    let eps = 0.5 * scenario.arm.dt;
    let (mut sum, mut count) = (0.0, 0usize);
    for ((t, tip), r) in undisturbed
        .step_t
        .iter()
        .zip(&undisturbed.step_tip)
        .zip(&undisturbed.step_reference_tip)
    {
        if *t >= lo - eps && *t <= hi + eps {
            sum += (tip - r).norm_squared();
            count += 1;
        }
    }
    let final_tip_rms_m = if count > 0 {
        (sum / count as f64).sqrt()
    } else {
        0.0
    };
    let mut push_peak_deviation_m = Vec::with_capacity(scenario.pushes.len());
    for (i, p) in scenario.pushes.iter().enumerate() {
        let until = scenario
            .pushes
            .get(i + 1)
            .map_or(f64::INFINITY, |q| q.start_s)
            .min(p.start_s + 2.0 * p.duration_s);
        let peak = pushed
            .step_t
            .iter()
            .zip(pushed.step_tip.iter().zip(&undisturbed.step_tip))
            .filter(|(t, _)| **t >= p.start_s - eps && **t <= until + eps)
            .map(|(_, (a, b))| (a - b).norm())
            .fold(0.0, f64::max);
        push_peak_deviation_m.push(peak);
    }
    let contact_peak_force_n = obstacle.as_ref().map_or(0.0, |o| {
        o.step_contact_n.iter().copied().fold(0.0, f64::max)
    });
    let peak_actuation = [Some(&undisturbed), Some(&pushed), obstacle.as_ref()]
        .into_iter()
        .flatten()
        .map(|t| t.peak_actuation)
        .fold(0.0, f64::max);
    Ok(ControllerResult {
        kind,
        undisturbed,
        pushed,
        obstacle,
        final_tip_rms_m,
        push_peak_deviation_m,
        contact_peak_force_n,
        peak_actuation,
    })
}
