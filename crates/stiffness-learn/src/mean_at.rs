//! The reference a controller tracks: the GMR mean joint variables and their
//! rate of change in time at any (t, s) in [0, 1]^2 ([`Model::mean_at`]).
//!
//! The mean is bilinear between the four grid points around (t, s), exactly
//! as the gains of [`Model::gains_at`]. Its time derivative is the central
//! difference of the grid mean along t at each of those grid points
//! (one-sided at t = 0 and t = 1), divided by the task's duration in seconds,
//! and blended with the same weights: the same reference velocity the
//! time-directed reproduction feeds forward.

use nalgebra::Vector4;

use crate::gains_at::{bracket, check_unit};
use crate::{LearnError, Model};

/// The mean joint variables (theta_x, theta_y, theta_z, dL) at one (t, s), in
/// rad and m, and their time derivative in rad/s and m/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanState {
    /// GMR mean of the joint variables (rad, m).
    pub q: Vector4<f64>,
    /// Its rate of change in task time (rad/s, m/s).
    pub dq_dt: Vector4<f64>,
}

impl Model {
    /// The mean joint variables and their time derivative at normalised time
    /// `t` and arm index `s`, both in [0, 1], in physical units (module
    /// docs). Allocation-free.
    ///
    /// # Errors
    /// [`LearnError::InvalidRequest`] when `t` or `s` is outside [0, 1] or
    /// not finite (no clamping).
    ///
    /// # Example
    /// ```
    /// # use stiffness_learn::{GmmSettings, GridSettings, LearnSettings, learn, synthetic};
    /// # let demos = synthetic::generate(&synthetic::SyntheticConfig {
    /// #     demos: 4, markers: 5, rate_hz: 20.0, ..Default::default() })?;
    /// # let settings = LearnSettings { links: 6,
    /// #     grid: GridSettings { grid_t: 30, ..GridSettings::default() },
    /// #     gmm: GmmSettings { components: 6, ..GmmSettings::default() },
    /// #     ..LearnSettings::default() }.check()?;
    /// # let model = learn(&demos.recordings, &settings, &mut |_| {})?.model().clone();
    /// let m = model.mean_at(0.0, 1.0)?;
    /// assert_eq!(m.q, *model.mean().get(0, model.grid_s().len() - 1).unwrap());
    /// assert!(model.mean_at(0.5, -0.1).is_err());
    /// # Ok::<(), stiffness_learn::LearnError>(())
    /// ```
    pub fn mean_at(&self, t: f64, s: f64) -> Result<MeanState, LearnError> {
        check_unit("t", t)?;
        check_unit("s", s)?;
        let (gt, gs) = (self.grid_t(), self.grid_s());
        let (i, wt) = bracket(gt, t);
        let (j, ws) = bracket(gs, s);
        let (nt, ns) = (gt.len(), gs.len());
        let (i1, j1) = ((i + 1).min(nt - 1), (j + 1).min(ns - 1));
        let mean = self.mean();
        let at = |a: usize, b: usize| {
            mean.get(a, b).copied().ok_or_else(|| {
                LearnError::InvalidRequest(format!("the model has no mean at ({a}, {b})"))
            })
        };
        let rate = |a: usize, b: usize| -> Result<Vector4<f64>, LearnError> {
            let (lo, hi) = (a.saturating_sub(1), (a + 1).min(nt - 1));
            let dt = (gt[hi] - gt[lo]) * self.duration_s();
            if dt > 0.0 {
                Ok((at(hi, b)? - at(lo, b)?) / dt)
            } else {
                Ok(Vector4::zeros())
            }
        };
        let w = [
            (i, j, (1.0 - wt) * (1.0 - ws)),
            (i1, j, wt * (1.0 - ws)),
            (i, j1, (1.0 - wt) * ws),
            (i1, j1, wt * ws),
        ];
        let mut out = MeanState {
            q: Vector4::zeros(),
            dq_dt: Vector4::zeros(),
        };
        for &(a, b, weight) in &w {
            out.q += at(a, b)? * weight;
            out.dq_dt += rate(a, b)? * weight;
        }
        Ok(out)
    }
}
