//! A synthetic [`ReportInput`] of the paper's reaching task, for examples, tests and
//! benchmarks. Not a model of anything: smooth made-up numbers of the right shapes.

use std::f64::consts::PI;

use ts_grid::Grid;

use crate::input::{ArmSnapshot, DemoMarkers, Ellipse2, JointVariable, ReportInput, Row};

/// Arm length of the example, metres.
const ARM_LENGTH: f64 = 0.4;

/// Exploration amplitude over normalised time: high at first, small after ~0.55.
fn amplitude(t: f64) -> f64 {
    let x = (t / 0.55).clamp(0.0, 1.0);
    let smooth = x * x * (3.0 - 2.0 * x);
    0.8 * (1.0 - smooth) + 0.04
}

/// The two bending curvatures (in the x-y and x-z planes) of demo `d` at time `t`
/// (`d = None` is the mean).
fn curvatures(t: f64, d: Option<usize>) -> (f64, f64) {
    let (wiggle_a, wiggle_b) = match d {
        None => (0.0, 0.0),
        Some(d) => {
            let phase = 1.7 * d as f64 + 0.3;
            let freq = 1.5 + 0.37 * (d % 5) as f64;
            let a = amplitude(t);
            (
                a * (2.0 * PI * freq * t + phase).sin(),
                0.6 * a * (2.0 * PI * (freq + 0.5) * t + 2.0 * phase).cos(),
            )
        }
    };
    (
        1.4 * (1.0 - t) + 0.2 + wiggle_a,
        0.5 * (PI * t).sin() + wiggle_b,
    )
}

/// Point at arm index `s` for the given curvatures (integrated along the arm).
fn arm_point(s: f64, (ka, kb): (f64, f64)) -> [f64; 3] {
    let steps = 24;
    let ds = s / f64::from(steps);
    let mut p = [0.0; 3];
    for k in 0..steps {
        let u = (f64::from(k) + 0.5) * ds;
        let (a, b) = (ka * u, kb * u);
        p[0] += ARM_LENGTH * ds * a.cos() * b.cos();
        p[1] += ARM_LENGTH * ds * a.sin() * b.cos();
        p[2] += ARM_LENGTH * ds * b.sin();
    }
    p
}

fn uniform(n: usize) -> Vec<f64> {
    let den = n.saturating_sub(1).max(1) as f64;
    (0..n).map(|i| i as f64 / den).collect()
}

fn grid(grid_t: &[f64], grid_s: &[f64], f: impl Fn(f64, f64) -> f64) -> Grid<f64> {
    Grid::from_fn(grid_t.len(), grid_s.len(), |i, j| f(grid_t[i], grid_s[j]))
}

impl ReportInput {
    /// A synthetic input with an `nt` x `ns` grid and `n_demos` demonstrations
    /// (5 markers, 60 samples each), for examples, tests and benchmarks: smooth
    /// made-up numbers of the right shapes (an arm that explores, then settles),
    /// not a model of anything.
    #[must_use]
    pub fn example(nt: usize, ns: usize, n_demos: usize) -> Self {
        let grid_t = uniform(nt);
        let grid_s = uniform(ns);
        let samples = 60;
        let demos = (0..n_demos)
            .map(|d| {
                let t = uniform(samples);
                let markers = t
                    .iter()
                    .map(|&ti| {
                        let k = curvatures(ti, Some(d));
                        (0..5).map(|m| arm_point(f64::from(m) / 4.0, k)).collect()
                    })
                    .collect();
                DemoMarkers {
                    id: d as i64 + 1,
                    t,
                    markers,
                }
            })
            .collect();

        let spread = |t: f64, s: f64| amplitude(t) * (0.25 + 0.75 * s);
        let specs: [(&str, &str, f64); 4] = [
            ("theta_x", "rad", 0.01),
            ("theta_y", "rad", 0.06),
            ("theta_z", "rad", 0.03),
            ("dL", "m", 0.0004),
        ];
        let joints = specs
            .iter()
            .enumerate()
            .map(|(j, &(name, unit, scale))| {
                let jf = j as f64;
                let mean = move |t: f64, s: f64| {
                    scale * (4.0 * (1.0 - t) * (1.0 + 0.5 * s) + (PI * (t + 0.3 * jf)).sin())
                };
                JointVariable {
                    name: name.to_string(),
                    unit: unit.to_string(),
                    mean: grid(&grid_t, &grid_s, mean),
                    std: grid(&grid_t, &grid_s, |t, s| scale * (0.05 + 2.0 * spread(t, s))),
                    demos: (0..n_demos)
                        .map(|d| {
                            let phase = 1.3 * d as f64 + jf;
                            grid(&grid_t, &grid_s, |t, s| {
                                mean(t, s)
                                    + 2.0
                                        * scale
                                        * spread(t, s)
                                        * (2.0 * PI * 1.7 * t + phase).sin()
                            })
                        })
                        .collect(),
                }
            })
            .collect();

        let kp = |t: f64, s: f64| 1.0 / (0.02 + spread(t, s).powi(2));
        let kp_t_norm = grid(&grid_t, &grid_s, kp);
        let kp_s_norm = grid(&grid_t, &grid_s, |t, s| 0.3 * kp(t, 1.0 - 0.5 * s) + 2.0);

        let k = 12;
        let components = (0..k)
            .map(|c| {
                let tc = (c as f64 + 0.5) / k as f64;
                Ellipse2 {
                    mean: [tc, if c % 2 == 0 { 0.3 } else { 0.7 }],
                    cov: [[(0.5 / k as f64).powi(2), 0.002], [0.002, 0.03]],
                    weight: 1.0 / k as f64,
                }
            })
            .collect();

        let snapshot = |t: f64, wobble: f64| {
            let (ka, kb) = curvatures(t, None);
            let k = (ka + wobble, kb);
            ArmSnapshot {
                t,
                points: grid_s.iter().map(|&s| arm_point(s, k)).collect(),
                stiffness: grid_s.iter().map(|&s| kp(t, s)).collect(),
            }
        };
        let arm_snapshots = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
            .iter()
            .map(|&t| snapshot(t, 0.0))
            .collect();
        let reproduction = uniform(50)
            .iter()
            .map(|&t| snapshot(t, 0.05 * (1.0 - t) * (3.0 * PI * t).sin()))
            .collect();

        Self {
            title: "Learned stiffness of a continuum arm (synthetic example)".to_string(),
            summary: vec![
                Row::new("demos", n_demos),
                Row::new("markers", 5),
                Row::new("links", ns.saturating_sub(1)),
                Row::new("components", k),
                Row::new("fit_rmse", 0.0016),
                Row::new("reproduction_rmse", 0.0042),
                Row::new("learn_seconds", 0.83),
            ],
            settings: vec![
                Row::new("links", ns.saturating_sub(1)),
                Row::new("components", k),
                Row::new("smoother", "p-spline"),
                Row::new("lqr.horizon", "finite"),
                Row::new("lqr.terminal", "stationary"),
                Row::new("lqr.r", 1e-4),
                Row::new("gmm.init", "time"),
            ],
            grid_t,
            grid_s,
            duration_s: 6.0,
            demos,
            joints,
            components,
            kp_t_norm,
            kp_s_norm,
            kp_s_unit: "per unit s²".to_string(),
            arm_snapshots,
            reproduction,
            explore_end: Some(0.55),
            warnings: Vec::new(),
        }
    }
}
