//! A self-contained HTML report of a learned stiffness model.
//!
//! A caller (the `stiffness` command line turns a `stiffness-learn` model into
//! one; this crate depends on neither) fills a [`ReportInput`] with plain numbers: the
//! recorded demonstrations, the GMR mean and standard deviation of each joint
//! variable over the (t, s) grid, the GMM components, the two stiffness maps, mean
//! arm shapes and the controller's reproduction. [`render`] validates it and returns
//! one HTML page with every figure inline (readable offline, no scripts, no external
//! files) plus each figure again as `figures/<name>.svg`.
//!
//! The figures (figure and equation numbers refer to the paper, see docs/method.md
//! in the repository), all drawn with plotters' SVG backend:
//!
//! 1. `demos_cartesian`: the demonstrations in Cartesian space, x-y and x-z
//!    projections (a planar recording: its plane only), tip paths and a few arm
//!    shapes per demo (paper Fig. 1a, 4a).
//! 2. `arm_3d`: the mean arm at a few instants in 3-D with its local frames, the
//!    demonstrations faint behind (Fig. 2, 4a/b).
//! 3. `joint_surfaces`: heat maps of the GMR mean of each joint variable over
//!    (t, s), eq. (1)-(4), with the heavier GMM components as 2-sigma ellipses and
//!    degenerate ones marked (Fig. 2, 3).
//! 4. `gmm_joints`: the demonstrations at a few s against t with the components'
//!    ellipses in (t, joint variable).
//! 5. `gmr_tubes`: GMR mean ± 2 sigma over t at s = 0.25, 0.5, 0.75, 1 with the
//!    demonstrations' curves (Fig. 1b, 4b).
//! 6. `stiffness_maps`: the GMR variability beside the spectral norms of the
//!    stiffness Kp of eq. (5) for the time-directed (`kp_t_norm`) and
//!    arm-index-directed (`kp_s_norm`) systems over (t, s).
//! 7. `arm_stiffness`: mean arm configurations at the phases of the task, each
//!    segment coloured by its stiffness, one panel each (Fig. 4c).
//! 8. `proximal_distal`: mean `kp_t_norm` over the proximal (s < 0.5) and distal
//!    (s ≥ 0.5) halves of the arm over time (Fig. 5).
//! 9. `joint_stiffness`: the diagonal of Kp per joint variable, proximal and
//!    distal, both systems.
//! 10. `reproduction`: the tip under the learned controller against every
//!     demonstration, their mean and the GMR mean, with start, end and target
//!     markers and the final-phase error (Fig. 1c).
//! 11. Only when the input has them: `alignment` (every demo's warp, and the
//!     tip's distance to its final position before and after alignment) and
//!     `component_selection` (BIC against K, the chosen K marked).
//! 12. The caller's summary and settings ([`Row`]s of name and value), as HTML
//!     tables, and the caller's warnings in a box at the top.
//!
//! [`render_trajectory`] draws the figure of one `stiffness reproduce` run;
//! [`render_closed_loop`] the page of one `stiffness simulate` run ([`closed_loop`]);
//! [`render_compare`] the page of `stiffness compare`, two learning runs side by
//! side ([`compare`]).
//!
//! Heat maps use a perceptual (viridis) colour map; stiffness maps that span more
//! than a factor of 100 switch to a logarithmic colour scale.
//!
//! # Defined behaviour on bad input
//! Mis-sized grids, empty demonstrations or joint lists, non-increasing axes and
//! non-finite values in the required numbers (grid axes, duration, GMR means,
//! stiffness maps) are a [`ReportError::Invalid`] naming the field. Non-finite values
//! in optional data (demonstration samples, standard deviations, demonstration
//! surfaces, components, arm snapshots, the reproduction, `explore_end`) are left
//! out of the figures and listed in a note on the page.
//!
//! # Example
//! ```
//! use stiffness_report::{render, ReportInput};
//!
//! let input = ReportInput::example(20, 8, 3); // 20 x 8 grid, 3 demonstrations
//! let report = render(&input)?;
//! assert!(report.html.starts_with("<!DOCTYPE html>"));
//! assert_eq!(report.files.len(), stiffness_report::FIGURE_NAMES.len());
//! assert!(report.files.iter().all(|(path, svg)| path.starts_with("figures/") && !svg.is_empty()));
//!
//! let mut bad = input.clone();
//! bad.kp_t_norm = stiffness_report::Grid::from_fn(20, 7, |_, _| 1.0); // 7 columns for 8 s values
//! assert!(render(&bad).is_err());
//! # Ok::<(), stiffness_report::ReportError>(())
//! ```

#![deny(missing_docs)]

pub mod closed_loop;
mod colormap;
pub mod compare;
mod error;
mod example;
mod figures;
mod html;
mod input;
mod number;
mod plot;
mod trajectory;
mod validate;

pub use closed_loop::render_closed_loop;
pub use compare::render_compare;
pub use error::ReportError;
pub use input::{
    AlignmentInput, ArmSnapshot, Component, Controller, DemoMarkers, DemoTiming, Ellipse2,
    JointVariable, ReportInput, Row, SelectionInput,
};
pub use number::sig4;
pub use trajectory::{TrajectoryInput, render_trajectory, trajectory_caption};
pub use ts_grid::Grid;
pub use validate::{MAX_AXIS_MAGNITUDE, MAX_DURATION_S, MAX_GRID_CELLS, MAX_JOINTS};

/// The file stems of the figures, in page order: figure `name` is written to
/// `figures/<name>.svg` and shown in the section with id `name`. The
/// optional `alignment` and `component_selection` follow when the input has
/// their data.
pub const FIGURE_NAMES: [&str; 10] = [
    "demos_cartesian",
    "arm_3d",
    "joint_surfaces",
    "gmm_joints",
    "gmr_tubes",
    "stiffness_maps",
    "arm_stiffness",
    "proximal_distal",
    "joint_stiffness",
    "reproduction",
];

/// A rendered report.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Report {
    /// The page, to be written as `report.html`; self-contained (figures inline).
    pub html: String,
    /// Extra files to write beside the page: `(relative path, contents)`, one
    /// `figures/<name>.svg` per figure, in [`FIGURE_NAMES`] order.
    pub files: Vec<(String, Vec<u8>)>,
}

/// Validate `input` and render the report.
///
/// # Errors
/// [`ReportError::Invalid`] when the input is inconsistent (see the crate docs for
/// what is an error and what is skipped with a note); [`ReportError::Draw`] if the
/// plotting library fails on a figure.
pub fn render(input: &ReportInput) -> Result<Report, ReportError> {
    let notes = validate::validate(input)?;
    let mut drawn = Vec::with_capacity(figures::FIGURES.len());
    for spec in &figures::FIGURES {
        let svg = (spec.draw)(input).map_err(|e| ReportError::Draw {
            figure: spec.name.to_string(),
            message: e.0,
        })?;
        drawn.push((spec, svg));
    }
    for (spec, svg) in figures::alignment::extra(input) {
        let svg = svg.map_err(|e| ReportError::Draw {
            figure: spec.name.to_string(),
            message: e.0,
        })?;
        drawn.push((spec, svg));
    }
    let mut warnings = input.warnings.clone();
    warnings.extend(figures::joints::degenerate_warnings(input));
    let html = html::page(input, &notes, &warnings, &drawn);
    let files = drawn
        .into_iter()
        .map(|(spec, svg)| (format!("figures/{}.svg", spec.name), svg.into_bytes()))
        .collect();
    Ok(Report { html, files })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figure_names_match_specs() {
        let names: Vec<&str> = figures::FIGURES.iter().map(|f| f.name).collect();
        assert_eq!(names, FIGURE_NAMES);
    }
}

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
