//! Figure: the GMM in the joint-variable view, per joint variable the
//! demonstrations at a few arm positions against t with the components' 2-sigma
//! ellipses in (t, joint variable), the classic figure of GMM/GMR for movements.

use plotters::prelude::*;

use crate::colormap::viridis;
use crate::input::{Ellipse2, ReportInput};
use crate::plot::{
    Area, Drawn, FONT, LABEL, TICK, clip_runs, draw_legend, ellipse_points, fmt_num, nearest_index,
    padded_range, svg_figure, ticks,
};
use crate::validate::component_is_drawable;

/// Text under the figure.
pub(crate) fn caption(input: &ReportInput) -> String {
    let s: Vec<String> = shown_columns(input)
        .iter()
        .map(|&j| fmt_num(input.grid_s.get(j).copied().unwrap_or(f64::NAN)))
        .collect();
    format!(
        "The Gaussian mixture seen the way GMM/GMR is usually drawn for movements: one panel per \
joint variable, time t across, the joint variable up. The thin lines are the demonstrations' \
smoothed joint variables at the arm positions s = {} (nearest grid columns), coloured by s (colour \
key in the first panel); the ellipses are the mixture's components projected onto (t, joint \
variable) at two standard deviations, coloured by the arm position s of their centre with the same \
colours (components lighter than half of 1/K are left out). Where the ellipses are narrow the \
demonstrations agree, GMR's variance is small and the arm is stiff there; where they are tall the \
demonstrations vary and the arm stays compliant.",
        s.join(", ")
    )
}

/// Arm positions whose demonstration curves are drawn.
const S_SHOWN: [f64; 3] = [0.25, 0.6, 1.0];
/// Colours stop short of viridis' yellow, which is hard to see on white.
const COLOR_SPAN: f64 = 0.85;
const PANEL: (u32, u32) = (580, 360);
const WEIGHT_FLOOR: f64 = 0.5;

fn s_color(s: f64) -> RGBColor {
    viridis(COLOR_SPAN * s.clamp(0.0, 1.0))
}

/// The grid columns drawn (nearest to [`S_SHOWN`], without repeats).
fn shown_columns(input: &ReportInput) -> Vec<usize> {
    let mut cols: Vec<usize> = S_SHOWN
        .iter()
        .map(|&s| nearest_index(&input.grid_s, s))
        .collect();
    cols.dedup();
    cols
}

/// The components in the (t, joint `j`) plane with their centre's s, heavy
/// enough to be drawn.
fn projected(input: &ReportInput, j: usize) -> Vec<(f64, Ellipse2)> {
    let dims = 2 + input.joints.len();
    let k = input.gmm.len().max(1) as f64;
    input
        .gmm
        .iter()
        .filter(|c| component_is_drawable(c, dims) && c.weight >= WEIGHT_FLOOR / k)
        .filter_map(|c| Some((*c.mean.get(1)?, c.project(0, 2 + j)?)))
        .collect()
}

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    let n = input.joints.len();
    let cols = if n == 1 { 1 } else { 2 };
    let rows = n.div_ceil(cols);
    let size = (PANEL.0 * cols as u32, PANEL.1 * rows as u32);
    svg_figure(size, |root| {
        let panels = root.split_evenly((rows, cols));
        for (j, area) in panels.iter().enumerate().take(n) {
            panel(area, input, j)?;
        }
        Ok(())
    })
}

fn panel(area: &Area<'_>, input: &ReportInput, j: usize) -> Drawn {
    let Some(joint) = input.joints.get(j) else {
        return Ok(());
    };
    let cols = shown_columns(input);
    let comps = projected(input, j);
    let t = &input.grid_t;
    let curve = |g: &ts_grid::Grid<f64>, js: usize| -> Vec<(f64, f64)> {
        t.iter()
            .enumerate()
            .map(|(i, &ti)| (ti, g.get(i, js).copied().unwrap_or(f64::NAN)))
            .collect()
    };
    let values: Vec<f64> = joint
        .demos
        .iter()
        .flat_map(|g| cols.iter().flat_map(move |&js| curve(g, js)))
        .map(|(_, v)| v)
        .chain(
            cols.iter()
                .flat_map(|&js| curve(&joint.mean, js))
                .map(|(_, v)| v),
        )
        .collect();
    let (t0, t1) = padded_range(t, 0.0);
    let (y0, y1) = padded_range(&values, 0.12);
    let title = format!("{} over t, with the GMM components", joint.name);
    let mut chart = ChartBuilder::on(area)
        .caption(&title, (FONT, LABEL + 1))
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(66)
        .build_cartesian_2d(t0..t1, y0..y1)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(222, 222, 222))
        .x_desc("t (normalised task time)")
        .y_desc(format!("{} ({})", joint.name, joint.unit))
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .x_label_formatter(&ticks((t0, t1), 10))
        .y_label_formatter(&ticks((y0, y1), 10))
        .draw()?;
    let (xb, yb) = ((t0, t1), (y0, y1));
    for (c, e) in &comps {
        let color = s_color(*c);
        for run in clip_runs(ellipse_points(e.mean, e.cov, 72), xb, yb) {
            chart.draw_series(std::iter::once(PathElement::new(
                run,
                color.mix(0.85).stroke_width(2),
            )))?;
        }
    }
    for &js in &cols {
        let s = input.grid_s.get(js).copied().unwrap_or(f64::NAN);
        let color = s_color(s);
        let mut first = true;
        for g in &joint.demos {
            for run in clip_runs(curve(g, js), xb, yb) {
                let series = chart.draw_series(std::iter::once(PathElement::new(
                    run,
                    color.mix(0.55).stroke_width(1),
                )))?;
                if j == 0 && first {
                    series
                        .label(format!("demonstrations at s = {}", fmt_num(s)))
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                        });
                }
                first = false;
            }
        }
    }
    if j == 0 {
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_project_onto_time_and_joint_variable() {
        let input = ReportInput::example(20, 11, 2);
        let p = projected(&input, 1);
        assert_eq!(p.len(), input.gmm.len());
        let (s, e) = p[0];
        let c = &input.gmm[0];
        let d = c.mean.len();
        assert_eq!(s, c.mean[1]);
        assert_eq!(e.mean, [c.mean[0], c.mean[3]]);
        assert_eq!(e.cov[0][1], c.cov[3]);
        assert_eq!(e.cov[1][1], c.cov[3 * d + 3]);
        assert_eq!(shown_columns(&input).len(), 3);
    }
}
