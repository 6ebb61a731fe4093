//! Recorded demonstrations and the quantities estimated from all of them:
//! the arm's rest length and its base frame.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::euler::minimal_rotation_from_x;
use rayon::prelude::*;

use crate::{Chain, JointExtractor, KinematicsError, MarkerCurve, SampleJoints, check_markers};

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

    /// Errors unless there is a sample and every sample has `n_markers` markers.
    fn check_counts(&self) -> Result<(), KinematicsError> {
        if self.n_samples() == 0 {
            return Err(KinematicsError::NoSamples);
        }
        for (demo, sample, m) in self.samples() {
            if m.len() != self.n_markers {
                return Err(KinematicsError::MarkerCount {
                    demo,
                    sample,
                    found: m.len(),
                    expected: self.n_markers,
                });
            }
        }
        Ok(())
    }

    /// Mean position of marker 0 over all samples: the base origin.
    pub fn mean_base_position(&self) -> Result<Point3<f64>, KinematicsError> {
        self.check_counts()?;
        let sum = self
            .samples()
            .filter_map(|(_, _, m)| m.first())
            .fold(Vector3::zeros(), |acc, p| acc + p.coords);
        Ok(Point3::from(sum / self.n_samples() as f64))
    }

    /// The curve of every sample through `origin` and markers 1.. M-1
    /// ([`base_curve`]), fitted in parallel on rayon's global pool, in the
    /// order of [`Recordings::samples`]. Errors name the demo and sample.
    pub fn base_curves(&self, origin: &Point3<f64>) -> Result<Vec<MarkerCurve>, KinematicsError> {
        self.check_counts()?;
        let samples: Vec<_> = self.samples().collect();
        samples
            .par_iter()
            .map_init(Vec::new, |scratch, &(demo, sample, m)| {
                base_curve(origin, None, false, m, scratch).map_err(|e| KinematicsError::InSample {
                    demo,
                    sample,
                    source: Box::new(e),
                })
            })
            .collect()
    }
}

/// The curve of one sample with marker 0 replaced by the base `origin`
/// (marker 0 of a clamped arm is the base, seen through noise): checks the
/// recorded markers ([`check_markers`]), then fits [`MarkerCurve`] through
/// `origin, markers[1], ..., markers[M-1]` with the end conditions of
/// [`MarkerCurve::fit_with`] (`None, false`: not-a-knot at both ends).
/// `scratch` holds the points.
pub fn base_curve(
    origin: &Point3<f64>,
    start_tangent: Option<&Vector3<f64>>,
    natural_end: bool,
    markers: &[Point3<f64>],
    scratch: &mut Vec<Point3<f64>>,
) -> Result<MarkerCurve, KinematicsError> {
    check_markers(markers)?;
    scratch.clear();
    scratch.push(*origin);
    scratch.extend_from_slice(markers.get(1..).unwrap_or_default());
    MarkerCurve::fit_with(scratch, start_tangent, natural_end)
}

/// The median of the values (mean of the two middle ones for an even count).
/// `None` for an empty slice.
pub(crate) fn median(values: &[f64]) -> Option<f64> {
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
/// arc length of the sample's curve ([`base_curve`] from the mean base
/// position, the curve joint extraction uses).
///
/// The median is robust to the stretching and shortening under the hands
/// (1-2 % on the sample recordings) and to a few bad samples; it is the
/// length the arm has most of the time, not the unloaded length, which no
/// recording shows. Errors: no sample, a sample whose markers fail
/// [`crate::check_markers`].
pub fn estimate_rest_length(rec: &Recordings) -> Result<f64, KinematicsError> {
    Ok(estimate_base_and_rest_length(rec)?.1)
}

/// The base frame, wholly from the recordings (docs/continuum-kinematics.md,
/// "Base frame"):
///
/// * origin: the mean position of marker 0 over all samples;
/// * x axis: the mean unit start tangent of the samples' curves
///   ([`base_curve`] from that origin), the arm's direction;
/// * y axis (the roll): the principal direction of the markers' motion
///   across the arm: markers 1.. M-1, each taken relative to its own mean
///   position over all samples, projected on the plane normal to x; y is the
///   eigenvector of the largest eigenvalue of their scatter matrix;
/// * sign of y: towards the side where the markers sit on average (the
///   mean over all samples and markers 1.. of the position relative to the
///   origin, projected on y, is positive); when that mean is zero to 1e-9
///   of the mean marker distance, the side of the positive third moment of
///   the motion along y; z = x cross y.
///
/// Every step commutes with a rigid motion of the recordings, so the frame
/// moves with them and the joint variables in it do not change (to
/// rounding). Recordings without any motion across the arm (scatter zero
/// to 1e-20 of the squared marker distances) take the roll from the mean
/// offset of the markers, and a straight arm that never moves sideways
/// the roll of least rotation from the lab x axis (a plane of motion does
/// not exist then).
///
/// This assumes a clamped base (marker 0 and the base direction fixed);
/// for a moving base it gives the average. Errors: no sample, bad markers,
/// start tangents that cancel out.
pub fn estimate_base(rec: &Recordings) -> Result<Isometry3<f64>, KinematicsError> {
    Ok(estimate_base_and_rest_length(rec)?.0)
}

/// [`estimate_base`] and [`estimate_rest_length`] in one pass over the samples.
pub fn estimate_base_and_rest_length(
    rec: &Recordings,
) -> Result<(Isometry3<f64>, f64), KinematicsError> {
    let origin = rec.mean_base_position()?;
    let curves = rec.base_curves(&origin)?;
    Ok((base_of(rec, &origin, &curves)?, rest_length_of(&curves)?))
}

fn rest_length_of(curves: &[MarkerCurve]) -> Result<f64, KinematicsError> {
    let lengths: Vec<f64> = curves.iter().map(MarkerCurve::length).collect();
    median(&lengths).ok_or(KinematicsError::NoSamples)
}

fn base_of(
    rec: &Recordings,
    origin: &Point3<f64>,
    curves: &[MarkerCurve],
) -> Result<Isometry3<f64>, KinematicsError> {
    if curves.is_empty() {
        return Err(KinematicsError::NoSamples);
    }
    let dir = curves
        .iter()
        .fold(Vector3::zeros(), |acc, c| acc + c.start_tangent())
        / curves.len() as f64;
    let norm = dir.norm();
    if norm.is_nan() || norm <= 1e-6 {
        return Err(KinematicsError::DegenerateBase);
    }
    let x = dir / norm;
    let rot = match roll_axis(rec, origin, &x) {
        Some(y) => Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, x.cross(&y)])),
        None => minimal_rotation_from_x(&x),
    };
    Ok(Isometry3::from_parts(
        Translation3::from(origin.coords),
        UnitQuaternion::from_rotation_matrix(&rot),
    ))
}

/// The y axis of the base frame ([`estimate_base`]): a unit vector normal to
/// `x`, or `None` when the recordings show no offset at all across `x`.
fn roll_axis(rec: &Recordings, origin: &Point3<f64>, x: &Vector3<f64>) -> Option<Vector3<f64>> {
    let m = rec.n_markers;
    let n = rec.n_samples();
    if m < 2 || n == 0 {
        return None;
    }
    let across = |p: &Point3<f64>| {
        let v = p - origin;
        v - x * x.dot(&v)
    };
    // Each marker's mean offset across the arm, over all samples.
    let mut means = vec![Vector3::zeros(); m];
    let mut dist2 = 0.0;
    for (_, _, ms) in rec.samples() {
        for (mean, p) in means.iter_mut().zip(ms).skip(1) {
            *mean += across(p);
            dist2 += (p - origin).norm_squared();
        }
    }
    means.iter_mut().for_each(|v| *v /= n as f64);
    let mut scatter = Matrix3::zeros();
    for (_, _, ms) in rec.samples() {
        for (mean, p) in means.iter().zip(ms).skip(1) {
            let d = across(p) - mean;
            scatter += d * d.transpose();
        }
    }
    let count = (n * (m - 1)) as f64;
    let mean_offset = means.iter().skip(1).sum::<Vector3<f64>>() / (m - 1) as f64;
    let scale = (dist2 / count).sqrt();
    let unit_across = |v: Vector3<f64>| {
        let w = v - x * x.dot(&v);
        let norm = w.norm();
        (norm.is_finite() && norm > 0.0).then(|| w / norm)
    };
    let eig = nalgebra::SymmetricEigen::new(scatter);
    let top = eig.eigenvalues.imax();
    let y = if eig.eigenvalues[top] > 1e-20 * dist2 {
        unit_across(eig.eigenvectors.column(top).into_owned())?
    } else {
        return unit_across(mean_offset).filter(|_| mean_offset.norm() > 1e-9 * scale);
    };
    let side = mean_offset.dot(&y);
    let sign = if side.abs() > 1e-9 * scale {
        side
    } else {
        let mut third = 0.0;
        for (_, _, ms) in rec.samples() {
            for (mean, p) in means.iter().zip(ms).skip(1) {
                third += (across(p) - mean).dot(&y).powi(3);
            }
        }
        third
    };
    Some(if sign < 0.0 { -y } else { y })
}

/// A base frame given by the user: origin `origin`, x axis along `x_dir`
/// (the arm's direction at the base), y axis along the part of `y_dir`
/// normal to it (Gram-Schmidt), z = x cross y.
///
/// Errors: [`KinematicsError::BadBaseAxes`] for a non-finite entry, a zero
/// `x_dir`, or a `y_dir` parallel to it (within 1e-6 rad).
pub fn base_from_axes(
    origin: &Point3<f64>,
    x_dir: &Vector3<f64>,
    y_dir: &Vector3<f64>,
) -> Result<Isometry3<f64>, KinematicsError> {
    let bad = |reason: &str| Err(KinematicsError::BadBaseAxes(reason.to_string()));
    let finite = |v: &[f64]| v.iter().all(|c| c.is_finite());
    if !(finite(origin.coords.as_slice()) && finite(x_dir.as_slice()) && finite(y_dir.as_slice())) {
        return bad("an entry is not finite");
    }
    let xn = x_dir.norm();
    if !(xn > 0.0 && xn.is_finite()) {
        return bad("the x axis is zero");
    }
    let x = x_dir / xn;
    let yn = y_dir.norm();
    let w = y_dir - x * x.dot(y_dir);
    if !(yn > 0.0 && yn.is_finite()) || w.norm() <= 1e-6 * yn {
        return bad("the y direction is zero or parallel to the x axis");
    }
    let y = w.normalize();
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, x.cross(&y)]));
    Ok(Isometry3::from_parts(
        Translation3::from(origin.coords),
        UnitQuaternion::from_rotation_matrix(&rot),
    ))
}

/// The joint variables of all recordings ([`extract_recordings`]).
#[derive(Clone, Debug, PartialEq)]
pub struct RecordingJoints {
    /// The chain: links, rest length (given or estimated), estimated base.
    pub chain: Chain,
    /// `[demo][sample]`, in the order of [`Recordings::demos`].
    pub samples: Vec<Vec<SampleJoints>>,
}

/// Everything `stiffness joints` computes, in one parallel pass: the base
/// ([`estimate_base`]), the rest length (`rest_length`, or
/// [`estimate_rest_length`] when `None`), and the joint variables of every
/// sample ([`JointExtractor`] with its default end conditions). The free curves of
/// the estimators are fitted once in parallel, then each sample's clamped
/// curve for the extraction.
///
/// Errors: `n_links == 0`, a bad given rest length, and those of the estimators.
pub fn extract_recordings(
    rec: &Recordings,
    n_links: usize,
    rest_length: Option<f64>,
) -> Result<RecordingJoints, KinematicsError> {
    extract_recordings_in(rec, n_links, rest_length, None)
}

/// [`extract_recordings`] in a given base frame (`Some`, e.g. from
/// [`base_from_axes`]; its origin replaces marker 0) or the estimated one
/// (`None`).
///
/// Errors: as [`extract_recordings`].
pub fn extract_recordings_in(
    rec: &Recordings,
    n_links: usize,
    rest_length: Option<f64>,
    base: Option<Isometry3<f64>>,
) -> Result<RecordingJoints, KinematicsError> {
    if n_links == 0 {
        return Err(KinematicsError::NoLinks);
    }
    if let Some(l) = rest_length {
        Chain::new(n_links, l, Isometry3::identity())?;
    }
    let origin = match &base {
        Some(b) => Point3::from(b.translation.vector),
        None => rec.mean_base_position()?,
    };
    let curves = rec.base_curves(&origin)?;
    let base = match base {
        Some(b) => b,
        None => base_of(rec, &origin, &curves)?,
    };
    let l0 = match rest_length {
        Some(l) => l,
        None => rest_length_of(&curves)?,
    };
    let extractor = JointExtractor::new(n_links, l0, base)?;
    let samples: Vec<_> = rec.samples().collect();
    let flat: Vec<SampleJoints> = samples
        .par_iter()
        .zip(&curves)
        .map_init(Vec::new, |scratch, (&(demo, sample, m), free)| {
            if extractor.clamps_base_tangent() || extractor.natural_tip() {
                extractor
                    .extract_with(m, scratch)
                    .map_err(|e| KinematicsError::InSample {
                        demo,
                        sample,
                        source: Box::new(e),
                    })
            } else {
                Ok(extractor.extract_from_curve(free, scratch))
            }
        })
        .collect::<Result<_, _>>()?;
    let mut it = flat.into_iter();
    let samples = rec
        .demos
        .iter()
        .map(|d| it.by_ref().take(d.markers.len()).collect())
        .collect();
    Ok(RecordingJoints {
        chain: extractor.chain().clone(),
        samples,
    })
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
        assert_eq!(
            estimate_base_and_rest_length(&rec).unwrap(),
            (base, estimate_rest_length(&rec).unwrap())
        );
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
