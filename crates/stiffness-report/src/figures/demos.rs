//! Figure 1: the demonstrations in Cartesian space (paper Fig. 1a, Fig. 4a right).

use plotters::prelude::*;

use super::space::{Projection, chart_box, projection_chart, views};
use crate::input::{DemoMarkers, ReportInput};
use crate::plot::{Area, Drawn, clip_runs, draw_legend, inside, palette, svg_figure};

/// Text under the figure.
pub(crate) fn caption(input: &ReportInput) -> String {
    let view = if views(&all_points(input)).len() == 1 {
        "Every recorded demonstration, in the plane of the motion (the recordings are planar, so \
only that plane is drawn)."
    } else {
        "Every recorded demonstration, seen from above (x-y) and from the side (x-z)."
    };
    format!("{view} {CAPTION_REST}")
}

const CAPTION_REST: &str = "Each demonstration has its own colour. The thick line is the path of the tip \
(the last marker) over the whole task; the thin lines are the arm itself (the markers joined \
from the base, black dot, to the tip) at five moments of the task. Where the paths fan out, \
the demonstrator varied the movement (exploration); where they bundle together, the task \
demanded precision. The method learns high stiffness exactly where the bundle is tight.";

/// How many arm shapes are drawn per demonstration.
const SHAPES: usize = 5;
/// At most this many demonstrations get a legend entry.
const LEGEND_MAX: usize = 10;

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    let all = all_points(input);
    let views = views(&all);
    let width = if views.len() == 1 { 760 } else { 1160 };
    svg_figure((width, 540), |root| {
        let areas = root.split_evenly((1, views.len()));
        for (k, ((proj, title), area)) in views.iter().zip(&areas).enumerate() {
            panel(area, input, *proj, title, &all, k == 0)?;
        }
        Ok(())
    })
}

fn all_points(input: &ReportInput) -> Vec<[f64; 3]> {
    input
        .demos
        .iter()
        .flat_map(|d| d.markers.iter().flatten().copied())
        .collect()
}

fn panel(
    area: &Area<'_>,
    input: &ReportInput,
    proj: Projection,
    title: &str,
    all: &[[f64; 3]],
    legend: bool,
) -> Drawn {
    let mut chart = projection_chart(area, title, proj, all)?;
    let (xb, yb) = chart_box(&chart);
    for (d, demo) in input.demos.iter().enumerate() {
        let color = palette(d);
        // Arm shapes at a few samples.
        for k in shape_samples(demo) {
            if let Some(sample) = demo.markers.get(k) {
                let runs = clip_runs(sample.iter().map(|p| proj.of(p)), xb, yb);
                chart.draw_series(
                    runs.into_iter()
                        .map(|r| PathElement::new(r, color.mix(0.55).stroke_width(1))),
                )?;
            }
        }
        // Tip path.
        let tip = demo
            .markers
            .iter()
            .zip(&demo.t)
            .map(|(s, t)| match s.last() {
                Some(p) if t.is_finite() => proj.of(p),
                _ => (f64::NAN, f64::NAN),
            });
        let runs = clip_runs(tip, xb, yb);
        let mut first = true;
        for run in runs {
            let series = chart.draw_series(std::iter::once(PathElement::new(
                run,
                color.stroke_width(2),
            )))?;
            if legend && first && d < LEGEND_MAX {
                series
                    .label(format!("demo {}", demo.id))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
            }
            first = false;
        }
    }
    // Base markers.
    let bases = input
        .demos
        .iter()
        .filter_map(|d| d.markers.first().and_then(|s| s.first()))
        .map(|p| proj.of(p))
        .filter(|p| inside(*p, xb, yb));
    chart.draw_series(bases.map(|p| Circle::new(p, 3, BLACK.filled())))?;
    if legend {
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}

/// Sample indices of the arm shapes drawn for `demo`: evenly spread, first and last included.
fn shape_samples(demo: &DemoMarkers) -> Vec<usize> {
    let n = demo.markers.len();
    if n == 0 {
        return Vec::new();
    }
    let mut v: Vec<usize> = (0..SHAPES)
        .map(|k| k * (n - 1) / (SHAPES - 1).max(1))
        .collect();
    v.dedup();
    v
}
