//! Figure: the joint-variable surfaces over (t, s) with the main GMM components
//! (paper Fig. 2 left and Fig. 3), degenerate components marked.

use plotters::prelude::*;

use super::heat::{HeatSpec, heatmap_panel};
use super::space::chart_box;
use crate::colormap::ColorScale;
use crate::input::{Ellipse2, ReportInput};
use crate::plot::{Drawn, FONT, TICK, clip_runs, ellipse_points, fmt_num, svg_figure};
use crate::validate::ellipse_is_drawable;

/// Text under the figure.
pub(crate) fn caption(input: &ReportInput) -> String {
    let k = input.components.len();
    let shown = main_components(input).len();
    let degenerate = degenerate_components(input).len();
    let mut c = format!(
        "The arm is described, at every task time t and every position s along it, by four joint \
variables: three Euler angles (theta_x = torsion, theta_y and theta_z = bending) and an elongation \
dL of the local link. Each panel is the mean surface that Gaussian mixture regression (GMR, eq. \
1-4) predicts for one joint variable from (t, s); colour is the value (colour bar on the right). \
The outlines are the components of the Gaussian mixture model (GMM) projected onto the (t, s) \
plane at two standard deviations, coloured by their weight (pale = light, dark red = heavy); only \
the {shown} of {k} components whose weight is at least half of 1/K are drawn, so the page stays \
readable. Each component covers a patch of the task and of the arm, and GMR blends them smoothly."
    );
    if degenerate > 0 {
        c.push_str(&format!(
            " Dashed with a cross and \"degenerate\": {degenerate} component(s) with almost no \
extent along t or s (less than a quarter of the grid spacing): such a component has collapsed onto \
the data of one arm position or one instant and GMR leans on it there (see the warnings at the top)."
        ));
    }
    c
}

const PANEL: (u32, u32) = (580, 400);

/// Light components (weight below this fraction of 1/K) are not drawn.
const WEIGHT_FLOOR: f64 = 0.5;
/// A component is degenerate when its standard deviation along t or s is below
/// this fraction of the grid spacing on that axis.
const DEGENERATE_FRACTION: f64 = 0.25;
const DEGENERATE: RGBColor = RGBColor(255, 60, 60);

/// The drawable components heavy enough to be drawn.
pub(crate) fn main_components(input: &ReportInput) -> Vec<&Ellipse2> {
    let k = input.components.len().max(1) as f64;
    input
        .components
        .iter()
        .filter(|c| ellipse_is_drawable(c) && c.weight >= WEIGHT_FLOOR / k)
        .collect()
}

fn mean_spacing(axis: &[f64]) -> f64 {
    match (axis.first(), axis.last()) {
        (Some(a), Some(b)) if axis.len() > 1 => (b - a) / (axis.len() - 1) as f64,
        _ => 1.0,
    }
}

/// Indices (into `components`) of the drawable components with almost no extent
/// along t or s, and the axis ("t" or "s") that collapsed.
pub(crate) fn degenerate_components(input: &ReportInput) -> Vec<(usize, &'static str)> {
    let dt = DEGENERATE_FRACTION * mean_spacing(&input.grid_t);
    let ds = DEGENERATE_FRACTION * mean_spacing(&input.grid_s);
    input
        .components
        .iter()
        .enumerate()
        .filter(|(_, c)| ellipse_is_drawable(c))
        .filter_map(|(k, c)| {
            if c.cov[1][1].max(0.0).sqrt() < ds {
                Some((k, "s"))
            } else if c.cov[0][0].max(0.0).sqrt() < dt {
                Some((k, "t"))
            } else {
                None
            }
        })
        .collect()
}

/// One warning per degenerate component, for the box at the top of the page.
pub(crate) fn degenerate_warnings(input: &ReportInput) -> Vec<String> {
    degenerate_components(input)
        .into_iter()
        .filter_map(|(k, axis)| {
            let c = input.components.get(k)?;
            let sd = if axis == "s" { c.cov[1][1] } else { c.cov[0][0] }.max(0.0).sqrt();
            Some(format!(
                "GMM component {k} (weight {}, at t = {}, s = {}) has almost no extent along {axis} \
(standard deviation {}): it has collapsed onto the data of one {}. Fewer components \
(--components) or a larger --reg usually avoid it.",
                fmt_num(c.weight),
                fmt_num(c.mean[0]),
                fmt_num(c.mean[1]),
                fmt_num(sd),
                if axis == "s" { "arm position" } else { "instant" }
            ))
        })
        .collect()
}

/// Outline colour of a component of weight `w` among weights up to `w_max`:
/// pale orange (light) to dark red (heavy).
fn weight_color(w: f64, w_max: f64) -> RGBColor {
    let u = if w_max > 0.0 {
        (w / w_max).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let lerp = |a: f64, b: f64| (a + u * (b - a)).round() as u8;
    RGBColor(lerp(253.0, 165.0), lerp(208.0, 15.0), lerp(162.0, 21.0))
}

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    let n = input.joints.len();
    let cols = if n == 1 { 1 } else { 2 };
    let rows = n.div_ceil(cols);
    let size = (PANEL.0 * cols as u32, PANEL.1 * rows as u32);
    let shown = main_components(input);
    let w_max = shown.iter().map(|c| c.weight).fold(0.0, f64::max);
    let degenerate = degenerate_components(input);
    svg_figure(size, |root| {
        let panels = root.split_evenly((rows, cols));
        for (joint, area) in input.joints.iter().zip(&panels) {
            let title = format!("{}: GMR mean ({})", joint.name, joint.unit);
            let bar = format!("{} ({})", joint.name, joint.unit);
            let spec = HeatSpec {
                title: &title,
                values: &joint.mean,
                scale: ColorScale::linear(joint.mean.iter()),
                bar_label: &bar,
                seconds: None,
            };
            heatmap_panel(area, (&input.grid_t, &input.grid_s), &spec, |chart| {
                let (xb, yb) = chart_box(chart);
                for c in &shown {
                    let pts = ellipse_points(c.mean, c.cov, 96);
                    for run in clip_runs(pts, xb, yb) {
                        chart.draw_series(std::iter::once(PathElement::new(
                            run.clone(),
                            BLACK.mix(0.6).stroke_width(3),
                        )))?;
                        chart.draw_series(std::iter::once(PathElement::new(
                            run,
                            weight_color(c.weight, w_max).stroke_width(2),
                        )))?;
                    }
                }
                for &(k, _) in &degenerate {
                    let Some(c) = input.components.get(k) else {
                        continue;
                    };
                    let pts = ellipse_points(c.mean, c.cov, 96);
                    for run in clip_runs(pts, xb, yb) {
                        // Dashed: every other short piece of the outline.
                        for piece in run.chunks(4).step_by(2) {
                            chart.draw_series(std::iter::once(PathElement::new(
                                piece.to_vec(),
                                DEGENERATE.stroke_width(3),
                            )))?;
                        }
                    }
                    let (x, y) = (c.mean[0], c.mean[1]);
                    if x >= xb.0 && x <= xb.1 && y >= yb.0 && y <= yb.1 {
                        chart.draw_series(std::iter::once(Cross::new(
                            (x, y),
                            6,
                            DEGENERATE.stroke_width(3),
                        )))?;
                        // Label inside the chart: left of the mean near the right edge.
                        let yl = if y > 0.5 * (yb.0 + yb.1) {
                            y - 0.06 * (yb.1 - yb.0)
                        } else {
                            y + 0.08 * (yb.1 - yb.0)
                        };
                        let xl = x.min(xb.1 - 0.2 * (xb.1 - xb.0)).max(xb.0);
                        chart.draw_series(std::iter::once(Text::new(
                            format!("degenerate ({k})"),
                            (xl, yl),
                            (FONT, TICK).into_font().color(&DEGENERATE),
                        )))?;
                    }
                }
                Ok(())
            })?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn light_and_collapsed_components_are_told_apart() {
        let mut input = ReportInput::example(20, 11, 2);
        let k = input.components.len();
        // The example's components are all of weight 1/K; the last has collapsed on s = 1.
        assert_eq!(main_components(&input).len(), k);
        assert_eq!(degenerate_components(&input), vec![(k - 1, "s")]);
        input.components[0].weight = 0.1 / k as f64;
        input.components[1].cov = [[1e-8, 0.0], [0.0, 0.03]];
        assert_eq!(main_components(&input).len(), k - 1);
        assert_eq!(degenerate_components(&input), vec![(1, "t"), (k - 1, "s")]);
        let w = degenerate_warnings(&input);
        assert_eq!(w.len(), 2);
        assert!(w[0].contains("along t"), "{}", w[0]);
        assert!(w[1].contains("along s"), "{}", w[1]);
        input.components[1].cov = [[0.01, 0.0], [0.0, 0.03]];
        let w = degenerate_warnings(&input);
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("along s"), "{}", w[0]);
    }
}
