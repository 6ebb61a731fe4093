//! Figure 6: proximal vs distal stiffness over time (paper Fig. 5).

use plotters::prelude::*;

use super::stiffness::explore_line;
use crate::input::ReportInput;
use crate::plot::{
    CAPTION as CAPTION_PX, Drawn, FONT, LABEL, TICK, keep_near, padded_range, palette, svg_figure,
    ticks,
};

/// Text under the figure.
pub(crate) fn caption(input: &ReportInput) -> String {
    let mut c =
        "The stiffness of the proximal half of the arm (s < 0.5, near the base) and of the \
distal half (s ≥ 0.5, near the tip) over the task: the mean of kp_t_norm over the grid points of \
each half at every t (seconds on the top axis). In the paper's reaching task both halves are \
compliant during the exploration, where the demonstrations vary, and stiffen towards the end, \
where every demonstration goes straight to the same target. The norm hides which joint variable \
stiffens: the next figure shows each one."
            .to_string();
    if let Some(note) = super::stiffness::boundary_note(input) {
        c.push(' ');
        c.push_str(&note);
    }
    c
}

/// Split point between the proximal and the distal half of the arm.
pub(crate) const SPLIT: f64 = 0.5;

/// Mean of kp_t_norm over the s columns selected by `keep`, per t; `None` if no
/// column is selected.
pub(crate) fn half_mean(input: &ReportInput, keep: impl Fn(f64) -> bool) -> Option<Vec<f64>> {
    half_mean_of(&input.kp_t_norm, &input.grid_s, keep)
}

/// Mean of `grid` over the s columns selected by `keep`, per t, over its finite
/// values (NaN where a row has none); `None` if no column is selected.
pub(crate) fn half_mean_of(
    grid: &ts_grid::Grid<f64>,
    grid_s: &[f64],
    keep: impl Fn(f64) -> bool,
) -> Option<Vec<f64>> {
    let cols: Vec<usize> = (0..grid_s.len())
        .filter(|&j| grid_s.get(j).is_some_and(|&s| keep(s)))
        .collect();
    if cols.is_empty() {
        return None;
    }
    Some(
        (0..grid.nt())
            .map(|i| {
                let v: Vec<f64> = cols
                    .iter()
                    .filter_map(|&j| grid.get(i, j).copied())
                    .filter(|v| v.is_finite())
                    .collect();
                if v.is_empty() {
                    f64::NAN
                } else {
                    v.iter().sum::<f64>() / v.len() as f64
                }
            })
            .collect(),
    )
}

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    let proximal = half_mean(input, |s| s < SPLIT);
    let distal = half_mean(input, |s| s >= SPLIT);
    svg_figure((900, 440), |root| {
        let (t0, t1) = padded_range(&input.grid_t, 0.0);
        let (y0, y1) = padded_range(
            proximal.iter().flatten().chain(distal.iter().flatten()),
            0.06,
        );
        let y0 = if y0 < 0.0 {
            y0.max(-0.02 * (y1 - y0))
        } else {
            y0
        };
        let mut title = "Proximal vs distal stiffness".to_string();
        for (name, v) in [("proximal", &proximal), ("distal", &distal)] {
            if v.is_none() {
                title.push_str(&format!(" (no {name} grid point)"));
            }
        }
        let chart = ChartBuilder::on(root)
            .caption(&title, (FONT, CAPTION_PX))
            .margin(12)
            .x_label_area_size(40)
            .top_x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1, y0..y1)?;
        let d = input.duration_s;
        let mut chart = chart.set_secondary_coord(t0 * d..t1 * d, y0..y1);
        chart
            .configure_mesh()
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(220, 220, 220))
            .x_desc("t (normalised task time)")
            .y_desc("mean kp_t_norm (1/s²)")
            .label_style((FONT, TICK))
            .axis_desc_style((FONT, LABEL))
            .x_label_formatter(&ticks((t0, t1), 10))
            .y_label_formatter(&ticks((y0, y1), 10))
            .draw()?;
        chart
            .configure_secondary_axes()
            .x_desc("time (s)")
            .label_style((FONT, TICK))
            .axis_desc_style((FONT, LABEL))
            .x_label_formatter(&ticks((t0 * d, t1 * d), 10))
            .draw()?;
        explore_line(&mut chart, input.explore_end, RGBColor(90, 90, 90))?;
        let lines = [
            ("proximal (s < 0.5)", &proximal, palette(0)),
            ("distal (s ≥ 0.5)", &distal, palette(3)),
        ];
        for (label, values, color) in lines {
            if let Some(v) = values {
                let xr = chart.x_range();
                let yr = chart.y_range();
                let (xb, yb) = ((xr.start, xr.end), (yr.start, yr.end));
                let pts: Vec<(f64, f64)> = input
                    .grid_t
                    .iter()
                    .copied()
                    .zip(v.iter().copied())
                    .map(|p| keep_near(p, xb, yb))
                    .collect();
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(3)))?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                    });
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FONT, LABEL))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_means_average_the_right_columns() {
        let mut input = ReportInput::example(3, 4, 2);
        // s = 0, 1/3 | 2/3, 1; make kp = 10 * j + i.
        input.kp_t_norm = ts_grid::Grid::from_fn(3, 4, |i, j| (10 * j + i) as f64);
        let p = half_mean(&input, |s| s < SPLIT).expect("proximal columns");
        let d = half_mean(&input, |s| s >= SPLIT).expect("distal columns");
        assert_eq!(p, vec![5.0, 6.0, 7.0]);
        assert_eq!(d, vec![25.0, 26.0, 27.0]);
        assert!(half_mean(&input, |s| s > 2.0).is_none());
    }
}
