//! Charts in Cartesian space (projections of 3-D points), shared by the figures
//! of demonstrations, arm configurations and the reproduction.

use plotters::prelude::*;

use crate::plot::{Area, CAPTION, Drawn, FONT, LABEL, TICK, Xy, equal_aspect, padded_range, ticks};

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

    /// Front view (y-z).
    pub(crate) const YZ: Self = Self { h: 1, v: 2 };

    /// The view's name, e.g. "x-y".
    pub(crate) fn name(self) -> String {
        const N: [&str; 3] = ["x", "y", "z"];
        format!("{}-{}", N[self.h % 3], N[self.v % 3])
    }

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
        .x_label_formatter(&ticks(xr, 10))
        .y_label_formatter(&ticks(yr, 10))
        .draw()?;
    Ok(chart)
}

/// The ranges of a chart, for clipping.
pub(crate) fn chart_box(chart: &ChartContext<'_, SVGBackend<'_>, Xy>) -> ((f64, f64), (f64, f64)) {
    let xr = chart.x_range();
    let yr = chart.y_range();
    ((xr.start, xr.end), (yr.start, yr.end))
}

/// Below this ratio of a coordinate's spread to the largest spread the points are
/// taken to lie in the plane of the other two (noise of a planar recording).
const FLAT_RATIO: f64 = 0.05;

/// The views that show `points`: the plane of the motion alone when one coordinate
/// is (nearly) constant, otherwise the top (x-y) and side (x-z) views.
pub(crate) fn views(points: &[[f64; 3]]) -> Vec<(Projection, &'static str)> {
    match flat_axis(points) {
        Some(2) => vec![(Projection::XY, "In the plane of the motion (x-y)")],
        Some(1) => vec![(Projection::XZ, "In the plane of the motion (x-z)")],
        Some(_) => vec![(Projection::YZ, "In the plane of the motion (y-z)")],
        None => vec![
            (Projection::XY, "Top view (x-y)"),
            (Projection::XZ, "Side view (x-z)"),
        ],
    }
}

/// The coordinate along which the finite points barely spread, if there is one.
pub(crate) fn flat_axis(points: &[[f64; 3]]) -> Option<usize> {
    let spread: Vec<f64> = (0..3)
        .map(|k| {
            let v: Vec<f64> = points
                .iter()
                .map(|p| p[k])
                .filter(|v| v.is_finite())
                .collect();
            let n = v.len().max(1) as f64;
            let mean = v.iter().sum::<f64>() / n;
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt()
        })
        .collect();
    let top = spread.iter().copied().fold(0.0, f64::max);
    if top <= 0.0 {
        return None;
    }
    let flat: Vec<usize> = (0..3).filter(|&k| spread[k] < FLAT_RATIO * top).collect();
    match flat.as_slice() {
        [k] => Some(*k),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar_points_get_one_view() {
        let planar: Vec<[f64; 3]> = (0..50)
            .map(|k| {
                let a = f64::from(k) * 0.1;
                [a.cos(), a.sin(), 1e-3 * (7.0 * a).sin()]
            })
            .collect();
        assert_eq!(flat_axis(&planar), Some(2));
        assert_eq!(views(&planar).len(), 1);
        let spatial: Vec<[f64; 3]> = planar.iter().map(|p| [p[0], p[1], 0.5 * p[0]]).collect();
        assert_eq!(flat_axis(&spatial), None);
        assert_eq!(views(&spatial).len(), 2);
        let side: Vec<[f64; 3]> = planar.iter().map(|p| [p[0], p[2], p[1]]).collect();
        assert_eq!(views(&side)[0].0.v, 2);
        assert_eq!(views(&side)[0].0.h, 0);
    }
}
