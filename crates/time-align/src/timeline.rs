//! A common timeline for several series: every series gets a warp from its
//! own time onto it.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use rayon::prelude::*;

use crate::{AlignError, PathSmoothing, Series, Warp, dtw, dtw_cost};

/// Knots of warps built by composition ([`recentre`]).
pub const COMPOSED_KNOTS: usize = 41;

/// The medoid of a set of series under the DTW cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Medoid {
    /// Index of the series whose summed DTW cost to all others is least
    /// (the lowest index on a tie).
    pub index: usize,
    /// Summed DTW cost of every series to all others.
    pub total_costs: Vec<f64>,
}

fn check_same_dim(series: &[Series], what: &'static str) -> Result<(), AlignError> {
    let Some(first) = series.first() else {
        return Err(AlignError::TooFewSeries {
            what,
            need: 1,
            got: 0,
        });
    };
    for (i, s) in series.iter().enumerate() {
        if s.dim() != first.dim() {
            return Err(AlignError::DimensionMismatch {
                what: format!("{what}: series {i} vs series 0"),
                a: s.dim(),
                b: first.dim(),
            });
        }
    }
    Ok(())
}

/// The medoid of `series` under DTW with Sakoe-Chiba `band`: n (n - 1) / 2
/// costs ([`dtw_cost`]), computed in parallel on rayon's current thread
/// pool and summed in a fixed order (the same result on any thread count).
pub fn medoid(series: &[Series], band: f64) -> Result<Medoid, AlignError> {
    check_same_dim(series, "medoid")?;
    let n = series.len();
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
        .collect();
    let costs = pairs
        .par_iter()
        .map(|&(a, b)| dtw_cost(&series[a], &series[b], band))
        .collect::<Result<Vec<f64>, AlignError>>()?;
    let mut total_costs = vec![0.0; n];
    for (&(a, b), c) in pairs.iter().zip(costs) {
        total_costs[a] += c;
        total_costs[b] += c;
    }
    let index = (0..n)
        .min_by(|&a, &b| total_costs[a].total_cmp(&total_costs[b]))
        .unwrap_or(0);
    Ok(Medoid { index, total_costs })
}

/// The average timeline of a set of warps w_i (own time of series i ->
/// a reference time): with ψ(τ) = mean_i w_i⁻¹(τ), the mean own time at
/// which the series pass reference time τ, series i gets h_i = ψ ∘ w_i. On
/// the result the mean of the inverse warps is the identity: every event
/// lands at the mean of the own times at which the series reach it, so the
/// common timeline does not depend on which series was the reference.
///
/// Built exactly at knots: at reference times τ_k ([`COMPOSED_KNOTS`] evenly
/// spaced ones and every warp's knots), h_i passes through
/// (w_i⁻¹(τ_k), mean_j w_j⁻¹(τ_k)), so mean_i h_i⁻¹ is the identity there;
/// PCHIP in between.
pub fn recentre(warps: &[Warp]) -> Result<Vec<Warp>, AlignError> {
    if warps.is_empty() {
        return Err(AlignError::TooFewSeries {
            what: "recentre",
            need: 1,
            got: 0,
        });
    }
    let n = COMPOSED_KNOTS;
    let mut tau: Vec<f64> = (0..n).map(|k| k as f64 / (n - 1) as f64).collect();
    for w in warps {
        tau.extend_from_slice(w.knots_y());
    }
    tau.sort_by(f64::total_cmp);
    tau.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let own: Vec<Vec<f64>> = warps
        .iter()
        .map(|w| tau.iter().map(|&u| w.inverse_unchecked(u)).collect())
        .collect();
    let psi: Vec<f64> = (0..tau.len())
        .map(|k| own.iter().map(|x| x[k]).sum::<f64>() / warps.len() as f64)
        .collect();
    own.into_iter()
        .map(|x| Warp::through_increasing(x, psi.clone()))
        .collect()
}

/// Settings of [`dtw_timeline`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct DtwTimeline {
    /// Sakoe-Chiba band, fraction of the length in (0, 1].
    pub band: f64,
    /// How each DTW path becomes a smooth warp.
    pub smoothing: PathSmoothing,
    /// Move the common timeline from the medoid's clock to the average
    /// clock ([`recentre`]).
    pub recentre: bool,
}

impl Default for DtwTimeline {
    /// Band [`crate::DEFAULT_BAND`] (0.2), default smoothing (sigma 0.08,
    /// 11 knots), recentred: the `dtw` recipe of docs/time-align.md.
    fn default() -> Self {
        Self {
            band: crate::DEFAULT_BAND,
            smoothing: PathSmoothing::default(),
            recentre: true,
        }
    }
}

/// Result of [`dtw_timeline`].
#[derive(Debug, Clone, PartialEq)]
pub struct Timeline {
    /// Index of the reference series (the DTW medoid).
    pub reference: usize,
    /// One warp per series: own time -> common time.
    pub warps: Vec<Warp>,
}

/// A common timeline by DTW: the reference is the medoid under the DTW cost
/// ([`medoid`]); every series is aligned onto it by [`dtw`], its path
/// smoothed into a [`Warp`] ([`Warp::from_path`]); then, if
/// `settings.recentre`, the timeline is moved to the average clock
/// ([`recentre`]). One series gets the identity.
pub fn dtw_timeline(series: &[Series], settings: &DtwTimeline) -> Result<Timeline, AlignError> {
    check_same_dim(series, "dtw_timeline")?;
    if series.len() == 1 {
        return Ok(Timeline {
            reference: 0,
            warps: vec![Warp::identity()],
        });
    }
    let reference = medoid(series, settings.band)?.index;
    let r = &series[reference];
    let warps = series
        .par_iter()
        .enumerate()
        .map(|(i, s)| {
            if i == reference {
                return Ok(Warp::identity());
            }
            let a = dtw(s, r, settings.band)?;
            Warp::from_path(&a.path, s.len(), r.len(), &settings.smoothing)
        })
        .collect::<Result<Vec<_>, AlignError>>()?;
    let warps = if settings.recentre {
        recentre(&warps)?
    } else {
        warps
    };
    Ok(Timeline { reference, warps })
}

/// Warps through landmarks onto their mean times: `landmarks[i]` holds the
/// own times (strictly increasing inside (0, 1)) of the same K events in
/// series i; each event lands at the mean of its own times over the series,
/// and each warp is the PCHIP through them ([`Warp::through_landmarks`]).
pub fn landmark_timeline(landmarks: &[Vec<f64>]) -> Result<Vec<Warp>, AlignError> {
    let Some(first) = landmarks.first() else {
        return Err(AlignError::TooFewSeries {
            what: "landmark_timeline",
            need: 1,
            got: 0,
        });
    };
    let k = first.len();
    if let Some((i, l)) = landmarks.iter().enumerate().find(|(_, l)| l.len() != k) {
        return Err(AlignError::DimensionMismatch {
            what: format!("landmark_timeline: landmarks of series {i} vs series 0"),
            a: l.len(),
            b: k,
        });
    }
    let mean: Vec<f64> = (0..k)
        .map(|e| landmarks.iter().map(|l| l[e]).sum::<f64>() / landmarks.len() as f64)
        .collect();
    landmarks
        .iter()
        .map(|l| Warp::through_landmarks(l, &mean))
        .collect()
}
