//! Figure: the stiffness of each joint variable (the diagonal of Kp) over time,
//! proximal and distal halves, both directions (paper Fig. 5, per variable).

use plotters::prelude::*;

use super::curves::{Curve, CurvesPanel, curves_panel};
use super::proximal::{SPLIT, half_mean_of};
use super::stiffness::boundary_note;
use crate::input::ReportInput;
use crate::plot::{Area, CAPTION as CAPTION_PX, Drawn, palette, svg_figure};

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
    let curves = lines
        .iter()
        .enumerate()
        .map(|(k, (name, values))| Curve {
            label: legend.then(|| name.clone()),
            values,
            color: palette(k),
            dashed: false,
        })
        .collect();
    curves_panel(
        area,
        &CurvesPanel {
            title,
            title_size: CAPTION_PX - 2,
            y_desc: ylabel,
            grid_t: &input.grid_t,
            explore_ends: input.explore_end.into_iter().collect(),
            curves,
            keys: Vec::new(),
            legend: legend.then_some(SeriesLabelPosition::UpperLeft),
        },
    )
}
