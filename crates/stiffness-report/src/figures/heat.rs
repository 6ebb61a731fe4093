//! A heat map over the (t, s) grid with its colour bar, shared by the figures of
//! joint-variable surfaces and stiffness maps.

use ts_grid::Grid;

use plotters::prelude::*;

use crate::colormap::ColorScale;
use crate::plot::{
    Area, CAPTION, Drawn, FONT, LABEL, TICK, Xy, cell_edges, draw_colorbar, draw_heatmap, ticks,
};

/// Width of the colour bar's column, pixels.
const BAR_WIDTH: u32 = 118;
const MARGIN: u32 = 10;
const X_LABEL_AREA: u32 = 40;
const TOP_LABEL_AREA: u32 = 40;
const Y_LABEL_AREA: u32 = 56;
/// Height the caption takes (text and padding, as plotters lays it out).
const CAPTION_HEIGHT: u32 = CAPTION * 100 / 124 + 10;

/// What one heat-map panel shows.
pub(crate) struct HeatSpec<'s> {
    /// Caption above the panel.
    pub title: &'s str,
    /// The values over (t, s).
    pub values: &'s Grid<f64>,
    /// The colour scale.
    pub scale: ColorScale,
    /// Description of the colour bar (quantity and unit).
    pub bar_label: &'s str,
    /// Also label the t axis in seconds (at the top), given the task duration.
    pub seconds: Option<f64>,
}

/// Draw a heat map of `spec.values` over the grid `(grid_t, grid_s)` with its
/// colour bar in `area`, then let `extra` draw on top of it in (t, s)
/// coordinates.
pub(crate) fn heatmap_panel(
    area: &Area<'_>,
    (grid_t, grid_s): (&[f64], &[f64]),
    spec: &HeatSpec<'_>,
    extra: impl FnOnce(&mut ChartContext<'_, SVGBackend<'_>, Xy>) -> Drawn,
) -> Drawn {
    let (w, _) = area.dim_in_pixel();
    let (map_area, bar_area) = area.split_horizontally(w.saturating_sub(BAR_WIDTH));
    let te = cell_edges(grid_t);
    let se = cell_edges(grid_s);
    let (t0, t1) = (
        te.first().copied().unwrap_or(0.0),
        te.last().copied().unwrap_or(1.0),
    );
    let (s0, s1) = (
        se.first().copied().unwrap_or(0.0),
        se.last().copied().unwrap_or(1.0),
    );
    let top_area = if spec.seconds.is_some() {
        TOP_LABEL_AREA
    } else {
        0
    };
    let chart = ChartBuilder::on(&map_area)
        .caption(spec.title, (FONT, CAPTION))
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .top_x_label_area_size(top_area)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(t0..t1, s0..s1)?;
    let draw_map = |chart: &mut ChartContext<'_, SVGBackend<'_>, Xy>| -> Drawn {
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("t (normalised task time)")
            .y_desc("s (0 = base, 1 = tip)")
            .label_style((FONT, TICK))
            .axis_desc_style((FONT, LABEL))
            .x_label_formatter(&ticks((t0, t1), 10))
            .y_label_formatter(&ticks((s0, s1), 10))
            .draw()?;
        draw_heatmap(chart, &te, &se, spec.values, &spec.scale)
    };
    if let Some(duration) = spec.seconds {
        // The secondary coordinate takes over the top label area, so the primary
        // mesh is drawn after it is set (or it would label the top axis too).
        let mut dual = chart.set_secondary_coord(t0 * duration..t1 * duration, s0..s1);
        draw_map(&mut dual)?;
        extra(&mut dual)?;
        dual.configure_secondary_axes()
            .x_desc("time (s)")
            .label_style((FONT, TICK))
            .axis_desc_style((FONT, LABEL))
            .x_label_formatter(&ticks((t0 * duration, t1 * duration), 10))
            .draw()?;
    } else {
        let mut chart = chart;
        draw_map(&mut chart)?;
        extra(&mut chart)?;
    }
    draw_colorbar(
        &bar_area,
        &spec.scale,
        spec.bar_label,
        (MARGIN + CAPTION_HEIGHT + top_area, MARGIN + X_LABEL_AREA),
    )
}
