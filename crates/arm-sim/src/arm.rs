//! The arm as a rapier multibody: N rigid links joined by reduced-coordinate
//! joints with the model's joint variables, the base clamped.
//!
//! Link `k` of the model's chain turns by `Rx(theta_x) Ry(theta_y) Rz(theta_z)`
//! relative to link `k - 1` and then runs `L0 / N + dL` along its new local x
//! axis (continuum-kinematics). Rapier's multibody joint places a child at
//! `frame1 * T(linear coordinates) * R(joint rotation)` of its parent, so the
//! chain is cut one step later than the model's: body `k` is link `k` (its
//! frame at the link's start, a capsule of length `L0 / N` along x), and
//! joint `k` (between body `k - 1` and body `k`) carries the elongation
//! `dL` of link `k - 1` (a prismatic axis along the parent's x, offset by
//! `L0 / N`) and the three rotations of link `k` (a ball joint). Joint 0 (the
//! clamped base to body 0) has the rotations only; a small tip body on a last,
//! prismatic-only joint carries the elongation of the last link. That is 4 N
//! degrees of freedom, exactly the model's joint variables.
//!
//! Rapier's generalized velocities of a ball joint are the angular velocity
//! `w` in the parent's frame, not Euler-angle rates: `w = E(theta) theta'`
//! with `E = [e_x, Rx e_y, Rx Ry e_z]` (intrinsic x-y-z angles); the arm
//! converts both ways ([`ArmSim::read_state`], [`ArmSim::add_joint_velocity`]).
//! Rapier's default joint damping (0.1 on every angular degree of freedom) is
//! removed: the arm is undamped, all bending and torsional stiffness and all
//! damping come from the controller. The elongations alone have a stiffness
//! of their own, axial springs of the material's Young's modulus
//! ([`ArmSpec::youngs_modulus`], rapier's implicit joint springs): without
//! them the nearly massless prismatic joints, held only by the learned
//! `Kp[dL, dL]` (about 10 1/s^2 on the fixtures' models), stretch under the
//! chain's centrifugal and Coriolis forces, and the learned gains' large
//! couplings from `dL` into the bending angles (up to 2e3 rad/s^2 per metre)
//! turn that into a diverging bend (docs/results.md, "Closed loop").

use continuum_kinematics::{Chain, LinkJoint, euler_from_rotation};
use nalgebra::{Isometry3, Matrix3, Point3, Quaternion, UnitQuaternion, Vector3, Vector4};
use rapier3d_f64::prelude::{
    ColliderBuilder, ColliderHandle, GenericJointBuilder, JointAxesMask, MultibodyJointHandle,
    PhysicsWorld, Pose, RigidBodyBuilder, RigidBodyHandle, Rotation, Vector,
};

use crate::SimError;

/// The physical arm: geometry from the model, mass and thickness chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmSpec {
    /// Number of links N (the model's).
    pub links: usize,
    /// Rest length L0 of the whole arm, metres (the model's).
    pub rest_length: f64,
    /// Base frame (clamped): origin at the base, x along the arm.
    pub base: Isometry3<f64>,
    /// Mass per metre of rest length, kg/m (spread evenly over the links; the
    /// tip body has 5 % of one link's mass).
    pub mass_per_metre: f64,
    /// Radius of the links' capsules and of the tip ball, metres (contacts).
    pub radius: f64,
    /// Gravity, m/s^2 in the world frame (zero: none).
    pub gravity: Vector3<f64>,
    /// Young's modulus of the arm's material, Pa (zero: none): each
    /// elongation `dL` gets the axial stiffness of a rod of the links'
    /// radius, `E pi r^2 / (L0 / N)` N/m, integrated implicitly by the
    /// engine, about the rest elongation [`ArmSim::set_axial_rest`] sets
    /// (0 until set; [`crate::simulate`] sets it to the reference's `dL` every
    /// step). Bending and torsion get none (their stiffness is the
    /// controller's).
    pub youngs_modulus: f64,
    /// Time step, seconds.
    pub dt: f64,
    /// Engine substeps per step (rapier's `num_solver_iterations`, whose
    /// default is 4): the multibody's mass matrix is rebuilt and its
    /// dynamics integrated at `dt / substeps`; the controller commands once
    /// per step.
    pub substeps: usize,
}

impl ArmSpec {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::BadSetting`] naming the first field out of range.
    pub fn check(&self) -> Result<(), SimError> {
        let bad = |what, value: f64, why| {
            Err(SimError::BadSetting {
                what,
                value: format!("{value}"),
                why,
            })
        };
        if self.links == 0 || self.links > 1000 {
            return bad(
                "links",
                self.links as f64,
                "must be an integer from 1 to 1000",
            );
        }
        if !(self.rest_length.is_finite() && self.rest_length > 0.0) {
            return bad("rest_length", self.rest_length, "must be finite and > 0");
        }
        if !(self.mass_per_metre.is_finite() && self.mass_per_metre > 0.0) {
            return bad(
                "mass_per_metre",
                self.mass_per_metre,
                "must be finite and > 0",
            );
        }
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return bad("radius", self.radius, "must be finite and > 0");
        }
        if !(self.youngs_modulus.is_finite() && (0.0..=1e12).contains(&self.youngs_modulus)) {
            return bad(
                "youngs_modulus",
                self.youngs_modulus,
                "must lie in [0, 1e12] Pa",
            );
        }
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return bad("gravity", self.gravity.norm(), "must be finite");
        }
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= 0.1) {
            return bad("dt", self.dt, "must lie in (0, 0.1] seconds");
        }
        if self.substeps == 0 || self.substeps > 64 {
            return bad(
                "substeps",
                self.substeps as f64,
                "must be an integer from 1 to 64",
            );
        }
        Ok(())
    }

    /// Rest length of one link, metres.
    pub fn link_length(&self) -> f64 {
        self.rest_length / self.links as f64
    }

    /// Mass of one link, kg.
    pub fn link_mass(&self) -> f64 {
        self.mass_per_metre * self.link_length()
    }

    /// Passive axial stiffness of one link's elongation, N/m (module docs).
    pub fn axial_stiffness(&self) -> f64 {
        self.youngs_modulus * std::f64::consts::PI * self.radius * self.radius / self.link_length()
    }

    /// Total mass of the arm (links and tip body), kg.
    pub fn total_mass(&self) -> f64 {
        self.link_mass() * (self.links as f64 + TIP_MASS_FRACTION)
    }
}

/// The tip body's mass as a fraction of one link's.
const TIP_MASS_FRACTION: f64 = 0.05;

/// `E(a, b)`: Euler-angle rates (intrinsic x-y-z) to the angular velocity in
/// the parent's frame, `w = E theta'`.
pub fn euler_rate_matrix(a: f64, b: f64) -> Matrix3<f64> {
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    Matrix3::new(1.0, 0.0, sb, 0.0, ca, -sa * cb, 0.0, sa, ca * cb)
}

/// The time derivative of [`euler_rate_matrix`] at rates `rates`:
/// `dE/da a' + dE/db b'`.
pub fn euler_rate_derivative(a: f64, b: f64, rates: &Vector3<f64>) -> Matrix3<f64> {
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let (da, db) = (rates[0], rates[1]);
    let de_da = Matrix3::new(0.0, 0.0, 0.0, 0.0, -sa, -ca * cb, 0.0, ca, -sa * cb);
    let de_db = Matrix3::new(0.0, 0.0, cb, 0.0, 0.0, sa * sb, 0.0, 0.0, -ca * sb);
    de_da * da + de_db * db
}

fn to_vector(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        to_vector(&iso.translation.vector),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

fn to_na_rotation(r: &Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(r.w, r.x, r.y, r.z))
}

/// The arm in a rapier world, with an optional fixed obstacle.
pub struct ArmSim {
    world: PhysicsWorld,
    spec: ArmSpec,
    /// Bodies 0..N (links) and N (the tip body).
    bodies: Vec<RigidBodyHandle>,
    /// Joints 0..=N (joint k has body k as its child).
    joints: Vec<MultibodyJointHandle>,
    /// Offset of joint k's generalized coordinates in the multibody.
    offsets: Vec<usize>,
    obstacle: Option<ColliderHandle>,
    time: f64,
    push: Vector3<f64>,
    /// Cancel the engine's velocity-product and gravity forces every step
    /// ([`ArmSim::set_compensation`]).
    compensate: bool,
}

impl std::fmt::Debug for ArmSim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArmSim")
            .field("spec", &self.spec)
            .field("time", &self.time)
            .finish_non_exhaustive()
    }
}

impl ArmSim {
    /// Builds the arm at rest in the shape `joints` (one per link) with joint
    /// rates `rates` (one per link, (theta', dL') in rad/s and m/s).
    ///
    /// # Errors
    /// A bad [`ArmSpec`], a wrong number of joints, a shape the chain refuses
    /// (a non-positive link length), or an Euler singularity.
    pub fn new(
        spec: &ArmSpec,
        joints: &[Vector4<f64>],
        rates: &[Vector4<f64>],
    ) -> Result<Self, SimError> {
        spec.check()?;
        let n = spec.links;
        if joints.len() != n || rates.len() != n {
            return Err(SimError::Internal(format!(
                "{} joints and {} rates for {n} links",
                joints.len(),
                rates.len()
            )));
        }
        let l0 = spec.link_length();
        let chain = Chain::new(n, spec.rest_length, spec.base)?;
        let lj: Vec<LinkJoint> = joints
            .iter()
            .map(|q| LinkJoint::from_array([q[0], q[1], q[2], q[3]]))
            .collect();
        let shape = chain.forward(&lj)?;
        let mut world = PhysicsWorld::new();
        world.gravity = to_vector(&spec.gravity);
        world.integration_parameters.dt = spec.dt;
        world.integration_parameters.num_solver_iterations = spec.substeps;
        let root = world.insert_body(RigidBodyBuilder::fixed().pose(to_pose(&spec.base)));
        let mut bodies = Vec::with_capacity(n + 1);
        let frames = shape.frames();
        for k in 0..=n {
            // Body k's frame: the start of link k (frame k of the shape, whose
            // rotation is link k-1's; body k turns by link k's rotation).
            let pose = if k < n {
                let f = frames[k];
                Isometry3::from_parts(f.translation, f.rotation * lj[k].quaternion())
            } else {
                frames[n]
            };
            let rb = RigidBodyBuilder::dynamic()
                .pose(to_pose(&pose))
                .can_sleep(false);
            let collider = if k < n {
                ColliderBuilder::capsule_x(0.5 * l0, spec.radius)
                    .translation(Vector::new(0.5 * l0, 0.0, 0.0))
                    .mass(spec.link_mass())
                    .friction(0.0)
            } else {
                ColliderBuilder::ball(spec.radius)
                    .mass(spec.link_mass() * TIP_MASS_FRACTION)
                    .friction(0.0)
            };
            let (h, _) = world.insert(rb, collider);
            bodies.push(h);
        }
        let mut handles = Vec::with_capacity(n + 1);
        for k in 0..=n {
            let (parent, locked, frame1) = if k == 0 {
                (
                    root,
                    JointAxesMask::LIN_AXES,
                    Pose::from_translation(Vector::ZERO),
                )
            } else if k < n {
                (
                    bodies[k - 1],
                    JointAxesMask::LIN_Y | JointAxesMask::LIN_Z,
                    Pose::from_translation(Vector::new(l0, 0.0, 0.0)),
                )
            } else {
                (
                    bodies[k - 1],
                    JointAxesMask::LIN_Y | JointAxesMask::LIN_Z | JointAxesMask::ANG_AXES,
                    Pose::from_translation(Vector::new(l0, 0.0, 0.0)),
                )
            };
            let joint = GenericJointBuilder::new(locked)
                .local_frame1(frame1)
                .local_frame2(Pose::from_translation(Vector::ZERO))
                .contacts_enabled(false)
                .build();
            let h = world
                .insert_multibody_joint(parent, bodies[k], joint)
                .ok_or_else(|| SimError::Internal(format!("rapier refused joint {k}")))?;
            if k > 0 && spec.youngs_modulus > 0.0 {
                // The elongation of link k - 1: the material's axial spring
                // about the rest length (axis 0, the free linear x).
                let (mb, link) = world
                    .multibody_joints
                    .get_mut(h)
                    .ok_or_else(|| SimError::Internal(format!("no multibody joint {k}")))?;
                mb.link_mut(link)
                    .ok_or_else(|| SimError::Internal(format!("no multibody link {link}")))?
                    .joint
                    .set_spring(0, spec.axial_stiffness(), 0.0);
            }
            handles.push(h);
        }
        let mut sim = Self {
            world,
            spec: spec.clone(),
            bodies,
            joints: handles,
            offsets: Vec::new(),
            obstacle: None,
            time: 0.0,
            push: Vector3::zeros(),
            compensate: false,
        };
        // Settle the root: rapier roots a new multibody on a free joint and
        // turns it into a fixed one (removing its 6 degrees of freedom and
        // shifting every offset) at the first forward kinematics.
        {
            let world = &mut sim.world;
            let (mb, _) = world
                .multibody_joints
                .get_mut(sim.joints[0])
                .ok_or_else(|| SimError::Internal("no multibody".into()))?;
            mb.forward_kinematics(&world.bodies, true);
            if mb.ndofs() != 4 * n {
                return Err(SimError::Internal(format!(
                    "the multibody has {} degrees of freedom, not {}",
                    mb.ndofs(),
                    4 * n
                )));
            }
        }
        sim.offsets = (0..=n)
            .map(|k| {
                let (mb, link) = sim.multibody_link(k)?;
                Ok(mb
                    .link(link)
                    .ok_or_else(|| SimError::Internal(format!("no multibody link {link}")))?
                    .assembly_id())
            })
            .collect::<Result<_, SimError>>()?;
        sim.set_state(joints, rates)?;
        Ok(sim)
    }

    fn multibody_link(
        &self,
        k: usize,
    ) -> Result<(&rapier3d_f64::prelude::Multibody, usize), SimError> {
        self.world
            .multibody_joints
            .get(self.joints[k])
            .ok_or_else(|| SimError::Internal(format!("joint {k} is not in the multibody")))
    }

    /// The arm's settings.
    pub fn spec(&self) -> &ArmSpec {
        &self.spec
    }

    /// Simulation time, seconds.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sets the joint variables and rates of every link (from the zero pose).
    fn set_state(
        &mut self,
        joints: &[Vector4<f64>],
        rates: &[Vector4<f64>],
    ) -> Result<(), SimError> {
        let n = self.spec.links;
        let offsets = self.offsets.clone();
        let handle = self.joints[0];
        let world = &mut self.world;
        let (mb, _) = world
            .multibody_joints
            .get_mut(handle)
            .ok_or_else(|| SimError::Internal("no multibody".into()))?;
        let ndofs = mb.ndofs();
        let mut disp = vec![0.0; ndofs];
        let mut vel = vec![0.0; ndofs];
        for k in 0..=n {
            let o = offsets[k];
            let ang = if k == 0 { o } else { o + 1 };
            if k > 0 {
                disp[o] = joints[k - 1][3];
                vel[o] = rates[k - 1][3];
            }
            if k < n {
                let q = joints[k];
                let rv = LinkJoint::from_array([q[0], q[1], q[2], q[3]])
                    .quaternion()
                    .scaled_axis();
                let w = euler_rate_matrix(q[0], q[1]) * rates[k].xyz();
                for a in 0..3 {
                    disp[ang + a] = rv[a];
                    vel[ang + a] = w[a];
                }
            }
        }
        mb.apply_displacements(&disp);
        mb.generalized_velocity_mut().copy_from_slice(&vel);
        // The arm is undamped: all damping is the controller's.
        mb.damping_mut().fill(0.0);
        mb.forward_kinematics(&world.bodies, false);
        mb.update_rigid_bodies(&mut world.bodies, true);
        Ok(())
    }

    /// The joint variables `q` (theta_x, theta_y, theta_z, dL) and their
    /// rates of every link, in rad, m, rad/s, m/s.
    ///
    /// # Errors
    /// [`SimError::Singular`] at a 90 degree bend (the Euler rates are
    /// undefined there).
    pub fn read_state(
        &self,
        q: &mut [Vector4<f64>],
        dq: &mut [Vector4<f64>],
    ) -> Result<(), SimError> {
        let n = self.spec.links;
        let (mb, _) = self.multibody_link(0)?;
        let v = mb.generalized_velocity();
        for k in 0..=n {
            let (_, link_id) = self.multibody_link(k)?;
            let link = mb
                .link(link_id)
                .ok_or_else(|| SimError::Internal(format!("no multibody link {link_id}")))?;
            let joint = link.joint();
            let o = self.offsets[k];
            if k > 0 {
                q[k - 1][3] = joint.coords()[0];
                dq[k - 1][3] = v[o];
            }
            if k < n {
                let ang = if k == 0 { o } else { o + 1 };
                let r = to_na_rotation(&joint.joint_rot()).to_rotation_matrix();
                let (a, b, c) = euler_from_rotation(&r);
                let w = Vector3::new(v[ang], v[ang + 1], v[ang + 2]);
                let rates = euler_rate_matrix(a, b)
                    .try_inverse()
                    .ok_or(SimError::Singular {
                        link: k,
                        theta_y: b,
                        t: self.time,
                    })?;
                let th = rates * w;
                q[k][0] = a;
                q[k][1] = b;
                q[k][2] = c;
                dq[k][0] = th[0];
                dq[k][1] = th[1];
                dq[k][2] = th[2];
            }
        }
        Ok(())
    }

    /// Adds `delta` (per link, a change of (theta', dL') in rad/s and m/s) to
    /// the joint rates, at the current angles `q` and rates `dq`: the
    /// controller's command over one step (an acceleration `delta / dt` in
    /// the joint variables). The angular velocity of a ball joint changes by
    /// `E(theta) delta + dt E'(theta, theta') theta'` (`theta'` the new
    /// rates), so that the Euler-angle rates, not the angular velocity, are
    /// what the command accelerates: `w' = E theta'' + E' theta'`.
    ///
    /// # Errors
    /// A wrong number of links (a bug).
    pub fn add_joint_velocity(
        &mut self,
        q: &[Vector4<f64>],
        dq: &[Vector4<f64>],
        delta: &[Vector4<f64>],
    ) -> Result<(), SimError> {
        let n = self.spec.links;
        if q.len() != n || dq.len() != n || delta.len() != n {
            return Err(SimError::Internal("wrong number of links".into()));
        }
        let dt = self.spec.dt;
        let offsets = &self.offsets;
        let (mb, _) = self
            .world
            .multibody_joints
            .get_mut(self.joints[0])
            .ok_or_else(|| SimError::Internal("no multibody".into()))?;
        let mut v = mb.generalized_velocity_mut();
        for k in 0..=n {
            let o = offsets[k];
            if k > 0 {
                v[o] += delta[k - 1][3];
            }
            if k < n {
                let ang = if k == 0 { o } else { o + 1 };
                let rates = dq[k].xyz() + delta[k].xyz();
                let w = euler_rate_matrix(q[k][0], q[k][1]) * delta[k].xyz()
                    + euler_rate_derivative(q[k][0], q[k][1], &rates) * rates * dt;
                for a in 0..3 {
                    v[ang + a] += w[a];
                }
            }
        }
        Ok(())
    }

    /// Sets the rest elongation of every link's axial spring (m, one per
    /// link; no effect without a Young's modulus).
    ///
    /// # Errors
    /// A wrong number of links (a bug).
    pub fn set_axial_rest(&mut self, rest: &[f64]) -> Result<(), SimError> {
        let n = self.spec.links;
        if rest.len() != n {
            return Err(SimError::Internal("wrong number of links".into()));
        }
        let k = self.spec.axial_stiffness();
        if k == 0.0 {
            return Ok(());
        }
        for j in 1..=n {
            let (mb, link) = self
                .world
                .multibody_joints
                .get_mut(self.joints[j])
                .ok_or_else(|| SimError::Internal(format!("no multibody joint {j}")))?;
            mb.link_mut(link)
                .ok_or_else(|| SimError::Internal(format!("no multibody link {link}")))?
                .joint
                .set_spring(0, k, rest[j - 1]);
        }
        Ok(())
    }

    /// Sets the external force on the tip body, N in the world frame (held
    /// until changed).
    pub fn set_tip_force(&mut self, force: Vector3<f64>) {
        self.push = force;
    }

    /// Adds a fixed ball obstacle.
    ///
    /// # Errors
    /// A non-finite centre or a non-positive radius.
    pub fn add_obstacle(&mut self, centre: Point3<f64>, radius: f64) -> Result<(), SimError> {
        if !(radius.is_finite() && radius > 0.0 && centre.iter().all(|c| c.is_finite())) {
            return Err(SimError::BadSetting {
                what: "obstacle",
                value: format!("centre {centre}, radius {radius}"),
                why: "needs a finite centre and a finite radius > 0",
            });
        }
        let (_, c) = self.world.insert(
            RigidBodyBuilder::fixed().translation(to_vector(&centre.coords)),
            ColliderBuilder::ball(radius).friction(0.0),
        );
        self.obstacle = Some(c);
        Ok(())
    }

    /// Turns the computed-torque compensation on or off (off when built): with
    /// it, every step applies to every link the wrench that cancels the
    /// engine's own velocity-product forces (Coriolis, centrifugal,
    /// gyroscopic) and gravity at the state the step starts from
    /// ([`ArmSim::bias_wrenches`]), so that a change of the joint velocities
    /// is the only motion besides the pushes, the contacts and the axial
    /// springs.
    pub fn set_compensation(&mut self, on: bool) {
        self.compensate = on;
    }

    /// Per body (links, then the tip body), the world force at its centre of
    /// mass and the world torque that cancel, at the current positions and
    /// generalized velocities, the velocity-product forces and gravity the
    /// engine puts into the multibody's free acceleration.
    ///
    /// rapier forms, per body `i`, the bias acceleration of its centre of
    /// mass and of its rotation with zero joint accelerations (recursively
    /// from the clamped base: `alpha_i = alpha_p + w_p x w_j`,
    /// `a_i = a_p + 2 w_p x v_j + w_p x (w_p x s02) + alpha_p x s02 +
    /// w_i x (w_i x s23) + alpha_i x s23`, with `w_j`, `v_j` the joint's own
    /// angular and linear velocity, `s02` from the parent's centre of mass to
    /// the joint, `s23` from the joint to the body's centre of mass) and
    /// subtracts `m a_i` and `w_i x I w_i + I alpha_i` from the body's applied
    /// force and torque before solving for the generalized accelerations.
    /// Applying exactly these (plus `-m g`) as external forces leaves the
    /// applied forces alone in that solve: a computed-torque controller's
    /// `h(q, q') + g(q)`, computed from the engine's own state, exact at the
    /// start of the step (and over the step with one substep).
    ///
    /// # Errors
    /// A missing body or link (a bug).
    pub fn bias_wrenches(&self) -> Result<Vec<(Vector, Vector)>, SimError> {
        let n = self.spec.links;
        let (mb, _) = self.multibody_link(0)?;
        let v = mb.generalized_velocity();
        let gravity = self.world.gravity;
        let mut out = Vec::with_capacity(n + 1);
        // Parent's state: angular velocity, linear and angular bias
        // acceleration, centre of mass, linear velocity (the clamped base:
        // at rest).
        let mut parent_w = Vector::ZERO;
        let mut parent_v = Vector::ZERO;
        let mut parent_acc = Vector::ZERO;
        let mut parent_alpha = Vector::ZERO;
        let mut parent_com = to_vector(&self.spec.base.translation.vector);
        for k in 0..=n {
            let (_, link) = self.multibody_link(k)?;
            let rb = self
                .world
                .bodies
                .get(self.bodies[k])
                .ok_or_else(|| SimError::Internal(format!("no body {k}")))?;
            let jac = mb.body_jacobian(link);
            let vel = jac * v;
            let lin = Vector::new(vel[0], vel[1], vel[2]);
            let w = Vector::new(vel[3], vel[4], vel[5]);
            let com = rb.center_of_mass();
            let joint = rb.position().translation;
            let s02 = joint - parent_com;
            let s23 = com - joint;
            let wj = w - parent_w;
            let vj = lin - parent_v - parent_w.cross(com - parent_com) - wj.cross(s23);
            let alpha = parent_alpha + parent_w.cross(wj);
            let acc = parent_acc
                + 2.0 * parent_w.cross(vj)
                + parent_w.cross(parent_w.cross(s02))
                + parent_alpha.cross(s02)
                + w.cross(w.cross(s23))
                + alpha.cross(s23);
            let mprops = rb.mass_properties();
            let mass = mprops.effective_mass();
            let inertia = mprops.effective_angular_inertia();
            let force = mass * (acc - gravity);
            let torque = w.cross(inertia * w) + inertia * alpha;
            out.push((force, torque));
            parent_w = w;
            parent_v = lin;
            parent_acc = acc;
            parent_alpha = alpha;
            parent_com = com;
        }
        Ok(out)
    }

    /// Advances the engine by one time step.
    ///
    /// # Errors
    /// [`SimError::Diverged`] when a body's position becomes non-finite.
    pub fn step(&mut self) -> Result<(), SimError> {
        let tip = *self
            .bodies
            .last()
            .ok_or_else(|| SimError::Internal("no tip body".into()))?;
        let wrenches = if self.compensate {
            self.bias_wrenches()?
        } else {
            Vec::new()
        };
        for (k, h) in self.bodies.iter().enumerate() {
            if let Some(rb) = self.world.bodies.get_mut(*h) {
                rb.reset_forces(false);
                rb.reset_torques(false);
                if let Some((f, t)) = wrenches.get(k) {
                    rb.add_force(*f, true);
                    rb.add_torque(*t, true);
                }
                if *h == tip && self.push != Vector3::zeros() {
                    rb.add_force(to_vector(&self.push), true);
                }
            }
        }
        self.world.step();
        self.time += self.spec.dt;
        let p = self
            .world
            .bodies
            .get(tip)
            .ok_or_else(|| SimError::Internal("no tip body".into()))?
            .translation();
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return Err(SimError::Diverged {
                t: self.time,
                what: "the tip position is not finite",
            });
        }
        Ok(())
    }

    /// The base, the start of every link after the first, and the tip: N + 1
    /// points, metres.
    pub fn points(&self, out: &mut Vec<Point3<f64>>) {
        out.clear();
        for h in &self.bodies {
            if let Some(rb) = self.world.bodies.get(*h) {
                let p = rb.translation();
                out.push(Point3::new(p.x, p.y, p.z));
            }
        }
    }

    /// The tip's position, metres.
    pub fn tip(&self) -> Point3<f64> {
        self.bodies
            .last()
            .and_then(|h| self.world.bodies.get(*h))
            .map_or(Point3::origin(), |rb| {
                let p = rb.translation();
                Point3::new(p.x, p.y, p.z)
            })
    }

    /// The normal contact force between the arm and the obstacle over the
    /// last step, N (total impulse / dt; zero without an obstacle).
    pub fn contact_force(&self) -> f64 {
        let Some(c) = self.obstacle else {
            return 0.0;
        };
        self.world
            .contact_pairs_with(c)
            .map(|p| p.total_impulse_magnitude())
            .sum::<f64>()
            / self.spec.dt
    }

    /// Kinetic plus gravitational potential energy of the arm, plus the
    /// elastic energy of its axial springs, J.
    pub fn energy(&self) -> f64 {
        let dt = self.spec.dt;
        let g = self.world.gravity;
        let motion: f64 = self
            .bodies
            .iter()
            .filter_map(|h| self.world.bodies.get(*h))
            .map(|rb| rb.kinetic_energy() + rb.gravitational_potential_energy(dt, g))
            .sum();
        let k = self.spec.axial_stiffness();
        let elastic: f64 = (1..self.joints.len())
            .filter_map(|j| self.multibody_link(j).ok())
            .filter_map(|(mb, link)| mb.link(link))
            .map(|l| 0.5 * k * l.joint().coords()[0].powi(2))
            .sum();
        motion + elastic
    }
}
