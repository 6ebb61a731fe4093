//! Stage 0: temporal alignment of the demonstrations ([`AlignSettings`]),
//! before the joint variables.
//!
//! Every demo gets a smooth, strictly increasing warp w of [0, 1] onto itself
//! (time-align's PCHIP [`Warp`]) from its own normalised time onto a common
//! timeline, found on the tip marker (the last one, metres). The demo is then
//! *retimed*: sample k keeps its markers and moves from time
//! `first + duration * t_k` to `first + duration * w(t_k)`, so both ends and
//! the duration stay, no marker is interpolated, and the grid that follows is
//! the common timeline.
//!
//! * [`AlignMethod::Landmarks`]: per demo the start of the final approach and
//!   the arrival within `near` of the tip's final position
//!   (time-align's `reach_landmarks`, `near` = rest length / 8, i.e. 5 cm on
//!   the 0.4 m arm; heading cosine 0.8 over 2 % of the task); each landmark
//!   moves to its mean time over the demos (`landmark_timeline`). A demo
//!   without these landmarks keeps the identity, with a warning.
//! * [`AlignMethod::Dtw`]: DTW with a Sakoe-Chiba band ([`AlignSettings::band`])
//!   on the tip's `reach_feature` (its settle profile squashed by 2 cm plus
//!   0.3 t, 200 samples), every demo onto the DTW medoid, the paths smoothed
//!   into warps (sigma 0.08, 11 knots) and recentred on the average clock
//!   (`dtw_timeline`).
//!
//! docs/time-align.md explains the choices and has the numbers.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use time_align::{
    AlignError, ApproachSettings, DtwTimeline, ReachFeature, Series, Warp, landmark_timeline,
    reach_feature, reach_landmarks,
};

use crate::error::Stage;
use crate::prepare::normalised_times;
use crate::{Demo, LearnError, Recordings};

/// Landmark distance `near` as a fraction of the rest length (5 cm on the
/// 0.4 m arm the recipe was tuned on).
pub const NEAR_FRACTION: f64 = 0.125;

/// How the demonstrations are put on a common timeline.
///
/// Names (for [`FromStr`] and [`Display`](fmt::Display)): `none`, `dtw`,
/// `landmarks`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AlignMethod {
    /// Equal normalised time is the same moment of the task (the paper's
    /// assumption; the default, docs/results.md "Timing").
    #[default]
    None,
    /// DTW of the tip's reach feature onto the medoid demo, recentred.
    Dtw,
    /// Warps through the approach start and the arrival of the tip.
    Landmarks,
}

impl AlignMethod {
    /// Every method, in the order of the names.
    pub const ALL: [AlignMethod; 3] = [AlignMethod::None, AlignMethod::Dtw, AlignMethod::Landmarks];

    /// Name used in files and on the command line.
    pub const fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Dtw => "dtw",
            Self::Landmarks => "landmarks",
        }
    }
}

impl fmt::Display for AlignMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for AlignMethod {
    type Err = LearnError;

    fn from_str(text: &str) -> Result<Self, LearnError> {
        AlignMethod::ALL
            .into_iter()
            .find(|m| m.name() == text)
            .ok_or_else(|| LearnError::InvalidSetting {
                setting: "align",
                reason: format!("unknown alignment '{text}' (expected none, dtw or landmarks)"),
            })
    }
}

/// Stage 0: the alignment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AlignSettings {
    /// Which alignment (default [`AlignMethod::None`]).
    pub method: AlignMethod,
    /// Sakoe-Chiba band of [`AlignMethod::Dtw`], a fraction of the length in
    /// (0, 1] (default 0.2, time-align's `DEFAULT_BAND`); ignored otherwise.
    pub band: f64,
}

impl Default for AlignSettings {
    fn default() -> Self {
        Self {
            method: AlignMethod::None,
            band: time_align::DEFAULT_BAND,
        }
    }
}

impl AlignSettings {
    /// Checks the band (finite, in (0, 1]).
    pub(crate) fn check(&self) -> Result<(), LearnError> {
        if self.band.is_finite() && self.band > 0.0 && self.band <= 1.0 {
            Ok(())
        } else {
            Err(LearnError::InvalidSetting {
                setting: "align-band",
                reason: format!("must lie in (0, 1] (got {})", self.band),
            })
        }
    }
}

/// One demo's warp.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoWarp {
    /// The demo's id.
    pub demo: i64,
    /// Own normalised time -> common time.
    pub warp: Warp,
}

impl DemoWarp {
    /// Where the demo's own t = 0.25, 0.5, 0.75 land.
    pub fn quartiles(&self) -> [f64; 3] {
        self.warp.quartiles()
    }
}

/// What stage 0 did.
#[derive(Debug, Clone, PartialEq)]
pub struct Alignment {
    /// The method used.
    pub method: AlignMethod,
    /// One warp per demo, in the order of the recordings (identities for
    /// [`AlignMethod::None`]).
    pub demos: Vec<DemoWarp>,
}

/// Stage 0's result: the retimed recordings, the warps, the warnings.
pub(crate) struct Aligned {
    pub recordings: Recordings,
    pub alignment: Alignment,
    pub warnings: Vec<String>,
}

fn align_error(context: String) -> impl FnOnce(AlignError) -> LearnError {
    move |source| LearnError::Align {
        stage: Stage::Alignment,
        context,
        source,
    }
}

/// The tip marker's path at `n` evenly spaced normalised times (linear
/// interpolation between the recorded samples), so that the series' clock is
/// the demo's own normalised time even when it is not evenly sampled.
fn tip_series(d: &Demo) -> Result<Series, LearnError> {
    let t = normalised_times(&d.times);
    let n = t.len();
    let tip = |k: usize| d.markers[k].last().map_or([0.0; 3], |p| [p.x, p.y, p.z]);
    let mut v = Vec::with_capacity(3 * n);
    let mut k = 0;
    for i in 0..n {
        let u = i as f64 / (n - 1) as f64;
        while k + 2 < n && t[k + 1] <= u {
            k += 1;
        }
        let (a, b) = (tip(k), tip(k + 1));
        let span = t[k + 1] - t[k];
        let f = if span > 0.0 {
            ((u - t[k]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        v.extend((0..3).map(|c| a[c] + (b[c] - a[c]) * f));
    }
    Series::new(v, 3).map_err(align_error(format!("demo {}: the tip path", d.id)))
}

/// Sample times of `d` moved by `w`: first + duration * w(t_k), ends kept.
fn retime(d: &Demo, w: &Warp) -> Result<Demo, LearnError> {
    let (t0, t1) = match (d.times.first(), d.times.last()) {
        (Some(&a), Some(&b)) => (a, b),
        _ => return Ok(d.clone()),
    };
    let n = d.times.len();
    let mut times = Vec::with_capacity(n);
    for (k, &t) in normalised_times(&d.times).iter().enumerate() {
        let u = match k {
            0 => 0.0,
            k if k + 1 == n => 1.0,
            _ => w
                .eval(t)
                .map_err(align_error(format!("demo {}, sample {k}", d.id)))?,
        };
        let time = if k + 1 == n { t1 } else { t0 + (t1 - t0) * u };
        if let Some(&prev) = times.last()
            && time <= prev
        {
            return Err(LearnError::InvalidDemos(format!(
                "alignment: demo {}: the warp moves samples {} and {k} to the same time \
                 ({time} s); learn it without alignment",
                d.id,
                k - 1
            )));
        }
        times.push(time);
    }
    Ok(Demo {
        id: d.id,
        times,
        markers: d.markers.clone(),
    })
}

fn landmark_warps(
    rec: &Recordings,
    near: f64,
    warnings: &mut Vec<String>,
) -> Result<Vec<Warp>, LearnError> {
    let settings = ApproachSettings {
        near,
        ..ApproachSettings::default()
    };
    let mut found: Vec<Option<Vec<f64>>> = Vec::with_capacity(rec.demos.len());
    for d in &rec.demos {
        match reach_landmarks(&tip_series(d)?, &settings) {
            Ok(l) => found.push(Some(l.to_vec())),
            Err(e @ AlignError::NoLandmark { .. }) => {
                warnings.push(format!(
                    "--align landmarks: demo {}: {e}; the demo keeps its own timing",
                    d.id
                ));
                found.push(None);
            }
            Err(e) => return Err(align_error(format!("demo {}: landmarks", d.id))(e)),
        }
    }
    let with: Vec<Vec<f64>> = found.iter().flatten().cloned().collect();
    if with.is_empty() {
        return Ok(vec![Warp::identity(); rec.demos.len()]);
    }
    let mut warps = landmark_timeline(&with)
        .map_err(align_error("the landmark timeline".into()))?
        .into_iter();
    Ok(found
        .iter()
        .map(|f| match f {
            Some(_) => warps.next().unwrap_or_else(Warp::identity),
            None => Warp::identity(),
        })
        .collect())
}

fn dtw_warps(rec: &Recordings, band: f64) -> Result<Vec<Warp>, LearnError> {
    let features = rec
        .demos
        .iter()
        .map(|d| {
            reach_feature(&tip_series(d)?, &ReachFeature::default())
                .map_err(align_error(format!("demo {}: the DTW feature", d.id)))
        })
        .collect::<Result<Vec<_>, LearnError>>()?;
    let settings = DtwTimeline {
        band,
        ..DtwTimeline::default()
    };
    Ok(time_align::dtw_timeline(&features, &settings)
        .map_err(align_error(format!("DTW timeline, band {band}")))?
        .warps)
}

/// Stage 0: the warps of `settings.method` and the recordings retimed on
/// them (the recordings unchanged for [`AlignMethod::None`]); `rest_length`
/// scales the landmark distance. One demonstration has nothing to align:
/// identity and a warning.
pub(crate) fn align(
    rec: &Recordings,
    settings: &AlignSettings,
    rest_length: f64,
) -> Result<Aligned, LearnError> {
    let mut warnings = Vec::new();
    let method = settings.method;
    let warps = match method {
        AlignMethod::None => None,
        _ if rec.demos.len() < 2 => {
            warnings.push(format!(
                "--align {method}: a single demonstration has nothing to align with; \
                 it keeps its own timing"
            ));
            None
        }
        AlignMethod::Landmarks => Some(landmark_warps(
            rec,
            NEAR_FRACTION * rest_length,
            &mut warnings,
        )?),
        AlignMethod::Dtw => Some(dtw_warps(rec, settings.band)?),
    };
    let (recordings, warps) = match warps {
        None => (rec.clone(), vec![Warp::identity(); rec.demos.len()]),
        Some(w) => {
            let demos = rec
                .demos
                .iter()
                .zip(&w)
                .map(|(d, w)| {
                    if *w == Warp::identity() {
                        Ok(d.clone())
                    } else {
                        retime(d, w)
                    }
                })
                .collect::<Result<Vec<_>, LearnError>>()?;
            let r = Recordings {
                demos,
                n_markers: rec.n_markers,
            };
            (r, w)
        }
    };
    let demos = rec
        .demos
        .iter()
        .zip(warps)
        .map(|(d, warp)| DemoWarp { demo: d.id, warp })
        .collect();
    Ok(Aligned {
        recordings,
        alignment: Alignment { method, demos },
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::{SyntheticConfig, generate};
    use nalgebra::Point3;

    fn settings(method: AlignMethod) -> AlignSettings {
        AlignSettings {
            method,
            ..AlignSettings::default()
        }
    }

    #[test]
    fn names_round_trip_and_band_is_checked() {
        for m in AlignMethod::ALL {
            assert_eq!(m.to_string().parse::<AlignMethod>().unwrap(), m);
        }
        assert!("warp".parse::<AlignMethod>().is_err());
        for band in [0.0, -0.1, 1.5, f64::NAN] {
            let s = AlignSettings {
                band,
                ..AlignSettings::default()
            };
            assert!(s.check().is_err(), "{band}");
        }
        assert!(settings(AlignMethod::Dtw).check().is_ok());
    }

    /// A reach: the tip wanders, heads for (1, 0, 0) from `start` to
    /// `arrive` (normalised time) and stays. Unevenly sampled when `uneven`.
    fn reach(id: i64, start: f64, arrive: f64, n: usize, uneven: bool) -> Demo {
        let times: Vec<f64> = (0..n)
            .map(|k| {
                let u = k as f64 / (n - 1) as f64;
                5.0 + 2.0
                    * if uneven {
                        u + 0.02 * (6.0 * u).sin() * u * (1.0 - u)
                    } else {
                        u
                    }
            })
            .collect();
        let markers = times
            .iter()
            .map(|&time| {
                let t = (time - 5.0) / 2.0;
                let f = ((t - start) / (arrive - start)).clamp(0.0, 1.0);
                let f = f * f * (3.0 - 2.0 * f);
                let wander = (1.0 - f) * 0.3;
                let tip = Point3::new(f + wander * (9.0 * t).cos(), wander * (7.0 * t).sin(), 0.0);
                vec![Point3::origin(), Point3::new(0.5, 0.0, 0.0), tip]
            })
            .collect();
        Demo { id, times, markers }
    }

    fn rec(demos: Vec<Demo>) -> Recordings {
        Recordings {
            demos,
            n_markers: 3,
        }
    }

    #[test]
    fn none_keeps_the_recordings_and_gives_identity_quartiles() {
        let r = rec(vec![
            reach(1, 0.3, 0.6, 80, false),
            reach(2, 0.5, 0.8, 90, true),
        ]);
        let a = align(&r, &settings(AlignMethod::None), 0.4).unwrap();
        assert_eq!(a.recordings, r);
        assert!(a.warnings.is_empty());
        for d in &a.alignment.demos {
            assert_eq!(d.quartiles(), [0.25, 0.5, 0.75]);
        }
    }

    #[test]
    fn landmarks_bring_the_arrivals_together_and_keep_ends_and_samples() {
        let r = rec(vec![
            reach(1, 0.25, 0.5, 120, false),
            reach(2, 0.45, 0.7, 100, true),
            reach(3, 0.35, 0.6, 110, false),
        ]);
        let a = align(&r, &settings(AlignMethod::Landmarks), 8.0 * 0.05).unwrap();
        assert!(a.warnings.is_empty(), "{:?}", a.warnings);
        // arrival within 5 cm: before alignment 0.25 apart, after close together
        let arrival = |d: &Demo| {
            let t = normalised_times(&d.times);
            let last = d.markers.last().unwrap()[2];
            let k = (0..d.times.len())
                .rev()
                .find(|&k| (d.markers[k][2] - last).norm() > 0.05)
                .unwrap();
            t[k + 1]
        };
        let before: Vec<f64> = r.demos.iter().map(arrival).collect();
        let after: Vec<f64> = a.recordings.demos.iter().map(arrival).collect();
        let range = |v: &[f64]| {
            v.iter().copied().fold(f64::MIN, f64::max) - v.iter().copied().fold(f64::MAX, f64::min)
        };
        assert!(range(&before) > 0.15, "{before:?}");
        assert!(range(&after) < 0.03, "{after:?}");
        for (o, n) in r.demos.iter().zip(&a.recordings.demos) {
            assert_eq!(o.markers, n.markers, "retiming keeps every sample");
            assert_eq!(o.times.first(), n.times.first());
            assert_eq!(o.times.last(), n.times.last());
            assert!(n.times.windows(2).all(|w| w[1] > w[0]));
        }
        // the early demo is slowed down: its own 0.5 lands later
        let q = a.alignment.demos[0].quartiles();
        assert!(q[1] > 0.55, "{q:?}");
        assert!(q.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn identical_demos_get_the_identity() {
        let r = rec(vec![
            reach(1, 0.3, 0.6, 100, false),
            reach(2, 0.3, 0.6, 100, false),
        ]);
        for m in [AlignMethod::Landmarks, AlignMethod::Dtw] {
            let a = align(&r, &settings(m), 0.4).unwrap();
            for d in &a.alignment.demos {
                for (q, e) in d.quartiles().iter().zip([0.25, 0.5, 0.75]) {
                    assert!((q - e).abs() < 1e-9, "{m}: {q} vs {e}");
                }
            }
        }
    }

    #[test]
    fn dtw_moves_a_late_demo_earlier_monotonely() {
        let r = rec(vec![
            reach(1, 0.25, 0.5, 120, false),
            reach(2, 0.45, 0.7, 100, false),
            reach(3, 0.35, 0.6, 110, true),
        ]);
        let a = align(&r, &settings(AlignMethod::Dtw), 0.4).unwrap();
        let (early, late) = (&a.alignment.demos[0].warp, &a.alignment.demos[1].warp);
        assert!(early.eval(0.5).unwrap() > 0.5 && late.eval(0.7).unwrap() < 0.7);
        for d in &a.recordings.demos {
            assert!(d.times.windows(2).all(|w| w[1] > w[0]));
        }
    }

    #[test]
    fn one_demo_or_a_demo_without_landmarks_is_a_warning() {
        let one = rec(vec![reach(1, 0.3, 0.6, 80, false)]);
        let a = align(&one, &settings(AlignMethod::Dtw), 0.4).unwrap();
        assert_eq!(a.recordings, one);
        assert!(
            a.warnings[0].contains("single demonstration"),
            "{:?}",
            a.warnings
        );
        let mut still = reach(2, 0.3, 0.6, 80, false);
        for m in &mut still.markers {
            m[2] = Point3::new(1.0, 0.0, 0.0);
        }
        let r = rec(vec![
            reach(1, 0.3, 0.6, 80, false),
            still,
            reach(3, 0.5, 0.8, 80, false),
        ]);
        let a = align(&r, &settings(AlignMethod::Landmarks), 0.4).unwrap();
        assert_eq!(a.warnings.len(), 1, "{:?}", a.warnings);
        assert!(a.warnings[0].contains("demo 2"), "{}", a.warnings[0]);
        assert_eq!(a.alignment.demos[1].quartiles(), [0.25, 0.5, 0.75]);
        assert_eq!(a.recordings.demos[1], r.demos[1]);
        assert!(a.alignment.demos[0].quartiles()[1] > 0.5);
    }

    #[test]
    fn synthetic_demos_stay_learnable_after_either_alignment() {
        let s = generate(&SyntheticConfig {
            demos: 4,
            markers: 5,
            rate_hz: 20.0,
            ..SyntheticConfig::default()
        })
        .unwrap();
        for m in [AlignMethod::Landmarks, AlignMethod::Dtw] {
            let a = align(&s.recordings, &settings(m), 0.4).unwrap();
            for d in &a.alignment.demos {
                let q = d.quartiles();
                assert!(q.iter().all(|v| (0.0..=1.0).contains(v)));
                assert!((q[1] - 0.5).abs() < 0.1, "{m}: {q:?}");
            }
        }
    }
}
