//! Figure: the stiffness of each joint variable (the diagonal of Kp) over time,
//! proximal and distal halves, both directions (paper Fig. 5, per variable).

use plotters::prelude::*;

use super::proximal::{SPLIT, half_mean_of};
use super::stiffness::{boundary_note, explore_line};
use crate::input::ReportInput;
use crate::plot::{
    Area, CAPTION as CAPTION_PX, Drawn, FONT, LABEL, TICK, draw_legend, keep_near, padded_range,
    palette, svg_figure, ticks,
};

/// Text under the figure.
pub(crate) fn caption(input: &ReportInput) -> String {
    let mut c = String::from(
        "The stiffness of each joint variable separately: the diagonal entries of Kp (how hard \
the controller pulls theta_x, theta_y, theta_z and dL back to their GMR mean, each on its own), \
averaged over the proximal half (s < 0.5, left) and the distal half (s ≥ 0.5, right) of the arm. \
Top row: the time-directed system, over t. Bottom row: the arm-index-directed system, at every t. \
One colour per joint variable. A diagonal entry does not depend on the units of its variable, so \
the lines compare directly. Where one bending angle stiffens while another softens, the norm of \
the figure before hides it; this figure shows it.",
    );
    if let Some(note) = boundary_note(input) {
        c.push(' ');
        c.push_str(&note);
    }
    c
}

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    svg_figure((1160, 720), |root| {
        let cells = root.split_evenly((2, 2));
        let unit_s = if input.kp_s_unit.trim().is_empty() {
            "unit not given".to_string()
        } else {
            input.kp_s_unit.clone()
        };
        let rows = [
            ("time-directed", &input.kp_t_diag, "1/s²".to_string()),
            ("arm-index-directed", &input.kp_s_diag, unit_s),
        ];
        for (r, (system, grids, unit)) in rows.iter().enumerate() {
            for (c, (half, keep)) in [
                (
                    "proximal (s < 0.5)",
                    &(|s: f64| s < SPLIT) as &dyn Fn(f64) -> bool,
                ),
                ("distal (s ≥ 0.5)", &|s: f64| s >= SPLIT),
            ]
            .into_iter()
            .enumerate()
            {
                let Some(area) = cells.get(2 * r + c) else {
                    continue;
                };
                let lines: Vec<(String, Vec<f64>)> = grids
                    .iter()
                    .zip(&input.joints)
                    .filter_map(|(g, j)| {
                        Some((j.name.clone(), half_mean_of(g, &input.grid_s, keep)?))
                    })
                    .collect();
                let title = if grids.is_empty() {
                    format!("{system}, {half}: not given")
                } else {
                    format!("{system}, {half}")
                };
                panel(
                    area,
                    input,
                    &title,
                    &format!("diagonal of Kp ({unit})"),
                    &lines,
                    r == 0 && c == 0,
                )?;
            }
        }
        Ok(())
    })
}

fn panel(
    area: &Area<'_>,
    input: &ReportInput,
    title: &str,
    ylabel: &str,
    lines: &[(String, Vec<f64>)],
    legend: bool,
) -> Drawn {
    let (t0, t1) = padded_range(&input.grid_t, 0.0);
    let (y0, y1) = padded_range(lines.iter().flat_map(|(_, v)| v), 0.06);
    let y0 = if y0 < 0.0 {
        y0.max(-0.02 * (y1 - y0))
    } else {
        y0
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, CAPTION_PX - 2))
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, y0..y1)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(220, 220, 220))
        .x_desc("t (normalised task time)")
        .y_desc(ylabel)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .x_label_formatter(&ticks((t0, t1), 10))
        .y_label_formatter(&ticks((y0, y1), 10))
        .draw()?;
    explore_line(&mut chart, input, RGBColor(90, 90, 90))?;
    let (xb, yb) = ((t0, t1), (y0, y1));
    for (k, (name, values)) in lines.iter().enumerate() {
        let color = palette(k);
        let pts: Vec<(f64, f64)> = input
            .grid_t
            .iter()
            .copied()
            .zip(values.iter().copied())
            .filter(|(_, v)| v.is_finite())
            .map(|p| keep_near(p, xb, yb))
            .collect();
        let series = chart.draw_series(LineSeries::new(pts, color.stroke_width(2)))?;
        if legend {
            series.label(name.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
            });
        }
    }
    if legend && !lines.is_empty() {
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    }
    Ok(())
}
