//! Figure 4: the stiffness maps kp_t_norm(t, s) and kp_s_norm(t, s).

use plotters::prelude::*;

use super::heat::{HeatSpec, heatmap_panel};
use crate::colormap::ColorScale;
use crate::input::ReportInput;
use crate::plot::{Drawn, FONT, TICK, draw_vline, svg_figure};

/// Text under the figure.
pub(crate) const CAPTION: &str = "The learned stiffness of every part of the arm (s, vertical) at \
every moment of the task (t, horizontal; seconds on the top axis). Left: the spectral norm of the \
stiffness matrix Kp of the time-directed system (eq. 5): how hard the controller pulls that point \
of the arm back to the GMR mean when it is pushed away, in 1/s² on standardised joint variables \
(each joint variable divided by its spread over the demonstrations). Right: the same for the \
arm-index-directed system, which reads as the arm's resistance to bending and elongation at that \
point. Bright = stiff = the demonstrations were consistent there; dark = compliant = they varied. \
The dashed line marks the believed end of the exploration phase. When the values span more than a \
factor of 100 the colours follow a log scale (marked on the colour bar).";

/// Ratio of largest to smallest value above which the maps use a log colour scale.
const LOG_RATIO: f64 = 100.0;

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    svg_figure((1160, 470), |root| {
        let (left, right) = root.split_horizontally(580);
        let unit_s = if input.kp_s_unit.trim().is_empty() {
            "unit not given".to_string()
        } else {
            input.kp_s_unit.clone()
        };
        let bar_s = format!("kp_s_norm ({unit_s})");
        let maps = [
            (
                "kp_t_norm: along time",
                &input.kp_t_norm,
                "kp_t_norm (1/s²)",
            ),
            ("kp_s_norm: along the arm", &input.kp_s_norm, bar_s.as_str()),
        ];
        for ((title, grid, bar), area) in maps.into_iter().zip([&left, &right]) {
            let spec = HeatSpec {
                title,
                values: grid,
                scale: ColorScale::auto(grid.iter(), LOG_RATIO),
                bar_label: bar,
                seconds: Some(input.duration_s),
            };
            heatmap_panel(area, input, &spec, |chart| {
                explore_line(chart, input, WHITE)
            })?;
        }
        Ok(())
    })
}

/// The dashed vertical line at `explore_end`, labelled, if it is given, finite and
/// inside the chart.
pub(crate) fn explore_line(
    chart: &mut ChartContext<'_, SVGBackend<'_>, crate::plot::Xy>,
    input: &ReportInput,
    color: RGBColor,
) -> Drawn {
    let Some(e) = input.explore_end.filter(|e| e.is_finite()) else {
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
