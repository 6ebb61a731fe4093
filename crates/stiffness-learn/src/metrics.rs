//! How close a reproduction comes to the demonstrations, over the whole task
//! and by phase: [`ReproductionMetrics`] from [`reproduction_metrics`].
//!
//! Every figure is taken on the reproduction's own time grid (the model's
//! `grid_t`). Each demonstration is resampled onto it by linear interpolation
//! of its recorded markers in its own normalised time
//! ([`normalised_times`](crate::normalised_times)); the demonstrations' mean
//! at a grid time is the plain average of those resampled markers. The *tip*
//! is the last marker of the recordings (the one farthest from the base) and
//! the reproduced marker with the same index.

use nalgebra::{Point3, Vector3};
use serde::Serialize;

use crate::prepare::{markers_at, normalised_times};
use crate::{LearnError, Recordings, Trajectory};

/// Where the final phase begins in normalised time: the window `t >= 0.8`
/// of the tip figures, as of the contrasts.
pub const FINAL_PHASE_START: f64 = 0.8;

/// Distances between a reproduction and the demonstrations, in metres. Each
/// is a root mean square (RMS) over grid times (and markers or demos), see
/// the field docs; docs/outputs.md of the repository states them as formulas.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReproductionMetrics {
    /// Every reproduced marker against the demos' mean marker, RMS over all
    /// grid times and markers.
    pub reproduction_rmse: f64,
    /// The demos' markers against their mean, RMS over grid times, markers and demos.
    pub demo_spread_rmse: f64,
    /// The reproduced tip against the demos' mean tip, RMS over all grid times.
    pub tip_error_task: f64,
    /// The demos' tips against their mean, RMS over all grid times and demos.
    pub tip_spread_task: f64,
    /// As `tip_error_task`, over the grid times with t >= [`FINAL_PHASE_START`].
    pub tip_error_final: f64,
    /// As `tip_spread_task`, over the grid times with t >= [`FINAL_PHASE_START`].
    pub tip_spread_final: f64,
    /// The reproduced tip's distance to the demos' mean tip at the last grid time (t = 1).
    pub tip_error_end: f64,
    /// The demos' tips against their mean at the last grid time, RMS over demos.
    pub tip_spread_end: f64,
}

/// Sums of squares and their counts.
#[derive(Default)]
struct Rms {
    sum: f64,
    n: usize,
}

impl Rms {
    fn add(&mut self, squared: f64) {
        self.sum += squared;
        self.n += 1;
    }

    fn value(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            (self.sum / self.n as f64).sqrt()
        }
    }
}

/// The metrics of `traj` (a reproduction of a model learned from `rec`).
///
/// # Errors
/// [`LearnError::InvalidRequest`] when there is nothing to compare: no demos
/// or grid times, a demo without samples, or a marker count that differs
/// between the recordings and the trajectory.
pub fn reproduction_metrics(
    rec: &Recordings,
    traj: &Trajectory,
) -> Result<ReproductionMetrics, LearnError> {
    let bad = |m: String| {
        Err(LearnError::InvalidRequest(format!(
            "reproduction metrics: {m}"
        )))
    };
    let m = rec.n_markers;
    if rec.demos.is_empty() || traj.t.is_empty() || m == 0 {
        return bad("no demonstrations, grid times or markers".into());
    }
    if traj.markers.len() != traj.t.len() || traj.markers.iter().any(|r| r.len() != m) {
        return bad(format!(
            "the trajectory does not hold {m} markers at each of its {} times",
            traj.t.len()
        ));
    }
    if let Some(d) = rec
        .demos
        .iter()
        .find(|d| d.times.is_empty() || d.times.len() != d.markers.len())
    {
        return bad(format!("demo {} has no samples or mismatched ones", d.id));
    }
    let times: Vec<Vec<f64>> = rec
        .demos
        .iter()
        .map(|d| normalised_times(&d.times))
        .collect();
    let tip = m - 1;
    let last = traj.t.len() - 1;
    let (mut all, mut spread) = (Rms::default(), Rms::default());
    let (mut tip_task, mut tip_spread_task) = (Rms::default(), Rms::default());
    let (mut tip_final, mut tip_spread_final) = (Rms::default(), Rms::default());
    let (mut tip_end, mut tip_spread_end) = (Rms::default(), Rms::default());
    for (i, &t) in traj.t.iter().enumerate() {
        let each: Vec<Vec<Point3<f64>>> = rec
            .demos
            .iter()
            .zip(&times)
            .map(|(d, tn)| markers_at(tn, &d.markers, t))
            .collect();
        let in_final = t >= FINAL_PHASE_START - 1e-12;
        for mk in 0..m {
            let mean = each.iter().map(|e| e[mk].coords).sum::<Vector3<f64>>() / each.len() as f64;
            let [x, y, z] = traj.markers[i][mk];
            let err = (Vector3::new(x, y, z) - mean).norm_squared();
            all.add(err);
            if mk == tip {
                tip_task.add(err);
                if in_final {
                    tip_final.add(err);
                }
                if i == last {
                    tip_end.add(err);
                }
            }
            for e in &each {
                let sq = (e[mk].coords - mean).norm_squared();
                spread.add(sq);
                if mk == tip {
                    tip_spread_task.add(sq);
                    if in_final {
                        tip_spread_final.add(sq);
                    }
                    if i == last {
                        tip_spread_end.add(sq);
                    }
                }
            }
        }
    }
    let out = ReproductionMetrics {
        reproduction_rmse: all.value(),
        demo_spread_rmse: spread.value(),
        tip_error_task: tip_task.value(),
        tip_spread_task: tip_spread_task.value(),
        tip_error_final: tip_final.value(),
        tip_spread_final: tip_spread_final.value(),
        tip_error_end: tip_end.value(),
        tip_spread_end: tip_spread_end.value(),
    };
    let values = [
        out.reproduction_rmse,
        out.demo_spread_rmse,
        out.tip_error_task,
        out.tip_spread_task,
        out.tip_error_final,
        out.tip_spread_final,
        out.tip_error_end,
        out.tip_spread_end,
    ];
    if values.iter().all(|v| v.is_finite()) {
        Ok(out)
    } else {
        bad("a distance is not finite".into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Demo;

    /// A demo whose every marker k sits at (k, 0, 0) plus `tip(t)` for the last one.
    fn demo(id: i64, times: &[f64], tip: impl Fn(f64) -> [f64; 3]) -> Demo {
        let tn = normalised_times(times);
        Demo {
            id,
            times: times.to_vec(),
            markers: tn
                .iter()
                .map(|&t| {
                    let [x, y, z] = tip(t);
                    vec![
                        Point3::new(0.0, 0.0, 0.0),
                        Point3::new(1.0, 0.0, 0.0),
                        Point3::new(2.0 + x, y, z),
                    ]
                })
                .collect(),
        }
    }

    fn trajectory(t: &[f64], tip: impl Fn(f64) -> [f64; 3]) -> Trajectory {
        Trajectory {
            t: t.to_vec(),
            time_s: t.to_vec(),
            joints: vec![Vec::new(); t.len()],
            points: vec![Vec::new(); t.len()],
            markers: t
                .iter()
                .map(|&t| {
                    let [x, y, z] = tip(t);
                    vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0 + x, y, z]]
                })
                .collect(),
        }
    }

    #[test]
    fn constant_offsets_give_the_hand_computed_distances() {
        // Two demos with the tip at +-a along y, the reproduction's tip b along z
        // off their mean (the other markers exact): tip error b, tip spread a.
        let (a, b) = (0.03, 0.004);
        let rec = Recordings {
            demos: vec![
                demo(1, &[0.0, 1.0, 2.0, 4.0], |_| [0.0, a, 0.0]),
                demo(2, &[10.0, 10.5, 13.0], |_| [0.0, -a, 0.0]),
            ],
            n_markers: 3,
        };
        let grid: Vec<f64> = (0..11).map(|i| i as f64 / 10.0).collect();
        let traj = trajectory(&grid, |_| [0.0, 0.0, b]);
        let m = reproduction_metrics(&rec, &traj).unwrap();
        for (v, want) in [
            (m.tip_error_task, b),
            (m.tip_error_final, b),
            (m.tip_error_end, b),
            (m.tip_spread_task, a),
            (m.tip_spread_final, a),
            (m.tip_spread_end, a),
            // three markers, one off by b: RMS b / sqrt(3); spread likewise
            (m.reproduction_rmse, b / 3f64.sqrt()),
            (m.demo_spread_rmse, a / 3f64.sqrt()),
        ] {
            assert!((v - want).abs() < 1e-15, "{v} against {want}: {m:?}");
        }
    }

    #[test]
    fn the_final_window_and_the_end_see_only_their_grid_times() {
        // Demos agree on a tip path; the reproduction is off by 0.1 until
        // t = 0.5, then by 0.02 for t in [0.6, 0.9), and 0.01 from t = 0.9.
        let path = |t: f64| [t, 0.0, 0.0];
        let rec = Recordings {
            demos: vec![
                demo(1, &[0.0, 0.5, 1.0], path),
                demo(2, &[0.0, 0.25, 0.5, 0.75, 1.0], path),
            ],
            n_markers: 3,
        };
        let grid: Vec<f64> = (0..11).map(|i| i as f64 / 10.0).collect();
        let off = |t: f64| {
            if t < 0.55 {
                0.1
            } else if t < 0.85 {
                0.02
            } else {
                0.01
            }
        };
        let traj = trajectory(&grid, |t| [t, off(t), 0.0]);
        let m = reproduction_metrics(&rec, &traj).unwrap();
        // final window t in {0.8, 0.9, 1.0}: offsets 0.02, 0.01, 0.01
        let fin = ((0.02f64.powi(2) + 2.0 * 0.01f64.powi(2)) / 3.0).sqrt();
        assert!((m.tip_error_final - fin).abs() < 1e-15, "{m:?}");
        assert!((m.tip_error_end - 0.01).abs() < 1e-15);
        // whole task: 6 grid times at 0.1, 3 at 0.02, 2 at 0.01
        let task = ((6.0 * 0.01 + 3.0 * 0.0004 + 2.0 * 0.0001) / 11.0f64).sqrt();
        assert!((m.tip_error_task - task).abs() < 1e-15);
        // the demos agree (linear path, interpolated exactly): no spread
        assert!(m.tip_spread_task < 1e-15 && m.tip_spread_final < 1e-15);
    }

    #[test]
    fn mismatched_shapes_are_errors_not_silent_zeros() {
        let rec = Recordings {
            demos: vec![demo(1, &[0.0, 1.0], |_| [0.0; 3])],
            n_markers: 3,
        };
        let mut traj = trajectory(&[0.0, 1.0], |_| [0.0; 3]);
        traj.markers[1].pop();
        assert!(reproduction_metrics(&rec, &traj).is_err());
        let empty = Recordings {
            demos: Vec::new(),
            n_markers: 3,
        };
        assert!(reproduction_metrics(&empty, &trajectory(&[0.0], |_| [0.0; 3])).is_err());
    }
}
