//! Validation of a model read from a file: every field, after deserialising,
//! so that nothing downstream (reproduction, gains, the report) meets an
//! inconsistent or non-finite model. Each failure says which field and why.

use nalgebra::Matrix4;
use ts_grid::Grid;

use super::Model;
use crate::LearnError;
use crate::model_format::show;

/// How far the base quaternion's norm may be from 1.
pub(crate) const QUATERNION_TOLERANCE: f64 = 1e-6;

/// Relative tolerance of the steps against the values `learn` computes from
/// the grid and the duration.
const AXIS_TOLERANCE: f64 = 1e-9;

/// Relative tolerance of a symmetric matrix's asymmetry.
const SYMMETRY_TOLERANCE: f64 = 1e-8;

fn bad(message: String) -> Result<(), LearnError> {
    Err(LearnError::ModelFile(message))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= AXIS_TOLERANCE * a.abs().max(b.abs()).max(1.0)
}

/// Index and value of the first non-finite number of a grid, if any.
fn first_non_finite<const N: usize>(
    g: &Grid<[f64; N]>,
    shape: (usize, usize),
) -> Option<(usize, usize)> {
    (0..shape.0)
        .flat_map(|i| (0..shape.1).map(move |j| (i, j)))
        .find(|&(i, j)| g.get(i, j).is_none_or(|v| v.iter().any(|x| !x.is_finite())))
}

/// Whether `m` is symmetric (within [`SYMMETRY_TOLERANCE`] of its largest entry).
fn is_symmetric(m: &Matrix4<f64>) -> bool {
    let scale = m.amax().max(f64::MIN_POSITIVE);
    (m - m.transpose()).amax() <= SYMMETRY_TOLERANCE * scale
}

/// Checks a grid of 4 x 4 matrices: finite everywhere, and symmetric
/// positive definite when `spd`.
fn check_matrices(
    name: &str,
    g: &Grid<Matrix4<f64>>,
    grid: (&[f64], &[f64]),
    spd: bool,
) -> Result<(), LearnError> {
    let (nt, ns) = (grid.0.len(), grid.1.len());
    let as_arrays = g.map(|m| std::array::from_fn::<f64, 16, _>(|k| m[(k / 4, k % 4)]));
    if let Some((i, j)) = first_non_finite(&as_arrays, (nt, ns)) {
        return bad(format!(
            "{name} holds a non-finite number at t index {i}, s index {j}"
        ));
    }
    if !spd {
        return Ok(());
    }
    for i in 0..nt {
        for j in 0..ns {
            let Some(m) = g.get(i, j) else {
                return bad(format!("{name} has no value at t index {i}, s index {j}"));
            };
            if !is_symmetric(m) {
                return bad(format!(
                    "{name} at t index {i}, s index {j} is not symmetric"
                ));
            }
            if m.cholesky().is_none() {
                return bad(format!(
                    "{name} at t index {i}, s index {j} is not positive definite"
                ));
            }
        }
    }
    Ok(())
}

impl Model {
    /// Every field of a model read from a file: sizes against the grid,
    /// finite numbers, positive scales and lengths, a unit base quaternion,
    /// the grid axes and steps `learn` computes, covariances symmetric
    /// positive definite, and the stored settings matching the model.
    pub(crate) fn check(&self) -> Result<(), LearnError> {
        self.check_scalars()?;
        self.check_axes()?;
        let grid = (self.grid_t.as_slice(), self.grid_s.as_slice());
        let shape = (grid.0.len(), grid.1.len());
        if self.mean.shape() != shape {
            return bad(format!(
                "mean is {} x {}, the grid {} x {}",
                self.mean.shape().0,
                self.mean.shape().1,
                shape.0,
                shape.1
            ));
        }
        let mean = self.mean.map(|v| [v[0], v[1], v[2], v[3]]);
        if let Some((i, j)) = first_non_finite(&mean, shape) {
            return bad(format!(
                "mean holds a non-finite number at t index {i}, s index {j}"
            ));
        }
        if self.cov.shape() != shape {
            return bad("cov does not match the grid".into());
        }
        check_matrices("cov", &self.cov, grid, true)?;
        let steps = [
            (
                "along_t",
                &self.along_t,
                self.duration_s / (shape.0 - 1) as f64,
            ),
            (
                "along_s",
                &self.along_s,
                if shape.1 > 1 {
                    (grid.1[shape.1 - 1] - grid.1[0]) / (shape.1 - 1) as f64
                } else {
                    1.0
                },
            ),
        ];
        for (name, field, step) in steps {
            if field.kp().shape() != shape || field.kv().shape() != shape {
                return bad(format!("{name} gains do not match the grid"));
            }
            check_matrices(&format!("{name} kp"), field.kp(), grid, false)?;
            check_matrices(&format!("{name} kv"), field.kv(), grid, false)?;
            if !close(field.step(), step) {
                return bad(format!(
                    "{name} step is {}, expected {} from the grid and duration",
                    show(field.step()),
                    show(step)
                ));
            }
            if !field.is_consistent(shape) {
                return bad(format!("{name} gains are inconsistent"));
            }
        }
        Ok(())
    }

    /// Counts, lengths, the base pose, the standardisation and the mixture.
    fn check_scalars(&self) -> Result<(), LearnError> {
        // The stored settings hold the ranges the options have.
        crate::ranges::check_settings(&self.settings)
            .map_err(|e| LearnError::ModelFile(e.to_string()))?;
        if self.links == 0 {
            return bad("links must be at least 1".into());
        }
        if self.settings.links != self.links {
            return bad(format!(
                "the settings say {} links, the model has {}",
                self.settings.links, self.links
            ));
        }
        if self.demos == 0 {
            return bad("demos must be at least 1".into());
        }
        if !(self.rest_length.is_finite() && self.rest_length > 0.0) {
            return bad(format!(
                "rest_length must be a positive number of metres (got {})",
                show(self.rest_length)
            ));
        }
        if !crate::ranges::DURATION_S.contains_real(self.duration_s) {
            return bad(format!(
                "duration_s is {}, out of range: must be {} seconds",
                show(self.duration_s),
                crate::ranges::DURATION_S.text()
            ));
        }
        if !self.base.translation.iter().all(|v| v.is_finite()) {
            return bad("base translation holds a non-finite number".into());
        }
        let q = self.base.rotation;
        let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm.is_finite() && (norm - 1.0).abs() <= QUATERNION_TOLERANCE) {
            return bad(format!(
                "base rotation [{}, {}, {}, {}] is not a unit quaternion (norm {}, must be 1 within {QUATERNION_TOLERANCE})",
                show(q[0]),
                show(q[1]),
                show(q[2]),
                show(q[3]),
                show(norm)
            ));
        }
        if self.markers == 0 || self.marker_fractions.len() != self.markers {
            return bad(format!(
                "{} markers but {} marker fractions",
                self.markers,
                self.marker_fractions.len()
            ));
        }
        if !self.marker_fractions.iter().all(|f| f.is_finite()) {
            return bad("marker_fractions holds a non-finite number".into());
        }
        if !self.standardisation.is_valid() {
            return bad(
                "standardisation: every centre must be finite and every scale positive and finite"
                    .into(),
            );
        }
        if self.gmm.dim() != crate::COLUMNS.len() {
            return bad(format!(
                "the mixture has {} dimensions, expected {}",
                self.gmm.dim(),
                crate::COLUMNS.len()
            ));
        }
        Ok(())
    }

    /// The grid axes: `grid_t` evenly from 0 to 1 with the settings' size,
    /// `grid_s` the links' arm index.
    fn check_axes(&self) -> Result<(), LearnError> {
        let nt = self.grid_t.len();
        if nt < 2 || nt != self.settings.grid.grid_t {
            return bad(format!(
                "grid_t has {nt} values, the settings say {} (at least 2)",
                self.settings.grid.grid_t
            ));
        }
        // Exactly the values learn computes (i / (n - 1)): a NaN or an
        // infinity is never equal to them.
        for (i, &t) in self.grid_t.iter().enumerate() {
            let want = i as f64 / (nt - 1) as f64;
            if t != want {
                return bad(format!(
                    "grid_t[{i}] is {}, expected {want} (evenly from 0 to 1)",
                    show(t)
                ));
            }
        }
        if self.grid_s.len() != self.links {
            return bad(format!(
                "{} links but {} grid s values",
                self.links,
                self.grid_s.len()
            ));
        }
        for (j, &s) in self.grid_s.iter().enumerate() {
            let want = continuum_kinematics::link_s(j, self.links);
            if s != want {
                return bad(format!(
                    "grid_s[{j}] is {}, expected {want} (the links' arm index)",
                    show(s)
                ));
            }
        }
        Ok(())
    }
}
