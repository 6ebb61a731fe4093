//! Recorded demonstrations and the quantities estimated from all of them:
//! the arm's rest length and its base frame.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::euler::minimal_rotation_from_x;
use crate::{KinematicsError, MarkerCurve};

/// One demonstration: samples sorted by time, each with all markers.
#[derive(Clone, Debug, PartialEq)]
pub struct Demo {
    /// The demo's id (the `demo` column).
    pub id: i64,
    /// Sample times in seconds, increasing.
    pub times: Vec<f64>,
    /// `[sample][marker]` positions, marker 0 at the base.
    pub markers: Vec<Vec<Point3<f64>>>,
}

/// All demonstrations, as read from DEMOS.csv.
#[derive(Clone, Debug, PartialEq)]
pub struct Recordings {
    /// The demonstrations, in increasing id.
    pub demos: Vec<Demo>,
    /// Markers per sample (the same in every sample).
    pub n_markers: usize,
}

impl Recordings {
    /// Total number of samples over all demos.
    pub fn n_samples(&self) -> usize {
        self.demos.iter().map(|d| d.markers.len()).sum()
    }

    /// Every sample as `(demo id, sample index, markers)`.
    pub fn samples(&self) -> impl Iterator<Item = (i64, usize, &[Point3<f64>])> {
        self.demos.iter().flat_map(|d| {
            d.markers
                .iter()
                .enumerate()
                .map(move |(i, m)| (d.id, i, m.as_slice()))
        })
    }

    /// Fits the marker curve of every sample (errors name the demo and sample).
    fn curves(&self) -> Result<Vec<MarkerCurve>, KinematicsError> {
        let mut out = Vec::with_capacity(self.n_samples());
        for (demo, sample, m) in self.samples() {
            if m.len() != self.n_markers {
                return Err(KinematicsError::MarkerCount {
                    demo,
                    sample,
                    found: m.len(),
                    expected: self.n_markers,
                });
            }
            let c = MarkerCurve::fit(m).map_err(|e| KinematicsError::InSample {
                demo,
                sample,
                source: Box::new(e),
            })?;
            out.push(c);
        }
        if out.is_empty() {
            return Err(KinematicsError::NoSamples);
        }
        Ok(out)
    }
}

/// The median of the values (mean of the two middle ones for an even count).
/// `None` for an empty slice.
pub fn median(values: &[f64]) -> Option<f64> {
    let mut v = values.to_vec();
    let n = v.len();
    if n == 0 {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// The rest length L0: the median, over every sample of every demo, of the
/// arc length of the spline through that sample's markers
/// ([`MarkerCurve::length`]).
///
/// The median is robust to the stretching and shortening under the hands
/// (1-2 % on the sample recordings) and to a few bad samples; it is the
/// length the arm has most of the time, not the unloaded length, which no
/// recording shows. Errors: no sample, a sample whose markers fail
/// [`crate::check_markers`].
pub fn estimate_rest_length(rec: &Recordings) -> Result<f64, KinematicsError> {
    let lengths: Vec<f64> = rec.curves()?.iter().map(MarkerCurve::length).collect();
    median(&lengths).ok_or(KinematicsError::NoSamples)
}

/// The base frame: origin at the mean position of marker 0 over all samples,
/// x axis along the mean unit tangent of the sample splines at marker 0, and
/// y, z axes turned from the world's by the rotation of least angle that
/// maps the world x axis onto it (so a base pointing along +x gives the
/// identity rotation).
///
/// This assumes a clamped base (marker 0 and the base direction fixed);
/// for a moving base it gives the average. Errors: no sample, bad markers,
/// start tangents that cancel out.
pub fn estimate_base(rec: &Recordings) -> Result<Isometry3<f64>, KinematicsError> {
    let curves = rec.curves()?;
    let n = curves.len() as f64;
    let origin = rec
        .samples()
        .filter_map(|(_, _, m)| m.first())
        .fold(Vector3::zeros(), |acc, p: &Point3<f64>| acc + p.coords)
        / n;
    let dir: Vector3<f64> = curves
        .iter()
        .fold(Vector3::zeros(), |acc, c| acc + c.start_tangent())
        / n;
    let norm = dir.norm();
    if norm.is_nan() || norm <= 1e-6 {
        return Err(KinematicsError::DegenerateBase);
    }
    let rot = minimal_rotation_from_x(&(dir / norm));
    Ok(Isometry3::from_parts(
        Translation3::from(origin),
        UnitQuaternion::from_rotation_matrix(&rot),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn straight(len: f64, dir: Vector3<f64>, m: usize) -> Vec<Point3<f64>> {
        (0..m)
            .map(|i| Point3::from(dir * (len * i as f64 / (m - 1) as f64)))
            .collect()
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&[]), None);
    }

    #[test]
    fn rest_length_and_base_of_straight_recordings() {
        let dir = Vector3::new(0.0, 1.0, 1.0).normalize();
        let lens = [0.39, 0.40, 0.41, 0.40, 0.42];
        let rec = Recordings {
            demos: vec![Demo {
                id: 1,
                times: (0..5).map(|i| i as f64).collect(),
                markers: lens.iter().map(|&l| straight(l, dir, 5)).collect(),
            }],
            n_markers: 5,
        };
        assert_relative_eq!(estimate_rest_length(&rec).unwrap(), 0.40, epsilon = 1e-12);
        let base = estimate_base(&rec).unwrap();
        assert_relative_eq!(base.rotation * Vector3::x(), dir, epsilon = 1e-12);
        assert_relative_eq!(base.translation.vector, Vector3::zeros(), epsilon = 1e-15);
    }

    #[test]
    fn base_along_x_is_the_identity() {
        let rec = Recordings {
            demos: vec![Demo {
                id: 3,
                times: vec![0.0, 1.0],
                markers: vec![straight(0.4, Vector3::x(), 4); 2],
            }],
            n_markers: 4,
        };
        let base = estimate_base(&rec).unwrap();
        assert_relative_eq!(base.rotation.angle(), 0.0, epsilon = 1e-12);
    }

    #[test]
    fn empty_or_inconsistent_recordings_are_errors() {
        let empty = Recordings {
            demos: vec![],
            n_markers: 3,
        };
        assert_eq!(
            estimate_rest_length(&empty),
            Err(KinematicsError::NoSamples)
        );
        let bad = Recordings {
            demos: vec![Demo {
                id: 2,
                times: vec![0.0],
                markers: vec![straight(0.4, Vector3::x(), 4)],
            }],
            n_markers: 5,
        };
        assert!(matches!(
            estimate_base(&bad),
            Err(KinematicsError::MarkerCount { demo: 2, .. })
        ));
    }
}
