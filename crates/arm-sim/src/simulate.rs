//! One closed-loop run: the controller commands every step, the engine steps.
//!
//! At every step of length `dt`, for every link, with the measured joint
//! variables `q`, `q'` and the target `(q_hat, q_hat', Kp, Kv)`, the
//! controller's change of the joint rates `delta` solves the backward-Euler
//! step of `q'' = Kp (q_hat - q) + Kv (q_hat' - q')`:
//!
//! `(I + dt Kv + dt^2 Kp) delta = dt [Kp (q_hat - q - dt q') + Kv (q_hat' - q')]`
//!
//! (implicit in the controller's own terms, so any positive gains are stable
//! at any step; with zero error and a constant reference `delta = 0`).
//! `delta` is added to the multibody's generalized velocities (Euler rates
//! turned into angular velocities), the rest elongation of every link's axial
//! spring is set to the reference's `dL` ([`ArmSim::set_axial_rest`]; the
//! material holds the learned length), then rapier steps: gravity, the push
//! on the tip, the obstacle's contact and the Coriolis and centrifugal forces
//! of the moving chain act through the engine's dynamics on top of the
//! command.

use continuum_kinematics::{Chain, LinkJoint};
use nalgebra::{Matrix4, Point3, Vector3, Vector4};

use crate::{ArmSim, ArmSpec, Reference, SimError};

/// A constant force on the tip over an interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// Start, seconds of simulation time.
    pub start_s: f64,
    /// Duration, seconds.
    pub duration_s: f64,
    /// Force, N in the world frame.
    pub force: Vector3<f64>,
}

impl Push {
    /// Whether the push acts at time `t` (seconds).
    pub fn active(&self, t: f64) -> bool {
        t >= self.start_s && t < self.start_s + self.duration_s
    }
}

/// A fixed ball in the workspace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Centre, metres in the world frame.
    pub centre: Point3<f64>,
    /// Radius, metres.
    pub radius: f64,
}

/// What happens in one run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Disturbances {
    /// Pushes on the tip, in time order.
    pub pushes: Vec<Push>,
    /// An obstacle, if any.
    pub obstacle: Option<Obstacle>,
}

/// The settings of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    /// The arm.
    pub arm: ArmSpec,
    /// Simulated time, seconds.
    pub end_s: f64,
    /// Record a sample every this many steps (>= 1); the first and last
    /// step are always recorded.
    pub sample_every: usize,
}

/// One recorded moment.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Simulation time, seconds.
    pub t: f64,
    /// The arm's points (base, link starts, tip), metres.
    pub points: Vec<Point3<f64>>,
    /// The tip of the reference shape at this time, metres.
    pub reference_tip: Point3<f64>,
    /// Contact force with the obstacle over the last step, N.
    pub contact_n: f64,
    /// Magnitude of the push on the tip, N.
    pub push_n: f64,
}

/// Everything one run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Time of every step (after it), seconds; index 0 is the start.
    pub step_t: Vec<f64>,
    /// The tip at every step, metres.
    pub step_tip: Vec<Point3<f64>>,
    /// The reference tip at every step, metres.
    pub step_reference_tip: Vec<Point3<f64>>,
    /// Contact force at every step, N.
    pub step_contact_n: Vec<f64>,
    /// The recorded samples.
    pub samples: Vec<Sample>,
    /// Largest commanded angular acceleration of any link's three rotations
    /// over the run, rad/s^2 (the norm of the command's rotation part).
    pub peak_actuation: f64,
    /// Where the run stopped early because the simulation diverged (`None`:
    /// it ran to the end). Everything above covers the steps before it, all
    /// finite.
    pub diverged: Option<Divergence>,
}

/// A run that stopped early: the engine's or the controller's state became
/// non-finite or ran away.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// Simulation time of the first bad step, seconds.
    pub t_s: f64,
    /// What was found.
    pub reason: String,
}

/// A tip farther from the base than this many rest lengths is a diverging
/// integration, not a motion of the controlled arm (the elongations are
/// millimetres).
const RUNAWAY_REST_LENGTHS: f64 = 10.0;

/// The reference shape's joint variables at `time_s`, and the chain's tip.
fn reference_shape(
    reference: &dyn Reference,
    chain: &Chain,
    time_s: f64,
    joints: &mut Vec<LinkJoint>,
) -> Result<Point3<f64>, SimError> {
    joints.clear();
    for k in 0..reference.links() {
        let q = reference.target(time_s, k)?.q;
        joints.push(LinkJoint::from_array([q[0], q[1], q[2], q[3]]));
    }
    let shape = chain.forward(joints)?;
    Ok(shape
        .frames()
        .last()
        .map_or(Point3::origin(), |f| Point3::from(f.translation.vector)))
}

/// The controller's change of the joint rates of one link over one step
/// (module docs); `None` when `I + dt Kv + dt^2 Kp` is singular.
pub fn command(
    target: &crate::LinkTarget,
    q: &Vector4<f64>,
    dq: &Vector4<f64>,
    dt: f64,
) -> Option<Vector4<f64>> {
    let a = Matrix4::identity() + target.kv * dt + target.kp * (dt * dt);
    let rhs = (target.kp * (target.q - q - dq * dt) + target.kv * (target.dq - dq)) * dt;
    a.lu().solve(&rhs)
}

/// Runs the arm from the reference's shape at t = 0 (at rest relative to it:
/// the reference's rates) under `disturbances` until `settings.end_s`.
///
/// A run whose engine or controller state becomes non-finite or runs away
/// (the tip beyond 10 rest lengths), meets the Euler singularity or a
/// singular controller step, stops there and says so in
/// [`Trace::diverged`]; the trace holds the finite steps before.
///
/// # Errors
/// A bad setting, the reference refusing a query.
pub fn simulate(
    reference: &dyn Reference,
    settings: &RunSettings,
    disturbances: &Disturbances,
) -> Result<Trace, SimError> {
    let spec = &settings.arm;
    spec.check()?;
    let n = spec.links;
    if reference.links() != n {
        return Err(SimError::Internal(format!(
            "the reference has {} links, the arm {n}",
            reference.links()
        )));
    }
    if !(settings.end_s.is_finite() && settings.end_s > 0.0 && settings.end_s <= 3600.0) {
        return Err(SimError::BadSetting {
            what: "end_s",
            value: format!("{}", settings.end_s),
            why: "must lie in (0, 3600] seconds",
        });
    }
    if settings.sample_every == 0 {
        return Err(SimError::BadSetting {
            what: "sample_every",
            value: "0".into(),
            why: "must be at least 1",
        });
    }
    let dt = spec.dt;
    let steps = (settings.end_s / dt).round().max(1.0) as usize;
    let chain = Chain::new(n, spec.rest_length, spec.base)?;
    let mut q0 = Vec::with_capacity(n);
    let mut dq0 = Vec::with_capacity(n);
    for k in 0..n {
        let t = reference.target(0.0, k)?;
        q0.push(t.q);
        dq0.push(t.dq);
    }
    let mut sim = ArmSim::new(spec, &q0, &dq0)?;
    sim.set_compensation(true);
    if let Some(o) = disturbances.obstacle {
        sim.add_obstacle(o.centre, o.radius)?;
    }
    let mut q = vec![Vector4::zeros(); n];
    let mut dq = vec![Vector4::zeros(); n];
    let mut delta = vec![Vector4::zeros(); n];
    let mut rest = vec![0.0; n];
    let mut joints = Vec::with_capacity(n);
    let mut trace = Trace {
        step_t: Vec::with_capacity(steps + 1),
        step_tip: Vec::with_capacity(steps + 1),
        step_reference_tip: Vec::with_capacity(steps + 1),
        step_contact_n: Vec::with_capacity(steps + 1),
        samples: Vec::with_capacity(steps / settings.sample_every + 2),
        peak_actuation: 0.0,
        diverged: None,
    };
    let push_at = |t: f64| {
        disturbances
            .pushes
            .iter()
            .filter(|p| p.active(t))
            .fold(Vector3::zeros(), |acc, p| acc + p.force)
    };
    let mut record =
        |sim: &ArmSim, trace: &mut Trace, step: usize, push: f64| -> Result<(), SimError> {
            let t = sim.time();
            let ref_tip = reference_shape(reference, &chain, t, &mut joints)?;
            let contact = sim.contact_force();
            trace.step_t.push(t);
            trace.step_tip.push(sim.tip());
            trace.step_reference_tip.push(ref_tip);
            trace.step_contact_n.push(contact);
            if step.is_multiple_of(settings.sample_every) || step == steps {
                let mut points = Vec::with_capacity(n + 1);
                sim.points(&mut points);
                trace.samples.push(Sample {
                    t,
                    points,
                    reference_tip: ref_tip,
                    contact_n: contact,
                    push_n: push,
                });
            }
            Ok(())
        };
    record(&sim, &mut trace, 0, 0.0)?;
    let mut points = Vec::with_capacity(n + 1);
    for step in 1..=steps {
        let t = sim.time();
        // A failure of the engine's or the controller's numbers ends the run
        // here and is reported with it; the trace keeps the steps before.
        let stepped = (|| -> Result<f64, SimError> {
            sim.read_state(&mut q, &mut dq)?;
            if !q.iter().chain(&dq).all(|v| v.iter().all(|x| x.is_finite())) {
                return Err(SimError::Diverged {
                    t,
                    what: "a joint variable or rate is not finite",
                });
            }
            let mut peak = 0.0_f64;
            for k in 0..n {
                let target = reference.target(t, k)?;
                let d = command(&target, &q[k], &dq[k], dt)
                    .ok_or(SimError::SingularStep { link: k, t })?;
                if !d.iter().all(|x| x.is_finite()) {
                    return Err(SimError::Diverged {
                        t,
                        what: "the commanded acceleration is not finite",
                    });
                }
                peak = peak.max(d.xyz().norm() / dt);
                delta[k] = d;
                rest[k] = target.q[3];
            }
            sim.add_joint_velocity(&q, &dq, &delta)?;
            sim.set_axial_rest(&rest)?;
            sim.set_tip_force(push_at(t));
            sim.step()?;
            sim.points(&mut points);
            if !points.iter().all(|p| p.iter().all(|x| x.is_finite())) {
                return Err(SimError::Diverged {
                    t: sim.time(),
                    what: "a link position is not finite",
                });
            }
            if (sim.tip().coords - spec.base.translation.vector).norm()
                > RUNAWAY_REST_LENGTHS * spec.rest_length
            {
                return Err(SimError::Diverged {
                    t: sim.time(),
                    what: "the tip is farther than 10 rest lengths from the base",
                });
            }
            if !sim.contact_force().is_finite() {
                return Err(SimError::Diverged {
                    t: sim.time(),
                    what: "the contact force is not finite",
                });
            }
            Ok(peak)
        })();
        match stepped {
            Ok(peak) => {
                trace.peak_actuation = trace.peak_actuation.max(peak);
                record(&sim, &mut trace, step, push_at(t).norm())?;
            }
            Err(
                e @ (SimError::Diverged { .. }
                | SimError::Singular { .. }
                | SimError::SingularStep { .. }
                | SimError::Kinematics(_)),
            ) => {
                trace.diverged = Some(Divergence {
                    t_s: t,
                    reason: e.to_string(),
                });
                break;
            }
            Err(e) => return Err(e),
        }
    }
    Ok(trace)
}
