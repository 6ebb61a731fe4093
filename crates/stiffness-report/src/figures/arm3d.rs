//! Figure: the arm in 3-D at a few instants with its local frames, the
//! demonstrations faint behind (paper Fig. 2, Fig. 4a/b); for planar recordings
//! the plane of the motion only.

use plotters::prelude::*;

use super::phase::phase_name;
use super::space::{Projection, chart_box, flat_axis, projection_chart, views};
use crate::input::{ArmSnapshot, ReportInput};
use crate::plot::{
    Area, Drawn, FONT, TICK, draw_legend, fmt_num, keep_near, padded_range, palette, svg_figure,
    ticks,
};
use crate::validate::snapshot_is_drawable;

/// Text under the figure.
pub(crate) fn caption(input: &ReportInput) -> String {
    let planar = is_planar(input);
    let view = if planar {
        "The recordings lie in one plane, so the arm is drawn in that plane (a 3-D view would only \
add a flat axis)."
    } else {
        "A 3-D view (z up) with equal scale on every axis."
    };
    format!(
        "The mean arm shape (from the GMR mean) at the moments of the next figures, one colour \
each (legend), over the demonstrations drawn faint grey (their tip paths and a few of their \
shapes). {view} The short lines along each arm are its local frames at every fourth link end and at the tip: red = the \
frame's x axis (along the arm), green = y, blue = z; their turning along the arm is what the three \
angles theta_x (torsion), theta_y and theta_z (bending) describe."
    )
}

fn is_planar(input: &ReportInput) -> bool {
    flat_axis(&demo_points(input)).is_some()
}

fn demo_points(input: &ReportInput) -> Vec<[f64; 3]> {
    input
        .demos
        .iter()
        .flat_map(|d| d.markers.iter().flatten().copied())
        .filter(|p| p.iter().all(|v| v.is_finite()))
        .collect()
}

const FAINT: RGBColor = RGBColor(205, 205, 205);
const AXES: [RGBColor; 3] = [
    RGBColor(220, 40, 40),
    RGBColor(30, 160, 60),
    RGBColor(40, 80, 220),
];
/// Shapes drawn per demonstration.
const DEMO_SHAPES: usize = 4;
/// A frame is drawn at every this many points along the arm (and at the tip).
const FRAME_EVERY: usize = 4;

/// Whether the frame at point `k` of `n` is drawn.
fn frame_drawn(k: usize, n: usize) -> bool {
    k.is_multiple_of(FRAME_EVERY) || k + 1 == n
}

fn snapshots(input: &ReportInput) -> Vec<&ArmSnapshot> {
    let mut s: Vec<&ArmSnapshot> = input
        .arm_snapshots
        .iter()
        .filter(|s| snapshot_is_drawable(s))
        .collect();
    s.sort_by(|a, b| a.t.total_cmp(&b.t));
    s
}

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    let mut all = demo_points(input);
    let snaps = snapshots(input);
    all.extend(snaps.iter().flat_map(|s| s.points.iter().copied()));
    svg_figure((1000, 720), |root| {
        if is_planar(input) {
            let (proj, view) = views(&all)
                .first()
                .copied()
                .unwrap_or((Projection::XY, "x-y"));
            plane(root, input, &snaps, proj, view, &all)
        } else {
            space(root, input, &snaps, &all)
        }
    })
}

/// The frame's axis `a` (a column of the rotation) at point `k`, if given.
fn frame_axis(snap: &ArmSnapshot, k: usize, a: usize) -> Option<[f64; 3]> {
    snap.frames.get(k).map(|r| [r[0][a], r[1][a], r[2][a]])
}

/// Length of a drawn frame axis: a fraction of the scene's size.
fn axis_length(all: &[[f64; 3]]) -> f64 {
    let span = (0..3)
        .map(|c| {
            let v: Vec<f64> = all.iter().map(|p| p[c]).collect();
            let (lo, hi) = padded_range(&v, 0.0);
            hi - lo
        })
        .fold(0.0, f64::max);
    0.05 * if span > 0.0 { span } else { 1.0 }
}

fn label(snap: &ArmSnapshot, input: &ReportInput) -> String {
    format!(
        "t = {} ({})",
        fmt_num(snap.t),
        phase_name(snap.t, input.explore_end)
    )
}

fn space(root: &Area<'_>, input: &ReportInput, snaps: &[&ArmSnapshot], all: &[[f64; 3]]) -> Drawn {
    // Equal scale: a cube around the centre of the points (ranges clamped to
    // finite, moderate magnitudes by `padded_range`).
    let range = |c: usize| {
        let v: Vec<f64> = all.iter().map(|p| p[c]).collect();
        padded_range(&v, 0.0)
    };
    let ranges = [range(0), range(1), range(2)];
    let half = ranges
        .iter()
        .map(|(lo, hi)| hi - lo)
        .fold(0.0, f64::max)
        .max(1e-6)
        * 0.55;
    let mid = ranges.map(|(lo, hi)| 0.5 * (lo + hi));
    let r = |c: usize| (mid[c] - half)..(mid[c] + half);
    // Plotters' 3-D y axis is vertical: (x, z, y) so that z is up.
    let to = |p: &[f64; 3]| (p[0], p[2], p[1]);
    let clamp =
        |p: [f64; 3]| [0, 1, 2].map(|c| p[c].clamp(mid[c] - 3.0 * half, mid[c] + 3.0 * half));
    let mut chart = ChartBuilder::on(root)
        .caption("The arm in 3-D with its frames (metres, z up)", (FONT, 17))
        .margin(20)
        .build_cartesian_3d(r(0), r(2), r(1))?;
    chart.with_projection(|mut pb| {
        pb.yaw = 0.75;
        pb.pitch = 0.45;
        pb.scale = 0.8;
        pb.into_matrix()
    });
    // Each tick names its axis (plotters puts the 3-D labels on whichever
    // edges face the viewer, so a separate axis title would float).
    let (tx, ty, tz) = (
        ticks((mid[0] - half, mid[0] + half), 5),
        ticks((mid[1] - half, mid[1] + half), 5),
        ticks((mid[2] - half, mid[2] + half), 5),
    );
    let fx = |v: &f64| format!("x {}", tx(v));
    let fy = |v: &f64| format!("y {}", ty(v));
    let fz = |v: &f64| format!("z {}", tz(v));
    chart
        .configure_axes()
        .light_grid_style(RGBColor(235, 235, 235))
        .max_light_lines(2)
        .label_style((FONT, TICK))
        .x_labels(5)
        .y_labels(5)
        .z_labels(5)
        .x_formatter(&fx)
        .y_formatter(&fz)
        .z_formatter(&fy)
        .draw()?;
    for demo in &input.demos {
        let tip = demo
            .markers
            .iter()
            .filter_map(|s| s.last())
            .filter(|p| p.iter().all(|v| v.is_finite()))
            .map(|p| to(&clamp(*p)));
        chart.draw_series(std::iter::once(PathElement::new(
            tip.collect::<Vec<_>>(),
            FAINT,
        )))?;
        let n = demo.markers.len();
        for k in 0..DEMO_SHAPES {
            let Some(sample) = demo
                .markers
                .get(k * n.saturating_sub(1) / (DEMO_SHAPES - 1))
            else {
                continue;
            };
            let pts: Vec<_> = sample
                .iter()
                .filter(|p| p.iter().all(|v| v.is_finite()))
                .map(|p| to(&clamp(*p)))
                .collect();
            chart.draw_series(std::iter::once(PathElement::new(pts, FAINT.mix(0.8))))?;
        }
    }
    let len = axis_length(all);
    for (i, snap) in snaps.iter().enumerate() {
        let color = palette(i);
        let pts: Vec<_> = snap.points.iter().map(|p| to(&clamp(*p))).collect();
        chart
            .draw_series(std::iter::once(PathElement::new(
                pts,
                color.stroke_width(3),
            )))?
            .label(label(snap, input))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
            });
        let n = snap.points.len();
        for (k, p) in snap
            .points
            .iter()
            .enumerate()
            .filter(|(k, _)| frame_drawn(*k, n))
        {
            for (a, axis_color) in AXES.iter().enumerate() {
                if let Some(d) = frame_axis(snap, k, a) {
                    let q = [0, 1, 2].map(|c| p[c] + len * d[c]);
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![to(&clamp(*p)), to(&clamp(q))],
                        axis_color.stroke_width(1),
                    )))?;
                }
            }
        }
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

fn plane(
    root: &Area<'_>,
    input: &ReportInput,
    snaps: &[&ArmSnapshot],
    proj: Projection,
    view: &str,
    all: &[[f64; 3]],
) -> Drawn {
    let title = format!("The arm with its frames, {}", view.to_lowercase());
    let mut chart = projection_chart(root, &title, proj, all)?;
    let (xb, yb) = chart_box(&chart);
    let at = |p: &[f64; 3]| keep_near(proj.of(p), xb, yb);
    for demo in &input.demos {
        let tip: Vec<_> = demo
            .markers
            .iter()
            .filter_map(|s| s.last())
            .filter(|p| p.iter().all(|v| v.is_finite()))
            .map(at)
            .collect();
        chart.draw_series(std::iter::once(PathElement::new(tip, FAINT)))?;
        let n = demo.markers.len();
        for k in 0..DEMO_SHAPES {
            if let Some(sample) = demo
                .markers
                .get(k * n.saturating_sub(1) / (DEMO_SHAPES - 1))
            {
                let pts: Vec<_> = sample
                    .iter()
                    .filter(|p| p.iter().all(|v| v.is_finite()))
                    .map(at)
                    .collect();
                chart.draw_series(std::iter::once(PathElement::new(pts, FAINT.mix(0.8))))?;
            }
        }
    }
    let len = axis_length(all);
    for (i, snap) in snaps.iter().enumerate() {
        let color = palette(i);
        let pts: Vec<_> = snap.points.iter().map(at).collect();
        chart
            .draw_series(std::iter::once(PathElement::new(
                pts,
                color.stroke_width(3),
            )))?
            .label(label(snap, input))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
            });
        let n = snap.points.len();
        for (k, p) in snap
            .points
            .iter()
            .enumerate()
            .filter(|(k, _)| frame_drawn(*k, n))
        {
            for (a, axis_color) in AXES.iter().enumerate() {
                if let Some(d) = frame_axis(snap, k, a) {
                    let q = [0, 1, 2].map(|c| p[c] + len * d[c]);
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![at(p), at(&q)],
                        axis_color.stroke_width(1),
                    )))?;
                }
            }
        }
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}
