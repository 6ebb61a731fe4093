//! The engine and the controller law, checked without a learned model.

use arm_sim::{
    ArmSpec, ConstantReference, Disturbances, LinkTarget, Obstacle, Push, RunSettings, command,
    euler_rate_matrix, simulate,
};
use continuum_kinematics::rotation_from_euler;
use nalgebra::{Isometry3, Matrix4, Point3, Vector3, Vector4};
use proptest::prelude::*;

fn spec(links: usize, gravity: f64) -> ArmSpec {
    ArmSpec {
        links,
        rest_length: 0.4,
        base: Isometry3::identity(),
        mass_per_metre: 1.0,
        radius: 0.008,
        gravity: Vector3::new(0.0, 0.0, -gravity),
        youngs_modulus: 0.0,
        dt: 0.001,
        substeps: 4,
    }
}

fn reference(q: &[Vector4<f64>], kp: f64, kv: f64) -> ConstantReference {
    ConstantReference {
        targets: q
            .iter()
            .map(|q| LinkTarget {
                q: *q,
                dq: Vector4::zeros(),
                kp: Matrix4::identity() * kp,
                kv: Matrix4::identity() * kv,
            })
            .collect(),
    }
}

fn bent(links: usize, bend: f64) -> Vec<Vector4<f64>> {
    (0..links)
        .map(|k| Vector4::new(0.05 * k as f64, bend, -0.5 * bend, 0.001))
        .collect()
}

#[test]
fn zero_error_holds_a_constant_reference_exactly() {
    let n = 6;
    let q = bent(n, 0.15);
    let r = reference(&q, 400.0, 40.0);
    let run = RunSettings {
        arm: spec(n, 0.0),
        end_s: 1.0,
        sample_every: 100,
    };
    let trace = simulate(&r, &run, &Disturbances::default()).expect("runs");
    let start = trace.step_tip[0];
    // The arm starts on the reference shape: its tip is the reference tip.
    assert!((start - trace.step_reference_tip[0]).norm() < 1e-12);
    let worst = trace
        .step_tip
        .iter()
        .map(|p| (p - start).norm())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "the tip moved by {worst} m");
    assert!(trace.peak_actuation < 1e-6, "{}", trace.peak_actuation);
}

#[test]
fn a_displaced_arm_returns_to_the_reference() {
    let n = 5;
    let q = bent(n, 0.1);
    let r = reference(&q, 400.0, 40.0);
    let run = RunSettings {
        arm: spec(n, 0.0),
        end_s: 1.5,
        sample_every: 100,
    };
    // A push moves it away; after the push, the controller brings it back.
    let push = Push {
        start_s: 0.1,
        duration_s: 0.3,
        force: Vector3::new(0.0, 0.02, 0.0),
    };
    let trace = simulate(
        &r,
        &run,
        &Disturbances {
            pushes: vec![push],
            obstacle: None,
        },
    )
    .expect("runs");
    let target = trace.step_reference_tip[0];
    let peak = trace
        .step_tip
        .iter()
        .map(|p| (p - target).norm())
        .fold(0.0, f64::max);
    let end = (trace.step_tip.last().copied().unwrap_or(target) - target).norm();
    assert!(peak > 1e-4, "the push moved the tip by only {peak} m");
    assert!(
        end < 0.01 * peak,
        "the tip stayed {end} m away (peak {peak})"
    );
}

/// The largest rise of the passive arm's energy over 10 s at step `dt`, J,
/// the energy scale `m g L0`, and how far the tip swung, m.
fn energy_rise(dt: f64) -> (f64, f64, f64) {
    let n = 8;
    // Bent out of the vertical plane, released under gravity with no gains.
    let q = bent(n, 0.2);
    let arm = ArmSpec {
        dt,
        ..spec(n, 9.81)
    };
    let mut sim = arm_sim::ArmSim::new(&arm, &q, &vec![Vector4::zeros(); n]).expect("builds");
    let e0 = sim.energy();
    let tip0 = sim.tip();
    let mut most: f64 = e0;
    let mut moved: f64 = 0.0;
    for _ in 0..(10.0 / dt).round() as usize {
        sim.step().expect("steps");
        most = most.max(sim.energy());
        moved = moved.max((sim.tip() - tip0).norm());
    }
    (most - e0, arm.total_mass() * 9.81 * arm.rest_length, moved)
}

/// rapier's multibody integrator is first order and not symplectic: the
/// undamped passive arm gains a little energy, linearly in time and in the
/// step (docs/closed-loop.md has the numbers). Checked: the gain over 10 s at
/// the default 1 ms step stays below 5 % of `m g L0`, and it vanishes with
/// the step (a quarter of the step, at most 0.35 of the gain): the engine
/// creates no energy in the limit, and none at a rate that matters against
/// the controllers' damping.
#[test]
fn the_passive_undamped_arm_creates_no_energy_over_10_s() {
    let (rise, scale, moved) = energy_rise(0.001);
    // The arm did swing (the check is not vacuous).
    assert!(moved > 0.05, "{moved}");
    assert!(
        rise <= 0.05 * scale,
        "energy rose by {rise} J (scale {scale} J)"
    );
    let (fine, _, _) = energy_rise(0.00025);
    assert!(
        fine <= 0.35 * rise.max(1e-9 * scale),
        "the rise does not shrink with the step: {rise} J at 1 ms, {fine} J at 0.25 ms"
    );
}

#[test]
fn the_same_inputs_give_identical_runs() {
    let n = 4;
    let q = bent(n, 0.1);
    let r = reference(&q, 100.0, 20.0);
    let run = RunSettings {
        arm: spec(n, 9.81),
        end_s: 0.3,
        sample_every: 7,
    };
    let d = Disturbances {
        pushes: vec![Push {
            start_s: 0.05,
            duration_s: 0.1,
            force: Vector3::new(0.0, 0.05, 0.0),
        }],
        obstacle: Some(Obstacle {
            centre: Point3::new(0.3, 0.06, 0.0),
            radius: 0.03,
        }),
    };
    let a = simulate(&r, &run, &d).expect("runs");
    let b = simulate(&r, &run, &d).expect("runs");
    assert_eq!(a, b);
}

#[test]
fn an_obstacle_in_the_way_pushes_back() {
    let n = 4;
    let q: Vec<Vector4<f64>> = vec![Vector4::zeros(); n];
    let r = reference(&q, 400.0, 40.0);
    let run = RunSettings {
        arm: spec(n, 0.0),
        end_s: 0.5,
        sample_every: 10,
    };
    // The straight arm lies along x; a ball pushes it from the tip's side
    // ... is placed so that it overlaps the tip by 5 mm.
    let d = Disturbances {
        pushes: vec![],
        obstacle: Some(Obstacle {
            centre: Point3::new(0.4, 0.03 + 0.008 - 0.005, 0.0),
            radius: 0.03,
        }),
    };
    let t = simulate(&r, &run, &d).expect("runs");
    let peak = t.step_contact_n.iter().copied().fold(0.0, f64::max);
    assert!(peak > 0.0, "no contact force");
    let last = t.step_tip.last().copied().unwrap_or(Point3::origin());
    assert!(last.y < -1e-4, "the tip was not pushed aside: {last}");
}

#[test]
fn the_implicit_command_is_zero_without_error() {
    let t = LinkTarget {
        q: Vector4::new(0.1, 0.2, 0.3, 0.01),
        dq: Vector4::zeros(),
        kp: Matrix4::identity() * 1e4,
        kv: Matrix4::identity() * 200.0,
    };
    let d = command(&t, &t.q, &Vector4::zeros(), 0.001).expect("regular");
    assert_eq!(d, Vector4::zeros());
}

proptest! {
    #[test]
    fn euler_rates_give_the_angular_velocity(
        a in -1.0f64..1.0, b in -1.2f64..1.2, c in -1.0f64..1.0,
        da in -1.0f64..1.0, db in -1.0f64..1.0, dc in -1.0f64..1.0,
    ) {
        // Central differences: (R(+h) - R(-h)) R^T / 2h = [w]x, w in the
        // parent's frame.
        let h = 1e-5;
        let r0 = rotation_from_euler(a, b, c);
        let rp = rotation_from_euler(a + h * da, b + h * db, c + h * dc);
        let rm = rotation_from_euler(a - h * da, b - h * db, c - h * dc);
        let s = (rp.matrix() - rm.matrix()) * r0.matrix().transpose() / (2.0 * h);
        let w_fd = Vector3::new(s[(2, 1)], s[(0, 2)], s[(1, 0)]);
        let w = euler_rate_matrix(a, b) * Vector3::new(da, db, dc);
        prop_assert!((w - w_fd).norm() < 1e-5, "{w} vs {w_fd}");
    }

    #[test]
    fn the_implicit_command_moves_towards_the_target(
        e in proptest::collection::vec(-0.2f64..0.2, 4),
        kp in 1.0f64..1e5, kv in 0.1f64..1e3,
    ) {
        let q = Vector4::new(e[0], e[1], e[2], 0.1 * e[3]);
        let t = LinkTarget {
            q: Vector4::zeros(),
            dq: Vector4::zeros(),
            kp: Matrix4::identity() * kp,
            kv: Matrix4::identity() * kv,
        };
        let d = command(&t, &q, &Vector4::zeros(), 0.001).expect("regular");
        // From rest, the rate change points against the error, never past it
        // in one step (backward Euler is stable at any gain).
        prop_assert!(d.dot(&q) <= 0.0);
        prop_assert!((d * 0.001).norm() <= q.norm() + 1e-12);
    }
}

#[test]
fn a_run_that_runs_away_stops_there_and_says_so() {
    // A push of 1e4 N on a 0.4 kg arm with axial springs of a soft material
    // stretches the links far beyond 10 rest lengths: the run stops at the
    // first such step, reports it, and keeps the finite steps before.
    let n = 4;
    let q = bent(n, 0.1);
    let r = reference(&q, 100.0, 20.0);
    let arm = ArmSpec {
        youngs_modulus: 3e5,
        ..spec(n, 0.0)
    };
    let run = RunSettings {
        arm,
        end_s: 1.0,
        sample_every: 10,
    };
    let d = Disturbances {
        pushes: vec![Push {
            start_s: 0.1,
            duration_s: 0.5,
            force: Vector3::new(1e4, 0.0, 0.0),
        }],
        obstacle: None,
    };
    let t = simulate(&r, &run, &d).expect("a diverging run is not an error");
    let stop = t.diverged.as_ref().expect("the run diverged");
    assert!(stop.t_s >= 0.1 && stop.t_s < 1.0, "{stop:?}");
    assert!(!stop.reason.is_empty());
    assert!(t.step_t.len() < 1001, "the run went on to the end");
    assert_eq!(t.step_t.len(), t.step_tip.len());
    assert!(
        t.step_tip.iter().all(|p| p.iter().all(|x| x.is_finite())) && t.peak_actuation.is_finite()
    );
}
