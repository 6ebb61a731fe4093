//! Landmarks of a series that ends by settling on a final value: when it
//! settles, and when its final approach starts.

use crate::{AlignError, Series};

fn positive(name: &'static str, v: f64) -> Result<(), AlignError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(AlignError::InvalidParameter {
            name,
            value: v,
            expected: "finite and > 0",
        })
    }
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Euclidean distance of every sample to the last one: a 1-D series that
/// falls to 0 when the series settles. Errors only if a distance overflows.
pub fn distance_to_final(series: &Series) -> Result<Series, AlignError> {
    let last = series.last();
    let d: Vec<f64> = (0..series.len())
        .map(|i| distance(series.row(i), last))
        .collect();
    Series::new(d, 1)
}

/// Settle profile e(t) = max over τ >= t of |x(τ) - x(1)|: the largest
/// distance to the final sample from t on, a non-increasing 1-D series.
/// [`settle_time`]`(series, tol)` is the first t with e(t) <= tol, so
/// aligning settle profiles aligns every settle tolerance at once.
pub fn settle_profile(series: &Series) -> Result<Series, AlignError> {
    let d = distance_to_final(series)?;
    let mut v = d.as_slice().to_vec();
    for i in (0..v.len().saturating_sub(1)).rev() {
        v[i] = v[i].max(v[i + 1]);
    }
    Series::new(v, 1)
}

/// Settle time: the first normalised time after which the series stays
/// within `tol` (Euclidean, > 0) of its final sample. Always defined (the
/// last sample is within `tol` of itself): 1 means it never settles earlier.
pub fn settle_time(series: &Series, tol: f64) -> Result<f64, AlignError> {
    positive("tol", tol)?;
    let last = series.last();
    let first_settled = (0..series.len())
        .rev()
        .find(|&i| distance(series.row(i), last) > tol)
        .map_or(0, |i| i + 1);
    Ok(series.time(first_settled))
}

/// How [`approach_start`] finds the start of the final approach.
#[derive(Debug, Clone, PartialEq)]
pub struct ApproachSettings {
    /// The search starts at the last sample farther than this (Euclidean,
    /// > 0) from the final sample, and runs back in time.
    pub near: f64,
    /// Least cosine between the motion over `lag` and the direction to the
    /// final sample while the series heads for it (in (-1, 1]).
    pub cos_min: f64,
    /// Time over which the motion is measured, in normalised time (> 0; at
    /// least one sample).
    pub lag: f64,
}

impl Default for ApproachSettings {
    /// near 0.05, cos_min 0.8 (within about 37 degrees), lag 0.02.
    fn default() -> Self {
        Self {
            near: 0.05,
            cos_min: 0.8,
            lag: 0.02,
        }
    }
}

/// Start of the final approach: the earliest normalised time from which the
/// series heads for its final sample without turning away, up to the last
/// time it is farther than `near` from it. "Heads for" means that the
/// displacement over the next `lag` makes an angle with the direction to
/// the final sample whose cosine is at least `cos_min`.
///
/// Errors ([`AlignError::NoLandmark`]) when the series never is farther
/// than `near` from its final sample, and on out-of-range settings.
pub fn approach_start(series: &Series, settings: &ApproachSettings) -> Result<f64, AlignError> {
    positive("near", settings.near)?;
    positive("lag", settings.lag)?;
    if !(settings.cos_min.is_finite() && settings.cos_min > -1.0 && settings.cos_min <= 1.0) {
        return Err(AlignError::InvalidParameter {
            name: "cos_min",
            value: settings.cos_min,
            expected: "in (-1, 1]",
        });
    }
    let n = series.len();
    let last = series.last();
    let Some(far) = (0..n)
        .rev()
        .find(|&i| distance(series.row(i), last) > settings.near)
    else {
        return Err(AlignError::NoLandmark {
            what: "final approach",
            series: "the series".into(),
            why: format!(
                "it never is farther than {} from its final value",
                settings.near
            ),
        });
    };
    let lag = ((settings.lag * (n.max(2) - 1) as f64).round() as usize).max(1);
    let heading = |i: usize| -> bool {
        let (a, b) = (series.row(i), series.row((i + lag).min(n - 1)));
        let (mut dot, mut nm, mut nt) = (0.0, 0.0, 0.0);
        for ((&x, &y), &z) in a.iter().zip(b).zip(last) {
            let (mv, to) = (y - x, z - x);
            dot += mv * to;
            nm += mv * mv;
            nt += to * to;
        }
        nm > 0.0 && nt > 0.0 && dot >= settings.cos_min * (nm * nt).sqrt()
    };
    let mut start = far;
    while start > 0 && heading(start - 1) {
        start -= 1;
    }
    Ok(series.time(start))
}

/// The two landmarks of a reach ([`approach_start`] and arrival): the start
/// of the final approach and the [`settle_time`] at tolerance
/// `settings.near`, strictly increasing inside (0, 1), ready for
/// [`crate::landmark_timeline`]. The arrival is taken at `near` (a few
/// centimetres for an arm), where the series still moves fast, so its time
/// is well defined; a tolerance near the noise would catch the last wobble.
///
/// Errors ([`AlignError::NoLandmark`]) when the series never leaves `near`
/// of its final value, when the approach starts at the first sample, or
/// when it arrives only at the last sample.
pub fn reach_landmarks(
    series: &Series,
    settings: &ApproachSettings,
) -> Result<[f64; 2], AlignError> {
    let start = approach_start(series, settings)?;
    let arrival = settle_time(series, settings.near)?;
    let none = |why: String| AlignError::NoLandmark {
        what: "reach",
        series: "the series".into(),
        why,
    };
    if start <= 0.0 {
        return Err(none("the final approach starts at the first sample".into()));
    }
    if arrival >= 1.0 {
        return Err(none(format!(
            "it comes within {} of its final value only at the last sample",
            settings.near
        )));
    }
    if start >= arrival {
        return Err(none(format!(
            "approach start {start} is not before arrival {arrival}"
        )));
    }
    Ok([start, arrival])
}

/// Settings of [`reach_feature`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReachFeature {
    /// Scale c of the squashing e / (e + c) of the settle profile (same unit
    /// as the series, > 0): distances well above c all look alike, so the
    /// wandering before the approach carries little weight.
    pub squash: f64,
    /// Weight of normalised time appended as a second column (>= 0): keeps
    /// the DTW path near the diagonal where the profile is flat.
    pub time_weight: f64,
    /// Number of evenly spaced samples of the feature (>= 2), so series of
    /// different lengths get a symmetric band.
    pub samples: usize,
}

impl Default for ReachFeature {
    /// squash 0.02, time weight 0.3, 200 samples.
    fn default() -> Self {
        Self {
            squash: 0.02,
            time_weight: 0.3,
            samples: 200,
        }
    }
}

/// A DTW feature for series that end by settling: the squashed settle
/// profile e / (e + c) ([`settle_profile`]) and `time_weight` * t, resampled
/// at `samples` evenly spaced times. Its DTW matches the approach and arrival
/// of different series, not their wandering before.
pub fn reach_feature(series: &Series, settings: &ReachFeature) -> Result<Series, AlignError> {
    positive("squash", settings.squash)?;
    if !(settings.time_weight.is_finite() && settings.time_weight >= 0.0) {
        return Err(AlignError::InvalidParameter {
            name: "time_weight",
            value: settings.time_weight,
            expected: "finite and >= 0",
        });
    }
    if settings.samples < 2 {
        return Err(AlignError::InvalidParameter {
            name: "samples",
            value: settings.samples as f64,
            expected: "at least 2",
        });
    }
    let e = settle_profile(series)?.resample(&crate::Warp::identity(), settings.samples)?;
    let n = settings.samples;
    let mut v = Vec::with_capacity(2 * n);
    for i in 0..n {
        let x = e.row(i)[0];
        v.push(x / (x + settings.squash));
        v.push(settings.time_weight * e.time(i));
    }
    Series::new(v, 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wanders on a circle until 0.4, goes straight to (1, 0) until 0.6,
    /// stays there.
    fn reach() -> Series {
        let n = 101;
        let mut rows = Vec::new();
        let p0 = [-(0.4f64 * 12.0).cos(), (0.4f64 * 12.0).sin()];
        for i in 0..n {
            let t = i as f64 / 100.0;
            rows.push(if t <= 0.4 {
                [-(t * 12.0).cos(), (t * 12.0).sin()]
            } else if t <= 0.6 {
                let f = (t - 0.4) / 0.2;
                [p0[0] + f * (1.0 - p0[0]), p0[1] * (1.0 - f)]
            } else {
                [1.0, 0.0]
            });
        }
        Series::from_rows(&rows).unwrap()
    }

    #[test]
    fn settle_time_of_a_reach() {
        let s = reach();
        assert!((settle_time(&s, 1e-9).unwrap() - 0.6).abs() < 0.011);
        assert!(settle_time(&s, 0.1).unwrap() < 0.6);
        assert!(settle_time(&s, 0.0).is_err());
        let flat = Series::new(vec![1.0; 5], 1).unwrap();
        assert_eq!(settle_time(&flat, 0.1).unwrap(), 0.0);
        assert_eq!(distance_to_final(&s).unwrap().row(100), &[0.0]);
    }

    #[test]
    fn approach_start_of_a_reach() {
        let s = reach();
        let t = approach_start(&s, &ApproachSettings::default()).unwrap();
        assert!((t - 0.4).abs() <= 0.03, "{t}");
        let flat = Series::new(vec![1.0; 5], 1).unwrap();
        assert!(matches!(
            approach_start(&flat, &ApproachSettings::default()),
            Err(AlignError::NoLandmark { .. })
        ));
        let bad = ApproachSettings {
            cos_min: 2.0,
            ..ApproachSettings::default()
        };
        assert!(approach_start(&s, &bad).is_err());
        let [a, b] = reach_landmarks(&s, &ApproachSettings::default()).unwrap();
        assert!(a < b && (b - 0.6).abs() < 0.02, "{a} {b}");
    }

    #[test]
    fn settle_profile_is_non_increasing_and_matches_settle_time() {
        let s = reach();
        let e = settle_profile(&s).unwrap();
        assert!(e.as_slice().windows(2).all(|p| p[1] <= p[0]));
        for tol in [0.05, 0.3, 1.0] {
            let first = (0..e.len()).find(|&i| e.row(i)[0] <= tol).unwrap();
            assert_eq!(settle_time(&s, tol).unwrap(), e.time(first));
        }
        let f = reach_feature(&s, &ReachFeature::default()).unwrap();
        assert_eq!((f.len(), f.dim()), (200, 2));
        assert!(f.as_slice().iter().all(|v| (0.0..=1.0).contains(v)));
        assert!(
            reach_feature(
                &s,
                &ReachFeature {
                    squash: 0.0,
                    ..ReachFeature::default()
                }
            )
            .is_err()
        );
    }
}
