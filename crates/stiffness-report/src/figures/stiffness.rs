//! Figure: the stiffness maps kp_t_norm(t, s) and kp_s_norm(t, s), each beside
//! the GMR variability that sets it.

use plotters::prelude::*;

use super::heat::{HeatSpec, heatmap_panel};
use crate::colormap::ColorScale;
use crate::input::ReportInput;
use crate::plot::{Drawn, FONT, TICK, draw_vline, svg_figure};

/// Text under the figure.
pub(crate) fn caption(input: &ReportInput) -> String {
    let mut c = String::from(
        "The learned stiffness of every part of the arm (s, vertical) at every moment of the task \
(t, horizontal; seconds on the top axis). ",
    );
    if input.variability.is_some() {
        c.push_str(
            "Left: the variability of the demonstrations as GMR reads it, in standardised units \
(each joint variable divided by its spread over the demonstrations): the measure the stiffness \
norm follows; for the spectral norm the square root of the smallest eigenvalue of the GMR \
covariance (the least varying direction sets the largest stiffness). Middle and right: the \
stiffness that follows from it. Where the left map is bright (the demonstrations varied) the \
others are dark (compliant), and the other way round. ",
        );
    }
    c.push_str(
        "kp_t_norm: the spectral norm of the stiffness matrix Kp of the time-directed system (eq. 5), \
how hard the controller pulls that point of the arm back to the GMR mean, in 1/s² on standardised \
joint variables. kp_s_norm: the same for the arm-index-directed system, which reads as the arm's \
resistance to bending and elongation at that point. The dashed line marks the believed end of the \
exploration phase. When the values span more than a factor of 100 the colours follow a log scale \
(marked on the colour bar).",
    );
    if let Some(note) = boundary_note(input) {
        c.push(' ');
        c.push_str(&note);
    }
    if maps_coincide(input) {
        c.push_str(
            " Here the two stiffness maps hold the same numbers: they differ only in their units.",
        );
    }
    c
}

/// What the terminal condition does at the end of the horizon (t = 1 along time,
/// s = 1 along the arm), in the command line's names; `None` if unknown.
pub(crate) fn boundary_note(input: &ReportInput) -> Option<String> {
    let h = input.controller.horizon.as_str();
    let term = input.controller.terminal.as_str();
    match (h, term) {
        ("", _) => None,
        ("infinite", _) => Some(
            "The run used --horizon infinite: the gains are the stationary LQR gains of the local \
cost at every point, with no end of horizon, so nothing changes near t = 1 or s = 1, and the \
time-directed and arm-index-directed stiffness coincide up to their units."
                .to_string(),
        ),
        (h, "zero") => Some(format!(
            "The run used --horizon {h} --terminal zero: the cost ends at zero at the end of the \
horizon, so the stiffness falls towards 0 at t = 1 (time-directed) and at the tip s = 1 \
(arm-index-directed). That drop is the boundary condition, not something the demonstrations showed."
        )),
        (h, "stationary") => Some(format!(
            "The run used --horizon {h} --terminal stationary: the cost at the end of the horizon \
is the stationary one for the last point, so the gains there equal the infinite-horizon gains and \
the maps show no drop at t = 1 or s = 1."
        )),
        (h, t) => Some(format!("The run used --horizon {h} --terminal {t}.")),
    }
}

/// Whether the two stiffness maps hold the same numbers (relative 1e-9).
pub(crate) fn maps_coincide(input: &ReportInput) -> bool {
    let scale = input
        .kp_t_norm
        .iter()
        .chain(input.kp_s_norm.iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    scale > 0.0
        && input.kp_t_norm.shape() == input.kp_s_norm.shape()
        && input
            .kp_t_norm
            .iter()
            .zip(input.kp_s_norm.iter())
            .all(|(a, b)| (a - b).abs() <= 1e-9 * scale)
}

/// Ratio of largest to smallest value above which the maps use a log colour scale.
const LOG_RATIO: f64 = 100.0;

/// Draw the figure: the variability once (left, when given), then the two
/// stiffness maps.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    let with_var = input.variability.is_some();
    let width = if with_var { 1740 } else { 1160 };
    svg_figure((width, 470), |root| {
        let unit_s = if input.kp_s_unit.trim().is_empty() {
            "unit not given".to_string()
        } else {
            input.kp_s_unit.clone()
        };
        let bar_s = format!("kp_s_norm ({unit_s})");
        let maps = [
            (
                "kp_t_norm: stiffness along time",
                &input.kp_t_norm,
                "kp_t_norm (1/s²)",
            ),
            (
                "kp_s_norm: stiffness along the arm",
                &input.kp_s_norm,
                bar_s.as_str(),
            ),
        ];
        let cells = root.split_evenly((1, if with_var { 3 } else { 2 }));
        let mut next = cells.iter();
        if let Some(var) = &input.variability
            && let Some(area) = next.next()
        {
            let spec = HeatSpec {
                title: "GMR variability (standardised)",
                values: var,
                scale: ColorScale::auto(var.iter().filter(|v| v.is_finite()), LOG_RATIO),
                bar_label: "variability the norm follows",
                seconds: Some(input.duration_s),
            };
            heatmap_panel(area, (&input.grid_t, &input.grid_s), &spec, |chart| {
                explore_line(chart, input.explore_end, WHITE)
            })?;
        }
        for ((title, grid, bar), area) in maps.into_iter().zip(next) {
            let spec = HeatSpec {
                title,
                values: grid,
                scale: ColorScale::auto(grid.iter(), LOG_RATIO),
                bar_label: bar,
                seconds: Some(input.duration_s),
            };
            heatmap_panel(area, (&input.grid_t, &input.grid_s), &spec, |chart| {
                explore_line(chart, input.explore_end, WHITE)
            })?;
        }
        Ok(())
    })
}

/// The dashed vertical line at `explore_end`, labelled, if it is given, finite and
/// inside the chart.
pub(crate) fn explore_line(
    chart: &mut ChartContext<'_, SVGBackend<'_>, crate::plot::Xy>,
    explore_end: Option<f64>,
    color: RGBColor,
) -> Drawn {
    let Some(e) = explore_end.filter(|e| e.is_finite()) else {
        return Ok(());
    };
    let xr = chart.x_range();
    let yr = chart.y_range();
    if e < xr.start || e > xr.end {
        return Ok(());
    }
    draw_vline(chart, e, (yr.start, yr.end), color.stroke_width(2))?;
    let y = yr.end - 0.04 * (yr.end - yr.start);
    chart.draw_series(std::iter::once(Text::new(
        " end of exploration",
        (e, y),
        (FONT, TICK).into_font().color(&color),
    )))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn captions_state_the_boundary() {
        let mut input = ReportInput::example(6, 4, 2);
        input.controller.horizon = "finite".into();
        input.controller.terminal = "zero".into();
        assert!(caption(&input).contains("falls towards 0 at t = 1"));
        input.controller.terminal = "stationary".into();
        assert!(caption(&input).contains("no drop"));
        input.controller.horizon = "infinite".into();
        input.kp_s_norm = input.kp_t_norm.clone();
        let c = caption(&input);
        assert!(c.contains("--horizon infinite") && c.contains("differ only in their units"));
        input.controller.horizon = String::new();
        assert!(boundary_note(&input).is_none());
    }
}
