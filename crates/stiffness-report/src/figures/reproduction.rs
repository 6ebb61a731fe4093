//! Figure 7: the reproduction by the learned controller against the demonstrations
//! (paper Fig. 1c, Fig. 4a).

use plotters::prelude::*;

use super::space::{AXIS, Projection, chart_box, projection_chart};
use crate::input::ReportInput;
use crate::plot::{
    Area, Drawn, FONT, LABEL, TICK, clip_runs, fmt_num, inside, padded_range, palette, svg_figure,
};
use crate::validate::snapshot_is_drawable;

/// Text under the figure.
pub(crate) const CAPTION: &str = "The arm driven by the learned controller (eq. 5, from the mean \
initial shape) against the demonstrations. Left: the tip's path seen from above; thin coloured \
lines are the demonstrations, the thick black line is the reproduction. Right: the tip's x, y and \
z coordinates over normalised time. A good reproduction runs inside the bundle of demonstrations, \
close to their mean where they agree and free to cut corners where they vary.";

const REPRO: RGBColor = RGBColor(0, 0, 0);

/// Tip positions (t, point) of the reproduction's drawable snapshots,
/// in increasing time.
fn reproduction_tip(input: &ReportInput) -> Vec<(f64, [f64; 3])> {
    let mut tip: Vec<(f64, [f64; 3])> = input
        .reproduction
        .iter()
        .filter(|s| snapshot_is_drawable(s))
        .filter_map(|s| s.points.last().map(|p| (s.t, *p)))
        .collect();
    tip.sort_by(|a, b| a.0.total_cmp(&b.0));
    tip
}

/// Tip positions (t, point) of demo `d`, non-finite samples as NaN.
fn demo_tip(input: &ReportInput, d: usize) -> Vec<(f64, [f64; 3])> {
    input.demos.get(d).map_or_else(Vec::new, |demo| {
        demo.t
            .iter()
            .zip(&demo.markers)
            .map(|(&t, s)| (t, s.last().copied().unwrap_or([f64::NAN; 3])))
            .collect()
    })
}

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    let repro = reproduction_tip(input);
    let demos: Vec<Vec<(f64, [f64; 3])>> =
        (0..input.demos.len()).map(|d| demo_tip(input, d)).collect();
    svg_figure((1160, 600), |root| {
        let (left, right) = root.split_horizontally(560);
        let all: Vec<[f64; 3]> = demos
            .iter()
            .flatten()
            .chain(&repro)
            .map(|(_, p)| *p)
            .collect();
        let title = if repro.is_empty() {
            "Tip path (x-y): no reproduction given"
        } else {
            "Tip path (x-y)"
        };
        plan(&left, title, &all, &demos, &repro)?;
        let rows = right.split_evenly((3, 1));
        for (k, area) in rows.iter().enumerate() {
            coordinate(area, k, &demos, &repro)?;
        }
        Ok(())
    })
}

fn plan(
    area: &Area<'_>,
    title: &str,
    all: &[[f64; 3]],
    demos: &[Vec<(f64, [f64; 3])>],
    repro: &[(f64, [f64; 3])],
) -> Drawn {
    let proj = Projection::XY;
    let mut chart = projection_chart(area, title, proj, all)?;
    let (xb, yb) = chart_box(&chart);
    for (d, tip) in demos.iter().enumerate() {
        let runs = clip_runs(
            tip.iter().map(|(t, p)| {
                if t.is_finite() {
                    proj.of(p)
                } else {
                    (f64::NAN, 0.0)
                }
            }),
            xb,
            yb,
        );
        for (k, run) in runs.into_iter().enumerate() {
            let s =
                chart.draw_series(std::iter::once(PathElement::new(run, palette(d).mix(0.7))))?;
            if d == 0 && k == 0 {
                s.label("demonstrations").legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], palette(0).mix(0.7))
                });
            }
        }
    }
    let runs = clip_runs(repro.iter().map(|(_, p)| proj.of(p)), xb, yb);
    for (k, run) in runs.into_iter().enumerate() {
        let s = chart.draw_series(std::iter::once(PathElement::new(
            run,
            REPRO.stroke_width(3),
        )))?;
        if k == 0 {
            s.label("reproduction").legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], REPRO.stroke_width(3))
            });
        }
    }
    if let Some(end) = repro
        .last()
        .map(|(_, p)| proj.of(p))
        .filter(|p| inside(*p, xb, yb))
    {
        chart.draw_series(std::iter::once(Circle::new(end, 4, REPRO.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, TICK))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()?;
    Ok(())
}

/// Tip coordinate `k` (0 = x, 1 = y, 2 = z) over t.
fn coordinate(
    area: &Area<'_>,
    k: usize,
    demos: &[Vec<(f64, [f64; 3])>],
    repro: &[(f64, [f64; 3])],
) -> Drawn {
    let ts: Vec<f64> = demos
        .iter()
        .flatten()
        .chain(repro)
        .map(|(t, _)| *t)
        .collect();
    let vs: Vec<f64> = demos
        .iter()
        .flatten()
        .chain(repro)
        .map(|(_, p)| p[k])
        .collect();
    let (t0, t1) = padded_range(&ts, 0.0);
    let (y0, y1) = padded_range(&vs, 0.06);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(66)
        .build_cartesian_2d(t0..t1, y0..y1)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(220, 220, 220))
        .y_labels(5)
        .x_desc("t (normalised task time)")
        .y_desc(format!("tip {}", AXIS[k]))
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .x_label_formatter(&|v| fmt_num(*v))
        .y_label_formatter(&|v| fmt_num(*v))
        .draw()?;
    let xb = (t0, t1);
    let yb = (y0, y1);
    for (d, tip) in demos.iter().enumerate() {
        let runs = clip_runs(tip.iter().map(|(t, p)| (*t, p[k])), xb, yb);
        chart.draw_series(
            runs.into_iter()
                .map(|r| PathElement::new(r, palette(d).mix(0.7))),
        )?;
    }
    let runs = clip_runs(repro.iter().map(|(t, p)| (*t, p[k])), xb, yb);
    chart.draw_series(
        runs.into_iter()
            .map(|r| PathElement::new(r, REPRO.stroke_width(3))),
    )?;
    Ok(())
}
