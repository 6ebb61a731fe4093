//! Stage 1: checking the recordings, rescaling time to t in [0, 1], and the
//! joint variables of the N-link chain at every sample.

use continuum_kinematics::Chain;
use nalgebra::Point3;
use rayon::prelude::*;

use crate::error::Stage;
use crate::kinematics::{Extractor, Joint};
use crate::warnings::LearnWarning;
use crate::{LearnError, Recordings};

/// Fewest samples a demonstration must have.
pub const MIN_SAMPLES: usize = 4;

/// One demonstration after stage 1.
#[derive(Debug, Clone)]
pub(crate) struct DemoJoints {
    /// Normalised time of each sample, 0 to 1.
    pub t: Vec<f64>,
    /// `joints[sample][link]`.
    pub joints: Vec<Vec<Joint>>,
    /// `fracs[sample][marker]`: each marker's fraction of the arm's length.
    pub fracs: Vec<Vec<f64>>,
    /// Duration in seconds.
    pub duration: f64,
}

/// Checks the recordings before any work: at least one demo, at least three
/// markers, every sample with all markers, finite coordinates, strictly
/// increasing times, at least `min_samples` samples (and [`MIN_SAMPLES`]).
/// Returns the warnings (a single demonstration; marker 0 moving more than
/// the highest marker).
pub(crate) fn check_recordings(
    rec: &Recordings,
    min_samples: usize,
) -> Result<Vec<LearnWarning>, LearnError> {
    let bad = |m: String| Err(LearnError::InvalidDemos(m));
    if rec.demos.is_empty() {
        return bad("no demonstrations".into());
    }
    if rec.n_markers < 3 {
        return bad(format!(
            "at least 3 markers per sample are needed, found {}",
            rec.n_markers
        ));
    }
    let need = min_samples.max(MIN_SAMPLES);
    for d in &rec.demos {
        if d.times.len() != d.markers.len() {
            return bad(format!(
                "demo {}: {} times but {} marker sets",
                d.id,
                d.times.len(),
                d.markers.len()
            ));
        }
        if d.times.len() < need {
            return bad(format!(
                "demo {}: {} samples, at least {need} are needed for the chosen smoother",
                d.id,
                d.times.len()
            ));
        }
        for (k, w) in d.times.windows(2).enumerate() {
            if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
                return bad(format!(
                    "demo {}: times must increase strictly (sample {} at {} s follows {} s)",
                    d.id,
                    k + 1,
                    w[1],
                    w[0]
                ));
            }
        }
        for (k, m) in d.markers.iter().enumerate() {
            if m.len() != rec.n_markers {
                return bad(format!(
                    "demo {}: sample {k} (time {} s) has {} markers, the recordings have {}",
                    d.id,
                    d.times.get(k).copied().unwrap_or(f64::NAN),
                    m.len(),
                    rec.n_markers
                ));
            }
            if let Some(p) = m
                .iter()
                .position(|p| !p.coords.iter().all(|c| c.is_finite()))
            {
                return bad(format!(
                    "demo {}: sample {k}, marker {p}: coordinate is not finite",
                    d.id
                ));
            }
        }
        if let Some(t) = d.times.iter().find(|t| !t.is_finite()) {
            return bad(format!("demo {}: time {t} is not finite", d.id));
        }
    }
    let mut warnings = Vec::new();
    if rec.demos.len() == 1 {
        warnings.push(LearnWarning::SingleDemonstration);
    }
    warnings.extend(LearnWarning::base_motion(rec));
    Ok(warnings)
}

/// Normalised times of a demo: (time - first) / (last - first), clamped to
/// [0, 1] (what the pipeline calls t).
pub fn normalised_times(times: &[f64]) -> Vec<f64> {
    let t0 = times.first().copied().unwrap_or(0.0);
    let t1 = times.last().copied().unwrap_or(1.0);
    let span = t1 - t0;
    times
        .iter()
        .map(|&t| ((t - t0) / span).clamp(0.0, 1.0))
        .collect()
}

/// One sample's joints and marker fractions.
type JointsAndFractions = (Vec<Joint>, Vec<f64>);

/// Joint variables of every sample of every demo.
pub(crate) fn extract_all(rec: &Recordings, chain: &Chain) -> Result<Vec<DemoJoints>, LearnError> {
    rec.demos
        .par_iter()
        .map(|d| {
            let mut ex = Extractor::new(chain)?;
            let per: Result<Vec<JointsAndFractions>, LearnError> = d
                .markers
                .iter()
                .enumerate()
                .map(|(k, m)| {
                    ex.extract(m).map_err(|source| LearnError::Kinematics {
                        stage: Stage::JointVariables,
                        context: format!(
                            "demo {}, sample {k} (time {} s)",
                            d.id,
                            d.times.get(k).copied().unwrap_or(f64::NAN)
                        ),
                        source,
                    })
                })
                .collect();
            let (joints, fracs) = per?.into_iter().unzip();
            let duration =
                d.times.last().copied().unwrap_or(0.0) - d.times.first().copied().unwrap_or(0.0);
            Ok(DemoJoints {
                t: normalised_times(&d.times),
                joints,
                fracs,
                duration,
            })
        })
        .collect()
}

/// Each demo's recorded markers linearly interpolated at normalised time `t`.
pub(crate) fn markers_at(
    times_norm: &[f64],
    markers: &[Vec<Point3<f64>>],
    t: f64,
) -> Vec<Point3<f64>> {
    let n = times_norm.len();
    let k = times_norm
        .partition_point(|&x| x <= t)
        .clamp(1, n.max(2) - 1);
    let (a, b) = (k - 1, k.min(n - 1));
    let (ta, tb) = (times_norm[a], times_norm[b]);
    let u = if tb > ta {
        ((t - ta) / (tb - ta)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    markers[a]
        .iter()
        .zip(&markers[b])
        .map(|(p, q)| p + (q - p) * u)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Demo;

    fn demo(id: i64, n: usize, m: usize) -> Demo {
        Demo {
            id,
            times: (0..n).map(|k| 10.0 + 0.1 * k as f64).collect(),
            markers: (0..n)
                .map(|_| {
                    (0..m)
                        .map(|j| Point3::new(0.1 * j as f64, 0.0, 0.0))
                        .collect()
                })
                .collect(),
        }
    }

    #[test]
    fn times_are_rescaled_to_unit_interval() {
        let t = normalised_times(&[5.0, 6.0, 7.0, 9.0]);
        assert_eq!(t, vec![0.0, 0.25, 0.5, 1.0]);
    }

    #[test]
    fn single_demo_is_a_warning_not_an_error() {
        let rec = Recordings {
            demos: vec![demo(1, 10, 3)],
            n_markers: 3,
        };
        let w = check_recordings(&rec, 4).unwrap();
        assert_eq!(w, vec![LearnWarning::SingleDemonstration]);
        assert!(w[0].to_string().contains("single demonstration"));
    }

    #[test]
    fn markers_numbered_from_the_tip_are_a_warning() {
        // base still, tip swinging
        let mut d = demo(1, 10, 4);
        for (k, m) in d.markers.iter_mut().enumerate() {
            m[3].y = 0.05 * (k as f64).sin();
        }
        let rec = Recordings {
            demos: vec![d.clone(), Demo { id: 2, ..d.clone() }],
            n_markers: 4,
        };
        assert_eq!(check_recordings(&rec, 4).unwrap(), vec![]);
        let mut flipped = rec.clone();
        for d in &mut flipped.demos {
            d.markers.iter_mut().for_each(|m| m.reverse());
        }
        let w = check_recordings(&flipped, 4).unwrap();
        assert!(
            matches!(
                w.as_slice(),
                [LearnWarning::BaseMovesMoreThanTip { tip_marker: 3, .. }]
            ),
            "{w:?}"
        );
        assert!(w[0].to_string().contains("numbered from the tip"));
    }

    #[test]
    fn bad_recordings_are_errors_naming_the_demo() {
        let mut d = demo(7, 10, 3);
        d.markers[3].pop();
        let rec = Recordings {
            demos: vec![demo(1, 10, 3), d],
            n_markers: 3,
        };
        let e = check_recordings(&rec, 4).unwrap_err().to_string();
        assert!(e.contains("demo 7") && e.contains("sample 3"), "{e}");

        let rec = Recordings {
            demos: vec![demo(1, 3, 3)],
            n_markers: 3,
        };
        assert!(
            check_recordings(&rec, 4)
                .unwrap_err()
                .to_string()
                .contains("samples")
        );

        let mut d = demo(2, 10, 3);
        d.times[4] = d.times[3];
        let rec = Recordings {
            demos: vec![d],
            n_markers: 3,
        };
        assert!(
            check_recordings(&rec, 4)
                .unwrap_err()
                .to_string()
                .contains("increase")
        );

        let rec = Recordings {
            demos: vec![],
            n_markers: 3,
        };
        assert!(check_recordings(&rec, 4).is_err());
    }

    #[test]
    fn interpolation_hits_samples_and_midpoints() {
        let t = vec![0.0, 0.5, 1.0];
        let m = vec![
            vec![Point3::new(0.0, 0.0, 0.0)],
            vec![Point3::new(1.0, 0.0, 0.0)],
            vec![Point3::new(1.0, 2.0, 0.0)],
        ];
        assert_eq!(markers_at(&t, &m, 0.5)[0], Point3::new(1.0, 0.0, 0.0));
        assert_eq!(markers_at(&t, &m, 0.75)[0], Point3::new(1.0, 1.0, 0.0));
        assert_eq!(markers_at(&t, &m, 0.0)[0], Point3::new(0.0, 0.0, 0.0));
        assert_eq!(markers_at(&t, &m, 1.0)[0], Point3::new(1.0, 2.0, 0.0));
    }
}
