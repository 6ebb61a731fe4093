#![doc = include_str!("../README.md")]
//!
//! ## API
//!
//! * [`Series`]: an n x d series sampled evenly over normalised time
//!   (t_i = i / (n - 1)); [`standardise`] puts columns on one scale.
//! * [`dtw`] (path and cost, [`Alignment`]) and [`dtw_cost`] (cost only, two
//!   rows of memory) with a Sakoe-Chiba band ([`band_width`],
//!   [`DEFAULT_BAND`]).
//! * [`Warp`]: [`eval`](Warp::eval), [`inverse`](Warp::inverse),
//!   [`landing`](Warp::landing); built through landmark pairs
//!   ([`Warp::through_landmarks`]), from knots ([`Warp::from_knots`]) or from
//!   a smoothed DTW path ([`Warp::from_path`], [`PathSmoothing`]).
//! * Common timelines: [`dtw_timeline`] (settings [`DtwTimeline`], reference
//!   = the [`medoid`], then [`recentre`]d on the average clock) and
//!   [`landmark_timeline`] (each landmark onto its mean time).
//! * Landmarks of a series that settles on a final value: [`settle_time`],
//!   [`settle_profile`], [`approach_start`], [`reach_landmarks`]
//!   ([`ApproachSettings`]), [`distance_to_final`], and a DTW feature,
//!   [`reach_feature`].
//! * Every failure is an [`AlignError`] that names what and where.

#![deny(missing_docs)]

mod dtw;
mod error;
mod landmarks;
mod series;
mod timeline;
mod warp;

pub use dtw::{Alignment, DEFAULT_BAND, band_width, dtw, dtw_cost};
pub use error::AlignError;
pub use landmarks::{
    ApproachSettings, ReachFeature, approach_start, distance_to_final, reach_feature,
    reach_landmarks, settle_profile, settle_time,
};
pub use series::{Series, standardise};
pub use timeline::{
    COMPOSED_KNOTS, DtwTimeline, Medoid, Timeline, dtw_timeline, landmark_timeline, medoid,
    recentre,
};
pub use warp::{END_TOL, Knots, PathSmoothing, QUARTILES, Warp};
