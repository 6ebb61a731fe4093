//! Charts in Cartesian space (projections of 3-D points), shared by the figures
//! of demonstrations, arm configurations and the reproduction.

use plotters::prelude::*;

use crate::plot::{
    Area, CAPTION, Drawn, FONT, LABEL, TICK, Xy, equal_aspect, fmt_num, padded_range,
};

/// Axis descriptions of x, y, z.
pub(crate) const AXIS: [&str; 3] = ["x (m)", "y (m)", "z (m)"];

/// A projection of 3-D points onto two of their coordinates.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Projection {
    /// Index of the horizontal coordinate.
    pub h: usize,
    /// Index of the vertical coordinate.
    pub v: usize,
}

impl Projection {
    /// Top view.
    pub(crate) const XY: Self = Self { h: 0, v: 1 };
    /// Side view.
    pub(crate) const XZ: Self = Self { h: 0, v: 2 };

    /// The projected point.
    pub(crate) fn of(self, p: &[f64; 3]) -> (f64, f64) {
        (p[self.h], p[self.v])
    }
}

const X_LABEL_AREA: u32 = 40;
const Y_LABEL_AREA: u32 = 62;
const MARGIN: u32 = 12;

/// A chart of `proj` over the finite points of `points`, with equal scale on both
/// axes (so arm shapes are not distorted).
pub(crate) fn projection_chart<'a, 'b>(
    area: &'a Area<'b>,
    title: &str,
    proj: Projection,
    points: &[[f64; 3]],
) -> Drawn<ChartContext<'a, SVGBackend<'b>, Xy>> {
    let hs: Vec<f64> = points.iter().map(|p| p[proj.h]).collect();
    let vs: Vec<f64> = points.iter().map(|p| p[proj.v]).collect();
    let (w, h) = area.dim_in_pixel();
    let px = (
        w.saturating_sub(Y_LABEL_AREA + 2 * MARGIN),
        h.saturating_sub(X_LABEL_AREA + 2 * MARGIN + CAPTION + 10),
    );
    let (xr, yr) = equal_aspect(padded_range(&hs, 0.06), padded_range(&vs, 0.06), px);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, CAPTION))
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_desc(AXIS[proj.h])
        .y_desc(AXIS[proj.v])
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .x_label_formatter(&|v| fmt_num(*v))
        .y_label_formatter(&|v| fmt_num(*v))
        .draw()?;
    Ok(chart)
}

/// The ranges of a chart, for clipping.
pub(crate) fn chart_box(chart: &ChartContext<'_, SVGBackend<'_>, Xy>) -> ((f64, f64), (f64, f64)) {
    let xr = chart.x_range();
    let yr = chart.y_range();
    ((xr.start, xr.end), (yr.start, yr.end))
}
