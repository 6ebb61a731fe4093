//! The gains a controller runs: Kp and Kv of both systems in the physical
//! units of the joint variables, at the grid points or anywhere in
//! (t, s) in [0, 1]^2 ([`Model::gains_at`]).
//!
//! The model holds the gains of the standardised joint variables
//! `z = D^-1 (q - c)`, with `c` the centres and `D = diag(scale)` of theta_x,
//! theta_y, theta_z and dL ([`Standardisation`](crate::Standardisation)). The
//! command `z'' = Kp_z (z_hat - z) - Kv_z z'` is, in `q = c + D z`,
//! `q'' = D Kp_z D^-1 (q_hat - q) - D Kv_z D^-1 q'`, so
//!
//! `Kp = D Kp_z D^-1`, `Kv = D Kv_z D^-1`, entry by entry
//! `Kp[i][j] = Kp_z[i][j] scale[i] / scale[j]`.
//!
//! A diagonal entry is the same in both units; an off-diagonal one couples a
//! radian to a metre. Along t the independent variable is time in seconds:
//! Kp in 1/s^2 (per unit of the joint variable), Kv in 1/s. Along s it is the
//! arm index s in [0, 1]: Kp per unit s^2, Kv per unit s.

use nalgebra::Matrix4;
use ts_grid::Grid;

use crate::{LearnError, Model};

/// Stiffness and damping of both dynamical systems at one (t, s), in the
/// physical units of (theta_x, theta_y, theta_z, dL): rad and m, time in
/// seconds, arm index in [0, 1] (see the module docs of [`Model::gains_at`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicalGains {
    /// Stiffness of the time-directed system (1/s^2).
    pub kp_t: Matrix4<f64>,
    /// Damping of the time-directed system (1/s).
    pub kv_t: Matrix4<f64>,
    /// Stiffness of the arm-index-directed system (per unit s^2).
    pub kp_s: Matrix4<f64>,
    /// Damping of the arm-index-directed system (per unit s).
    pub kv_s: Matrix4<f64>,
}

/// The interval of `axis` (increasing, non-empty) holding `x` and the weight
/// of its upper end, in [0, 1]; a one-point axis gives (0, 0).
pub(crate) fn bracket(axis: &[f64], x: f64) -> (usize, f64) {
    let n = axis.len();
    if n < 2 {
        return (0, 0.0);
    }
    let i = axis
        .partition_point(|&a| a <= x)
        .saturating_sub(1)
        .min(n - 2);
    let w = (x - axis[i]) / (axis[i + 1] - axis[i]);
    (i, w.clamp(0.0, 1.0))
}

/// Checks a query coordinate.
pub(crate) fn check_unit(name: &str, x: f64) -> Result<(), LearnError> {
    if x.is_finite() && (0.0..=1.0).contains(&x) {
        Ok(())
    } else {
        Err(LearnError::InvalidRequest(format!(
            "gains at {name} = {x}: {name} must lie in [0, 1]"
        )))
    }
}

impl Model {
    /// `scale[i] / scale[j]` of the joint variables: the factor from a
    /// standardised gain entry to the physical one.
    fn unit_ratios(&self) -> Matrix4<f64> {
        let sc = self.standardisation().scale();
        Matrix4::from_fn(|i, j| sc[i + 2] / sc[j + 2])
    }

    /// The physical gains at grid point (t index `i`, s index `j`), or `None`
    /// outside the grid.
    pub fn gains_at_grid(&self, i: usize, j: usize) -> Option<PhysicalGains> {
        let r = self.unit_ratios();
        let at = |g: &Grid<Matrix4<f64>>| g.get(i, j).map(|m| m.component_mul(&r));
        Some(PhysicalGains {
            kp_t: at(self.along_t().kp())?,
            kv_t: at(self.along_t().kv())?,
            kp_s: at(self.along_s().kp())?,
            kv_s: at(self.along_s().kv())?,
        })
    }

    /// Kp and Kv of both systems at normalised time `t` and arm index `s`,
    /// both in [0, 1], in physical units: bilinear between the four grid
    /// points around (t, s) (exactly the grid values at grid points), then
    /// `D K D^-1` (module docs). Allocation-free; a few hundred flops.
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
    /// let g = model.gains_at(0.9, 1.0)?;
    /// // The tip's stiffness against a bending error in theta_y, in 1/s^2:
    /// assert!(g.kp_t[(1, 1)] > 0.0);
    /// assert!(model.gains_at(1.5, 0.5).is_err());
    /// # Ok::<(), stiffness_learn::LearnError>(())
    /// ```
    pub fn gains_at(&self, t: f64, s: f64) -> Result<PhysicalGains, LearnError> {
        check_unit("t", t)?;
        check_unit("s", s)?;
        let (i, wt) = bracket(self.grid_t(), t);
        let (j, ws) = bracket(self.grid_s(), s);
        let (nt, ns) = (self.grid_t().len(), self.grid_s().len());
        let (i1, j1) = ((i + 1).min(nt - 1), (j + 1).min(ns - 1));
        let w = [
            (i, j, (1.0 - wt) * (1.0 - ws)),
            (i1, j, wt * (1.0 - ws)),
            (i, j1, (1.0 - wt) * ws),
            (i1, j1, wt * ws),
        ];
        let r = self.unit_ratios();
        let blend = |g: &Grid<Matrix4<f64>>| -> Result<Matrix4<f64>, LearnError> {
            let mut m = Matrix4::zeros();
            for &(a, b, weight) in &w {
                let k = g.get(a, b).ok_or_else(|| {
                    LearnError::InvalidRequest(format!("the model has no gains at ({a}, {b})"))
                })?;
                m += k * weight;
            }
            Ok(m.component_mul(&r))
        };
        Ok(PhysicalGains {
            kp_t: blend(self.along_t().kp())?,
            kv_t: blend(self.along_t().kv())?,
            kp_s: blend(self.along_s().kp())?,
            kv_s: blend(self.along_s().kv())?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bracket_finds_the_interval() {
        let axis = [0.0, 0.25, 0.5, 1.0];
        assert_eq!(bracket(&axis, 0.0), (0, 0.0));
        assert_eq!(bracket(&axis, 0.25), (1, 0.0));
        assert_eq!(bracket(&axis, 1.0), (2, 1.0));
        let (i, w) = bracket(&axis, 0.75);
        assert_eq!(i, 2);
        assert!((w - 0.5).abs() < 1e-15);
        assert_eq!(bracket(&[0.0], 0.7), (0, 0.0));
    }

    #[test]
    fn queries_outside_the_unit_square_are_refused() {
        for x in [-1e-9, 1.0 + 1e-9, f64::NAN, f64::INFINITY] {
            let e = check_unit("t", x).unwrap_err().to_string();
            assert!(e.contains("must lie in [0, 1]"), "{e}");
        }
        assert!(check_unit("s", 0.0).is_ok() && check_unit("s", 1.0).is_ok());
    }
}
