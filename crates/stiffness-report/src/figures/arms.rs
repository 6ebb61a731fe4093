//! Figure 5: mean arm configurations at several times, each segment coloured by its
//! stiffness (paper Fig. 4c).

use plotters::prelude::*;

use super::space::{Projection, chart_box, projection_chart};
use crate::colormap::{ColorScale, finite_range};
use crate::input::ReportInput;
use crate::plot::{Area, Drawn, FONT, TICK, draw_colorbar, fmt_num, inside, keep_near, svg_figure};
use crate::validate::snapshot_is_drawable;

/// Text under the figure.
pub(crate) const CAPTION: &str = "The mean shape of the arm (from the GMR mean) at several moments \
of the task, seen from above and from the side; the label at the tip gives the normalised time t. \
Each segment of the arm is coloured by the stiffness learned for that part of the arm at that \
moment (kp_t_norm, colour bar on the right): bright segments are stiff, dark ones compliant. In the \
reaching task the arm starts compliant while the demonstrator explores, and stiffens from the tip \
as it closes in on the target. Grey segments have no stiffness value.";

const BAR_WIDTH: u32 = 120;
const NO_VALUE: RGBColor = RGBColor(170, 170, 170);

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    svg_figure((1160, 540), |root| {
        let (panels, bar) = root.split_horizontally(1160 - BAR_WIDTH);
        let (left, right) = panels.split_horizontally((1160 - BAR_WIDTH) / 2);
        let snaps: Vec<_> = input
            .arm_snapshots
            .iter()
            .filter(|s| snapshot_is_drawable(s))
            .collect();
        let values: Vec<f64> = snaps
            .iter()
            .flat_map(|s| s.stiffness.iter().copied())
            .collect();
        let scale = ColorScale::linear(&values);
        let has_values = finite_range(&values).is_some();
        let all: Vec<[f64; 3]> = snaps
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .collect();
        for (area, proj, title) in [
            (&left, Projection::XY, "Top view (x-y)"),
            (&right, Projection::XZ, "Side view (x-z)"),
        ] {
            panel(area, &snaps, proj, title, &all, &scale)?;
        }
        if has_values {
            draw_colorbar(&bar, &scale, "kp_t_norm (1/s²)", (12 + 24, 12 + 40))?;
        }
        Ok(())
    })
}

fn panel(
    area: &Area<'_>,
    snaps: &[&crate::input::ArmSnapshot],
    proj: Projection,
    title: &str,
    all: &[[f64; 3]],
    scale: &ColorScale,
) -> Drawn {
    let title = if snaps.is_empty() {
        format!("{title}: no arm snapshot given")
    } else {
        title.to_string()
    };
    let mut chart = projection_chart(area, &title, proj, all)?;
    let (xb, yb) = chart_box(&chart);
    for snap in snaps {
        let segs = snap.points.windows(2).enumerate().map(|(k, w)| {
            let color = match (snap.stiffness.get(k), snap.stiffness.get(k + 1)) {
                (Some(a), Some(b)) if a.is_finite() && b.is_finite() => scale.color(0.5 * (a + b)),
                (Some(a), _) if a.is_finite() => scale.color(*a),
                _ => NO_VALUE,
            };
            PathElement::new(
                vec![
                    keep_near(proj.of(&w[0]), xb, yb),
                    keep_near(proj.of(&w[1]), xb, yb),
                ],
                color.stroke_width(4),
            )
        });
        chart.draw_series(segs)?;
        if let Some(base) = snap.points.first() {
            chart.draw_series(std::iter::once(Circle::new(
                proj.of(base),
                3,
                BLACK.filled(),
            )))?;
        }
        if let Some(tip) = snap.points.last() {
            let (x, y) = proj.of(tip);
            if inside((x, y), xb, yb) {
                chart.draw_series(std::iter::once(Text::new(
                    format!(" t={}", fmt_num(snap.t)),
                    (x, y),
                    (FONT, TICK),
                )))?;
            }
        }
    }
    Ok(())
}
