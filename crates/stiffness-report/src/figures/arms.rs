//! Figure: mean arm configurations at the phases of the task, each segment
//! coloured by its stiffness (paper Fig. 4c), as small multiples.

use plotters::prelude::*;

use super::phase::phase_name;
use super::space::{Projection, chart_box, projection_chart, views};
use crate::colormap::{ColorScale, finite_range};
use crate::input::{ArmSnapshot, ReportInput};
use crate::plot::{Area, Drawn, draw_colorbar, fmt_num, keep_near, svg_figure};
use crate::validate::snapshot_is_drawable;

/// Text under the figure.
pub(crate) fn caption(input: &ReportInput) -> String {
    let mut c =
        "The mean shape of the arm (from the GMR mean) at moments chosen to show the phases \
of the task, one panel each (the panel's title names the phase and the normalised time t). The \
other moments are drawn faint grey for reference. Each segment of the highlighted arm is coloured \
by the stiffness learned for that part of the arm at that moment (kp_t_norm, one colour bar for \
all panels): bright segments are stiff, dark ones compliant. In the reaching task the arm is \
compliant while the demonstrator explores and stiffens, from the tip, as it closes in on the \
target and holds it."
            .to_string();
    if let Some(note) = super::stiffness::boundary_note(input) {
        c.push(' ');
        c.push_str(&note);
    }
    c.push_str(" Grey segments have no stiffness value.");
    c
}

const BAR_WIDTH: u32 = 120;
/// Width of one panel.
const PANEL_W: u32 = 300;
/// Height of one panel.
const PANEL_H: u32 = 330;
/// At most this many snapshots are drawn (in time order).
const MAX_PANELS: usize = 6;
const NO_VALUE: RGBColor = RGBColor(170, 170, 170);
const CONTEXT: RGBColor = RGBColor(200, 200, 200);

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    let mut snaps: Vec<&ArmSnapshot> = input
        .arm_snapshots
        .iter()
        .filter(|s| snapshot_is_drawable(s))
        .collect();
    snaps.sort_by(|a, b| a.t.total_cmp(&b.t));
    snaps.truncate(MAX_PANELS);
    let all: Vec<[f64; 3]> = snaps
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .collect();
    let views = views(&all);
    let cols = snaps.len().max(1) as u32;
    let rows = views.len() as u32;
    let size = (PANEL_W * cols + BAR_WIDTH, PANEL_H * rows);
    svg_figure(size, |root| {
        let (panels, bar) = root.split_horizontally(PANEL_W * cols);
        let values: Vec<f64> = snaps
            .iter()
            .flat_map(|s| s.stiffness.iter().copied())
            .collect();
        let scale = ColorScale::linear(&values);
        let areas = panels.split_evenly((rows as usize, cols as usize));
        for (r, (proj, _)) in views.iter().enumerate() {
            if snaps.is_empty() {
                if let Some(area) = areas.get(r) {
                    projection_chart(area, "no arm snapshot given", *proj, &all)?;
                }
                continue;
            }
            for (c, snap) in snaps.iter().enumerate() {
                if let Some(area) = areas.get(r * cols as usize + c) {
                    let mut title = format!(
                        "{}, t = {}",
                        phase_name(snap.t, input.explore_end),
                        fmt_num(snap.t)
                    );
                    if rows > 1 {
                        title.push_str(&format!(" ({})", proj.name()));
                    }
                    panel(area, &title, snap, &snaps, *proj, &all, &scale)?;
                }
            }
        }
        if finite_range(&values).is_some() {
            draw_colorbar(&bar, &scale, "kp_t_norm (1/s²)", (12 + 24, 12 + 40))?;
        }
        Ok(())
    })
}

fn panel(
    area: &Area<'_>,
    title: &str,
    snap: &ArmSnapshot,
    snaps: &[&ArmSnapshot],
    proj: Projection,
    all: &[[f64; 3]],
    scale: &ColorScale,
) -> Drawn {
    let mut chart = projection_chart(area, title, proj, all)?;
    let (xb, yb) = chart_box(&chart);
    let line = |pts: &[[f64; 3]]| -> Vec<(f64, f64)> {
        pts.iter().map(|p| keep_near(proj.of(p), xb, yb)).collect()
    };
    for other in snaps.iter().filter(|o| o.t != snap.t) {
        chart.draw_series(std::iter::once(PathElement::new(
            line(&other.points),
            CONTEXT.stroke_width(1),
        )))?;
    }
    let segs = snap.points.windows(2).enumerate().map(|(k, w)| {
        let color = match (snap.stiffness.get(k), snap.stiffness.get(k + 1)) {
            (Some(a), Some(b)) if a.is_finite() && b.is_finite() => scale.color(0.5 * (a + b)),
            (Some(a), _) if a.is_finite() => scale.color(*a),
            _ => NO_VALUE,
        };
        PathElement::new(line(w), color.stroke_width(5))
    });
    chart.draw_series(segs)?;
    if let Some(base) = snap.points.first() {
        chart.draw_series(std::iter::once(Circle::new(
            keep_near(proj.of(base), xb, yb),
            3,
            BLACK.filled(),
        )))?;
    }
    Ok(())
}
