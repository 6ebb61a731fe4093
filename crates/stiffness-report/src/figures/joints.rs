//! Figure 2: the joint-variable surfaces over (t, s) with the GMM components
//! (paper Fig. 2 left and Fig. 3).

use plotters::prelude::*;

use super::heat::{HeatSpec, heatmap_panel};
use super::space::chart_box;
use crate::colormap::ColorScale;
use crate::input::ReportInput;
use crate::plot::{Drawn, clip_runs, ellipse_points, svg_figure};
use crate::validate::ellipse_is_drawable;

/// Text under the figure.
pub(crate) const CAPTION: &str = "The arm is described, at every task time t and every position \
s along it, by four joint variables: three Euler angles (theta_x = torsion, theta_y and theta_z = \
bending) and an elongation dL of the local link. Each panel is the mean surface that Gaussian \
mixture regression (GMR, eq. 1-4) predicts for one joint variable from (t, s); colour is the \
value (colour bar on the right). The white ellipses are the components of the Gaussian mixture \
model (GMM) projected onto the (t, s) plane, drawn at two standard deviations: each component \
covers a patch of the task and of the arm, and GMR blends them smoothly.";

const PANEL: (u32, u32) = (580, 400);

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    let n = input.joints.len();
    let cols = if n == 1 { 1 } else { 2 };
    let rows = n.div_ceil(cols);
    let size = (PANEL.0 * cols as u32, PANEL.1 * rows as u32);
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
            heatmap_panel(area, input, &spec, |chart| {
                let (xb, yb) = chart_box(chart);
                for c in input.components.iter().filter(|c| ellipse_is_drawable(c)) {
                    let pts = ellipse_points(c.mean, c.cov, 96);
                    for run in clip_runs(pts, xb, yb) {
                        chart.draw_series(std::iter::once(PathElement::new(
                            run.clone(),
                            BLACK.mix(0.6).stroke_width(3),
                        )))?;
                        chart.draw_series(std::iter::once(PathElement::new(
                            run,
                            WHITE.stroke_width(1),
                        )))?;
                    }
                    let (x, y) = (c.mean[0], c.mean[1]);
                    if x >= xb.0 && x <= xb.1 && y >= yb.0 && y <= yb.1 {
                        chart.draw_series(std::iter::once(Cross::new(
                            (x, y),
                            4,
                            WHITE.stroke_width(2),
                        )))?;
                    }
                }
                Ok(())
            })?;
        }
        Ok(())
    })
}
