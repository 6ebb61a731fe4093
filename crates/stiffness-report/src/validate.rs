//! Checking a [`ReportInput`] before anything is drawn.
//!
//! Structural problems (mis-sized grids, empty demonstrations, non-increasing axes)
//! and non-finite values in the *required* numbers (the grid axes, the duration, the
//! GMR means and both stiffness maps) are errors. Non-finite values in *optional*
//! data (demonstration samples, standard deviations, demonstration surfaces, GMM
//! components, arm snapshots, the reproduction, `explore_end`) are skipped when
//! drawing, and each such field gets a note on the page.

use crate::error::ReportError;
use ts_grid::Grid;

use crate::input::{ArmSnapshot, Ellipse2, ReportInput};

/// The largest grid the report accepts (`nt * ns`): beyond it the heat maps would
/// make the page needlessly large.
pub const MAX_GRID_CELLS: usize = 250_000;

/// Largest magnitude accepted on the grid axes (they are normalised, [0, 1] is
/// expected; far larger values would overflow the axis layout).
pub const MAX_AXIS_MAGNITUDE: f64 = 1e6;

/// Longest task duration accepted, seconds.
pub const MAX_DURATION_S: f64 = 1e9;

/// The largest number of joint variables drawn side by side.
pub const MAX_JOINTS: usize = 8;

/// Notes about skipped data, shown on the page.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Notes {
    /// One sentence per field with skipped values.
    pub items: Vec<String>,
}

impl Notes {
    fn skipped(&mut self, field: &str, count: usize, what: &str) {
        if count > 0 {
            self.items
                .push(format!("{field}: {count} skipped ({what})"));
        }
    }
}

/// Validate `input`; on success return the notes about skipped optional values.
pub(crate) fn validate(input: &ReportInput) -> Result<Notes, ReportError> {
    let mut notes = Notes::default();
    check_axis("grid_t", &input.grid_t)?;
    check_axis("grid_s", &input.grid_s)?;
    let nt = input.grid_t.len();
    let ns = input.grid_s.len();
    let cells = nt.saturating_mul(ns);
    if cells > MAX_GRID_CELLS {
        return Err(ReportError::invalid(
            "grid_t, grid_s",
            format!("grid of {nt} x {ns} = {cells} cells exceeds the limit of {MAX_GRID_CELLS}"),
        ));
    }
    if !(input.duration_s > 0.0 && input.duration_s <= MAX_DURATION_S) {
        return Err(ReportError::invalid(
            "duration_s",
            format!(
                "must be a number of seconds > 0 and <= {MAX_DURATION_S:e}, got {}",
                input.duration_s
            ),
        ));
    }

    check_demos(input, &mut notes)?;

    if input.joints.is_empty() {
        return Err(ReportError::invalid("joints", "no joint variable given"));
    }
    if input.joints.len() > MAX_JOINTS {
        return Err(ReportError::invalid(
            "joints",
            format!(
                "{} joint variables, at most {MAX_JOINTS} are drawn",
                input.joints.len()
            ),
        ));
    }
    for (j, joint) in input.joints.iter().enumerate() {
        let base = format!("joints[{j}]");
        check_grid_shape(&format!("{base}.mean"), &joint.mean, nt, ns)?;
        check_finite(&format!("{base}.mean"), &joint.mean)?;
        check_grid_shape(&format!("{base}.std"), &joint.std, nt, ns)?;
        let bad = joint
            .std
            .iter()
            .filter(|v| !(v.is_finite() && **v >= 0.0))
            .count();
        notes.skipped(&format!("{base}.std"), bad, "non-finite or negative values");
        for (d, demo) in joint.demos.iter().enumerate() {
            let field = format!("{base}.demos[{d}]");
            check_grid_shape(&field, demo, nt, ns)?;
            let bad = demo.iter().filter(|v| !v.is_finite()).count();
            notes.skipped(&field, bad, "non-finite values");
        }
    }

    let bad = input
        .components
        .iter()
        .filter(|c| !ellipse_is_drawable(c))
        .count();
    notes.skipped(
        "components",
        bad,
        "components with a non-finite mean or covariance, or a covariance that is not positive semidefinite",
    );

    for (name, grid) in [
        ("kp_t_norm", &input.kp_t_norm),
        ("kp_s_norm", &input.kp_s_norm),
    ] {
        check_grid_shape(name, grid, nt, ns)?;
        check_finite(name, grid)?;
        if let Some(((i, j), _)) = grid.indexed().find(|(_, v)| **v < 0.0) {
            return Err(ReportError::invalid(
                format!("{name}[{i}, {j}]"),
                "a spectral norm cannot be negative",
            ));
        }
    }

    check_snapshots("arm_snapshots", &input.arm_snapshots, &mut notes)?;
    check_snapshots("reproduction", &input.reproduction, &mut notes)?;
    check_snapshots("mean_path", &input.mean_path, &mut notes)?;
    check_optional_grids(input, nt, ns, &mut notes)?;
    let dims = 2 + input.joints.len();
    let bad = input
        .gmm
        .iter()
        .filter(|c| !component_is_drawable(c, dims))
        .count();
    notes.skipped(
        "gmm",
        bad,
        "components of the wrong size or with a non-finite mean or covariance",
    );

    if let Some(e) = input.explore_end
        && !e.is_finite()
    {
        notes.skipped("explore_end", 1, "not a finite number, no line drawn");
    }
    Ok(notes)
}

/// The optional grids (variability, diagonal stiffness): a wrong shape is an error,
/// non-finite or negative values are skipped with a note.
fn check_optional_grids(
    input: &ReportInput,
    nt: usize,
    ns: usize,
    notes: &mut Notes,
) -> Result<(), ReportError> {
    let mut grids: Vec<(String, &Grid<f64>)> = Vec::new();
    if let Some(v) = &input.variability {
        grids.push(("variability".into(), v));
    }
    for (name, list) in [
        ("kp_t_diag", &input.kp_t_diag),
        ("kp_s_diag", &input.kp_s_diag),
    ] {
        if !list.is_empty() && list.len() != input.joints.len() {
            return Err(ReportError::invalid(
                name,
                format!(
                    "{} grids for {} joint variables (give one per joint variable, or none)",
                    list.len(),
                    input.joints.len()
                ),
            ));
        }
        grids.extend(
            list.iter()
                .enumerate()
                .map(|(k, g)| (format!("{name}[{k}]"), g)),
        );
    }
    for (field, grid) in grids {
        check_grid_shape(&field, grid, nt, ns)?;
        let bad = grid
            .iter()
            .filter(|v| !(v.is_finite() && **v >= 0.0))
            .count();
        notes.skipped(&field, bad, "non-finite or negative values");
    }
    Ok(())
}

/// Whether a full component has `dims` dimensions, finite numbers and a
/// non-negative diagonal.
pub(crate) fn component_is_drawable(c: &crate::input::Component, dims: usize) -> bool {
    c.mean.len() == dims
        && c.cov.len() == dims * dims
        && c.weight.is_finite()
        && c.mean.iter().chain(&c.cov).all(|v| v.is_finite())
        && (0..dims).all(|k| c.cov[k * dims + k] >= 0.0)
}

fn check_axis(field: &str, axis: &[f64]) -> Result<(), ReportError> {
    if axis.is_empty() {
        return Err(ReportError::invalid(field, "empty"));
    }
    if let Some(i) = axis.iter().position(|v| !v.is_finite()) {
        return Err(ReportError::invalid(
            format!("{field}[{i}]"),
            format!(
                "not a finite number: {}",
                axis.get(i).copied().unwrap_or(f64::NAN)
            ),
        ));
    }
    if let Some(i) = axis.iter().position(|v| v.abs() > MAX_AXIS_MAGNITUDE) {
        return Err(ReportError::invalid(
            format!("{field}[{i}]"),
            format!("magnitude above {MAX_AXIS_MAGNITUDE:e} (the axes are normalised)"),
        ));
    }
    if let Some(i) = axis.windows(2).position(|w| w[1] <= w[0]) {
        return Err(ReportError::invalid(
            format!("{field}[{}]", i + 1),
            "values must be strictly increasing",
        ));
    }
    Ok(())
}

fn check_grid_shape(
    field: &str,
    grid: &Grid<f64>,
    nt: usize,
    ns: usize,
) -> Result<(), ReportError> {
    if grid.shape() != (nt, ns) {
        return Err(ReportError::invalid(
            field,
            format!(
                "grid is {} x {} but grid_t x grid_s is {nt} x {ns}",
                grid.nt(),
                grid.ns()
            ),
        ));
    }
    Ok(())
}

fn check_finite(field: &str, grid: &Grid<f64>) -> Result<(), ReportError> {
    if let Some(((i, j), v)) = grid.indexed().find(|(_, v)| !v.is_finite()) {
        return Err(ReportError::invalid(
            format!("{field}[{i}, {j}]"),
            format!("not a finite number (t index {i}, s index {j}): {v}"),
        ));
    }
    Ok(())
}

fn check_demos(input: &ReportInput, notes: &mut Notes) -> Result<(), ReportError> {
    if input.demos.is_empty() {
        return Err(ReportError::invalid("demos", "no demonstration given"));
    }
    for (d, demo) in input.demos.iter().enumerate() {
        let base = format!("demos[{d}]");
        if demo.markers.is_empty() {
            return Err(ReportError::invalid(format!("{base}.markers"), "no sample"));
        }
        if demo.t.len() != demo.markers.len() {
            return Err(ReportError::invalid(
                format!("{base}.t"),
                format!(
                    "{} times for {} samples of markers",
                    demo.t.len(),
                    demo.markers.len()
                ),
            ));
        }
        let m = demo.markers.first().map_or(0, Vec::len);
        if m == 0 {
            return Err(ReportError::invalid(
                format!("{base}.markers[0]"),
                "sample without markers",
            ));
        }
        if let Some(k) = demo.markers.iter().position(|s| s.len() != m) {
            return Err(ReportError::invalid(
                format!("{base}.markers[{k}]"),
                format!(
                    "{} markers where sample 0 has {m}",
                    demo.markers.get(k).map_or(0, Vec::len)
                ),
            ));
        }
        let bad = demo
            .t
            .iter()
            .zip(&demo.markers)
            .filter(|(t, s)| !t.is_finite() || s.iter().flatten().any(|v| !v.is_finite()))
            .count();
        notes.skipped(&base, bad, "samples with a non-finite time or position");
    }
    Ok(())
}

fn check_snapshots(
    field: &str,
    snaps: &[ArmSnapshot],
    notes: &mut Notes,
) -> Result<(), ReportError> {
    let mut bad = 0;
    let mut bad_values = 0;
    for (k, snap) in snaps.iter().enumerate() {
        bad_values += snap.stiffness.iter().filter(|v| !v.is_finite()).count();
        if !snap.stiffness.is_empty() && snap.stiffness.len() != snap.points.len() {
            return Err(ReportError::invalid(
                format!("{field}[{k}].stiffness"),
                format!(
                    "{} values for {} points (give one per point, or none)",
                    snap.stiffness.len(),
                    snap.points.len()
                ),
            ));
        }
        if !snapshot_is_drawable(snap) {
            bad += 1;
        }
    }
    notes.skipped(
        field,
        bad,
        "snapshots with a non-finite time or position, or fewer than 2 points",
    );
    notes.skipped(
        &format!("{field} stiffness"),
        bad_values,
        "non-finite values, their segments drawn grey",
    );
    Ok(())
}

/// Whether a snapshot can be drawn: a finite time and at least two points, all finite.
pub(crate) fn snapshot_is_drawable(snap: &ArmSnapshot) -> bool {
    snap.t.is_finite()
        && snap.points.len() >= 2
        && snap.points.iter().flatten().all(|v| v.is_finite())
        && snap
            .frames
            .iter()
            .flatten()
            .flatten()
            .all(|v| v.is_finite())
}

/// Whether a component's 2-sigma ellipse can be drawn.
pub(crate) fn ellipse_is_drawable(c: &Ellipse2) -> bool {
    let [[a, b], [b2, d]] = c.cov;
    c.mean.iter().all(|v| v.is_finite())
        && [a, b, b2, d].iter().all(|v| v.is_finite())
        && a >= 0.0
        && d >= 0.0
        && a * d - b * b2 >= -1e-12 * (a * d).abs()
}
