//! Temporal alignment of multivariate time series.
//!
//! People do not repeat a task at the same pace: after each demonstration is
//! rescaled to t in [0, 1], the same phase of the task still starts at
//! different t. This crate finds, for every series, a smooth monotone warp
//! from its own time onto a common timeline:
//!
//! * [`Series`]: an n x d series sampled evenly over normalised time
//!   (t_i = i / (n - 1)); [`standardise`] puts columns on one scale.
//! * [`dtw`]: dynamic time warping with a Sakoe-Chiba band, the recursion
//!   D(i, j) = c(i, j) + min(D(i-1, j-1), D(i-1, j), D(i, j-1)) with
//!   c(i, j) = |a_i - b_j|² restricted to |i - j| <= w (Sakoe and Chiba
//!   1978), in O(n w) time and memory.
//! * [`Warp`]: a strictly increasing C1 map of [0, 1] onto itself with both
//!   ends kept (monotone cubic Hermite interpolation, PCHIP, through knots),
//!   with [`eval`](Warp::eval), [`inverse`](Warp::inverse) and
//!   [`landing`](Warp::landing); built through landmark pairs
//!   ([`Warp::through_landmarks`]) or from a smoothed DTW path
//!   ([`Warp::from_path`]).
//! * Common timelines: [`dtw_timeline`] (reference = the [`medoid`] under the
//!   DTW cost, then [`recentre`]d on the average clock) and
//!   [`landmark_timeline`] (each landmark onto its mean time).
//! * Landmarks of a series that settles on a final value: [`settle_time`],
//!   [`approach_start`], [`distance_to_final`].
//!
//! docs/time-align.md has the definitions, the defaults and the results on
//! the arm recordings.
//!
//! ```
//! use time_align::{Series, Warp, dtw, DEFAULT_BAND, PathSmoothing};
//!
//! // The same bump, early in `a` and late in `b`.
//! let bump = |c: f64, n: usize| -> Series {
//!     let v = (0..n).map(|i| (-((i as f64 / (n - 1) as f64 - c) / 0.08).powi(2)).exp());
//!     Series::new(v.collect(), 1).unwrap()
//! };
//! let (a, b) = (bump(0.4, 200), bump(0.5, 220));
//! let al = dtw(&a, &b, DEFAULT_BAND)?;
//! let w = Warp::from_path(&al.path, a.len(), b.len(), &PathSmoothing::default())?;
//! assert!((w.eval(0.4)? - 0.5).abs() < 0.02);      // a's bump lands on b's
//! assert!((w.inverse(w.eval(0.3)?)? - 0.3).abs() < 1e-12);
//! # Ok::<(), time_align::AlignError>(())
//! ```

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
