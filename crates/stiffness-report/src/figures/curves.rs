//! A panel of curves over normalised task time t (solid or dashed, one
//! colour each), shared by the per-variable stiffness figure of the report
//! and the overlaid curves of the compare page.

use plotters::prelude::*;

use super::stiffness::explore_line;
use crate::plot::{Area, Drawn, FONT, LABEL, TICK, draw_legend, keep_near, padded_range, ticks};

/// One curve: values at the panel's t values.
pub(crate) struct Curve<'c> {
    /// Legend text (`None`: not in the legend).
    pub label: Option<String>,
    /// One value per t (non-finite values are left out).
    pub values: &'c [f64],
    /// Line colour.
    pub color: RGBColor,
    /// Dashed instead of solid.
    pub dashed: bool,
}

/// A legend entry without a curve of its own (e.g. "dashed: run B").
pub(crate) struct LegendKey {
    /// Legend text.
    pub label: String,
    /// Line colour.
    pub color: RGBColor,
    /// Dashed instead of solid.
    pub dashed: bool,
}

/// What one panel shows.
pub(crate) struct CurvesPanel<'c> {
    /// Caption above the panel.
    pub title: &'c str,
    /// Caption font size (px).
    pub title_size: u32,
    /// Description of the y axis.
    pub y_desc: &'c str,
    /// The t values shared by the curves.
    pub grid_t: &'c [f64],
    /// Ends of exploration to mark with a dashed vertical line.
    pub explore_ends: Vec<f64>,
    /// The curves, drawn in order.
    pub curves: Vec<Curve<'c>>,
    /// Legend entries drawn after the curves' own.
    pub keys: Vec<LegendKey>,
    /// Where the legend goes (`None`: no legend).
    pub legend: Option<SeriesLabelPosition>,
}

/// Line width of a curve, pixels.
const WIDTH: u32 = 2;
/// Dash and gap of a dashed curve, pixels.
const DASH: (u32, u32) = (7, 4);

/// Draw the panel in `area`.
pub(crate) fn curves_panel(area: &Area<'_>, spec: &CurvesPanel<'_>) -> Drawn {
    let (t0, t1) = padded_range(spec.grid_t, 0.0);
    let (y0, y1) = padded_range(spec.curves.iter().flat_map(|c| c.values), 0.06);
    // A curve that stays at or above zero gets its axis from just below zero.
    let y0 = if y0 < 0.0 {
        y0.max(-0.02 * (y1 - y0))
    } else {
        y0
    };
    let mut chart = ChartBuilder::on(area)
        .caption(spec.title, (FONT, spec.title_size))
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, y0..y1)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(220, 220, 220))
        .x_desc("t (normalised task time)")
        .y_desc(spec.y_desc)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .x_label_formatter(&ticks((t0, t1), 10))
        .y_label_formatter(&ticks((y0, y1), 10))
        .draw()?;
    for &e in &spec.explore_ends {
        explore_line(&mut chart, Some(e), RGBColor(90, 90, 90))?;
    }
    let (xb, yb) = ((t0, t1), (y0, y1));
    let mut labelled = false;
    for c in &spec.curves {
        let pts: Vec<(f64, f64)> = spec
            .grid_t
            .iter()
            .copied()
            .zip(c.values.iter().copied())
            .filter(|(_, v)| v.is_finite())
            .map(|p| keep_near(p, xb, yb))
            .collect();
        let style = c.color.stroke_width(WIDTH);
        let series = if c.dashed {
            chart.draw_series(DashedLineSeries::new(pts, DASH.0, DASH.1, style))?
        } else {
            chart.draw_series(LineSeries::new(pts, style))?
        };
        if let Some(label) = &c.label {
            labelled = true;
            legend_entry(series.label(label.as_str()), c.color, c.dashed);
        }
    }
    for k in &spec.keys {
        labelled = true;
        let series = chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
            .label(k.label.as_str());
        legend_entry(series, k.color, k.dashed);
    }
    if let Some(position) = spec.legend.clone().filter(|_| labelled) {
        draw_legend(&mut chart, position)?;
    }
    Ok(())
}

/// The legend's sample of a solid or dashed line for `series`.
fn legend_entry<'a, DB: DrawingBackend + 'a>(
    series: &mut plotters::chart::SeriesAnno<'a, DB>,
    color: RGBColor,
    dashed: bool,
) {
    let style = color.stroke_width(3);
    if dashed {
        series.legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (7, 0)], style)
                + PathElement::new(vec![(11, 0), (20, 0)], style)
        });
    } else {
        series.legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
}
