//! Drawing helpers shared by the figures: the SVG canvas, heat maps with colour
//! bars, axis ranges, line clipping and the categorical palette.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use ts_grid::Grid;

use crate::colormap::{ColorScale, LEVELS, finite_range, widen};

/// The figure's drawing area.
pub(crate) type Area<'b> = DrawingArea<SVGBackend<'b>, Shift>;
/// A plain f64 x f64 chart coordinate system.
pub(crate) type Xy = Cartesian2d<RangedCoordf64, RangedCoordf64>;

/// Font family of every text: resolved by the viewer (DejaVu Sans in the tests).
pub(crate) const FONT: &str = "sans-serif";
/// Caption font size (px).
pub(crate) const CAPTION: u32 = 17;
/// Axis description font size (px).
pub(crate) const LABEL: u32 = 14;
/// Tick label font size (px).
pub(crate) const TICK: u32 = 12;

/// A plotting-library error, turned into text (the figure name is added later).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DrawFailure(pub String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawFailure {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        Self(e.to_string())
    }
}

/// Result of a drawing step.
pub(crate) type Drawn<T = ()> = Result<T, DrawFailure>;

/// Draw one SVG figure of `size` pixels on a white background and return its text.
pub(crate) fn svg_figure(size: (u32, u32), draw: impl FnOnce(&Area<'_>) -> Drawn) -> Drawn<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    Ok(svg)
}

/// The categorical colour of series `i` (the ten "tab10" colours, cycled).
pub(crate) fn palette(i: usize) -> RGBColor {
    const TAB10: [(u8, u8, u8); 10] = [
        (0x1f, 0x77, 0xb4),
        (0xff, 0x7f, 0x0e),
        (0x2c, 0xa0, 0x2c),
        (0xd6, 0x27, 0x28),
        (0x94, 0x67, 0xbd),
        (0x8c, 0x56, 0x4b),
        (0xe3, 0x77, 0xc2),
        (0x7f, 0x7f, 0x7f),
        (0xbc, 0xbd, 0x22),
        (0x17, 0xbe, 0xcf),
    ];
    let (r, g, b) = TAB10[i % TAB10.len()];
    RGBColor(r, g, b)
}

/// Tick label text: three significant digits, scientific notation for very large or
/// small magnitudes. Magnitudes below 1e-12 (rounding noise of tick positions such
/// as -2.8e-17 for zero) print as 0.
pub(crate) fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if a < 1e-12 {
        "0".to_string()
    } else if !v.is_finite() {
        format!("{v}")
    } else if !(1e-4..1e5).contains(&a) {
        format!("{v:.2e}")
    } else {
        let digits = (2 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

/// One number format for every tick label of an axis: fixed decimals (as many as the
/// tick spacing needs) for moderate magnitudes, scientific notation with three
/// significant digits for every label when the axis reaches below 1e-3 or to 1e5
/// and above. So an axis never mixes `0.0006` with `5.00e-5`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum TickFormat {
    /// `decimals` digits after the point.
    Fixed(usize),
    /// `d.dde±x`; magnitudes below the value given (rounding noise of a tick
    /// at zero) print as 0.
    Scientific(f64),
}

impl TickFormat {
    /// The format of an axis over `(lo, hi)` with about `ticks` labels.
    pub(crate) fn for_range((lo, hi): (f64, f64), ticks: usize) -> Self {
        let big = lo.abs().max(hi.abs());
        let width = (hi - lo).abs();
        if !(big.is_finite() && width.is_finite()) || big == 0.0 {
            return Self::Fixed(0);
        }
        if !(1e-3..1e5).contains(&big) {
            return Self::Scientific(1e-9 * big);
        }
        let step = width / ticks.max(1) as f64;
        let decimals = if step > 0.0 {
            (-step.log10().floor()).clamp(0.0, 6.0) as usize
        } else {
            3
        };
        Self::Fixed(decimals)
    }

    /// The label of `v`.
    pub(crate) fn label(self, v: f64) -> String {
        match self {
            _ if !v.is_finite() => format!("{v}"),
            Self::Fixed(d) => {
                let s = format!("{v:.d$}");
                // "-0.00" is 0.
                if s.trim_start_matches('-')
                    .chars()
                    .all(|c| c == '0' || c == '.')
                {
                    s.trim_start_matches('-').to_string()
                } else {
                    s
                }
            }
            Self::Scientific(zero) if v.abs() <= zero => "0".to_string(),
            Self::Scientific(_) => format!("{v:.2e}"),
        }
    }
}

/// The tick-label formatter of an axis over `range` with about `n` labels (one
/// [`TickFormat`] for all of them).
pub(crate) fn ticks(range: (f64, f64), n: usize) -> impl Fn(&f64) -> String {
    let f = TickFormat::for_range(range, n);
    move |v| f.label(*v)
}

/// Cell boundaries around increasing grid values: midpoints between neighbours,
/// half a cell beyond the ends; a single value gets a cell of width 1 around it.
pub(crate) fn cell_edges(g: &[f64]) -> Vec<f64> {
    match g {
        [] => vec![0.0, 1.0],
        [v] => vec![v - 0.5, v + 0.5],
        _ => {
            let mut e = Vec::with_capacity(g.len() + 1);
            let first = g[0] - 0.5 * (g[1] - g[0]);
            e.push(first);
            e.extend(g.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            let n = g.len();
            e.push(g[n - 1] + 0.5 * (g[n - 1] - g[n - 2]));
            e
        }
    }
}

/// A finite, non-degenerate range around the finite values, padded by `pad` of its
/// width on each side; `None` values give [0, 1].
pub(crate) fn padded_range<'a>(values: impl IntoIterator<Item = &'a f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = finite_range(values).unwrap_or((0.0, 1.0));
    let (lo, hi) = widen(lo, hi);
    let w = hi - lo;
    (lo - pad * w, hi + pad * w)
}

/// Grow one of the two ranges so that one metre spans as many pixels on both axes
/// (`px` is the plotting area's approximate size).
pub(crate) fn equal_aspect(
    x: (f64, f64),
    y: (f64, f64),
    px: (u32, u32),
) -> ((f64, f64), (f64, f64)) {
    let (wx, wy) = (x.1 - x.0, y.1 - y.0);
    let (pw, ph) = (f64::from(px.0.max(1)), f64::from(px.1.max(1)));
    if wx / pw > wy / ph {
        let want = wx / pw * ph;
        let c = 0.5 * (y.0 + y.1);
        (x, (c - 0.5 * want, c + 0.5 * want))
    } else {
        let want = wy / ph * pw;
        let c = 0.5 * (x.0 + x.1);
        ((c - 0.5 * want, c + 0.5 * want), y)
    }
}

/// Pull a point that lies more than ten box widths outside the box (or is not
/// finite) back to that distance. Plotters overflows converting coordinates far
/// outside the chart to pixels; within ten widths nothing visible changes.
pub(crate) fn keep_near((px, py): (f64, f64), x: (f64, f64), y: (f64, f64)) -> (f64, f64) {
    let near = |v: f64, (lo, hi): (f64, f64)| {
        let w = 10.0 * (hi - lo);
        if v.is_nan() {
            lo
        } else {
            v.clamp(lo - w, hi + w)
        }
    };
    (near(px, x), near(py, y))
}

/// Whether a point lies inside the box.
pub(crate) fn inside((px, py): (f64, f64), x: (f64, f64), y: (f64, f64)) -> bool {
    px >= x.0 && px <= x.1 && py >= y.0 && py <= y.1
}

/// Split a polyline into runs of consecutive points that are finite and inside the
/// box (lines are not drawn outside the plotting area); runs of one point are dropped.
pub(crate) fn clip_runs(
    points: impl IntoIterator<Item = (f64, f64)>,
    x: (f64, f64),
    y: (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for (px, py) in points {
        let inside =
            px.is_finite() && py.is_finite() && px >= x.0 && px <= x.1 && py >= y.0 && py <= y.1;
        if inside {
            cur.push((px, py));
        } else if !cur.is_empty() {
            if cur.len() >= 2 {
                runs.push(std::mem::take(&mut cur));
            } else {
                cur.clear();
            }
        }
    }
    if cur.len() >= 2 {
        runs.push(cur);
    }
    runs
}

/// A block of equal-colour cells: x indices `i0..i1`, y indices `j0..j1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Block {
    pub i0: usize,
    pub i1: usize,
    pub j0: usize,
    pub j1: usize,
    pub level: usize,
}

/// Cover an `na x nb` grid of colour levels (`level(a, b)`) with rectangles: runs of
/// equal level along `a`, merged with identical runs of the following `b` rows.
/// Blocks are returned in (a, b) index space.
fn merge_blocks(
    na: usize,
    nb: usize,
    level: impl Fn(usize, usize) -> usize,
) -> Vec<(usize, usize, usize, usize, usize)> {
    let mut done = Vec::new();
    // Open blocks: (a0, a1, level, b0).
    let mut open: Vec<(usize, usize, usize, usize)> = Vec::new();
    for b in 0..nb {
        let mut runs = Vec::new();
        let mut a = 0;
        while a < na {
            let l = level(a, b);
            let mut k = a + 1;
            while k < na && level(k, b) == l {
                k += 1;
            }
            runs.push((a, k, l));
            a = k;
        }
        let mut next = Vec::with_capacity(runs.len());
        for (a0, a1, l) in runs {
            match open.iter().position(|o| o.0 == a0 && o.1 == a1 && o.2 == l) {
                Some(p) => next.push(open.swap_remove(p)),
                None => next.push((a0, a1, l, b)),
            }
        }
        done.extend(open.drain(..).map(|(a0, a1, l, b0)| (a0, a1, b0, b, l)));
        open = next;
    }
    done.extend(open.into_iter().map(|(a0, a1, l, b0)| (a0, a1, b0, nb, l)));
    done
}

/// Rectangles covering the `nx x ny` level grid of `values` (x index = row),
/// merging along whichever axis gives fewer rectangles.
pub(crate) fn heat_blocks(
    nx: usize,
    ny: usize,
    values: &Grid<f64>,
    scale: &ColorScale,
) -> Vec<Block> {
    let level = |i: usize, j: usize| values.get(i, j).map_or(0, |v| scale.level(*v));
    let along_x: Vec<Block> = merge_blocks(nx, ny, level)
        .into_iter()
        .map(|(i0, i1, j0, j1, level)| Block {
            i0,
            i1,
            j0,
            j1,
            level,
        })
        .collect();
    let along_y: Vec<Block> = merge_blocks(ny, nx, |j, i| level(i, j))
        .into_iter()
        .map(|(j0, j1, i0, i1, level)| Block {
            i0,
            i1,
            j0,
            j1,
            level,
        })
        .collect();
    if along_y.len() < along_x.len() {
        along_y
    } else {
        along_x
    }
}

/// Draw the heat map of `values` (x index = row, y index = column)
/// on cells bounded by `x_edges` (`nx + 1`) and `y_edges` (`ny + 1`). Neighbouring
/// cells of the same colour level are merged into one rectangle ([`heat_blocks`]),
/// which keeps the SVG small for smooth fields.
pub(crate) fn draw_heatmap<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Xy>,
    x_edges: &[f64],
    y_edges: &[f64],
    values: &Grid<f64>,
    scale: &ColorScale,
) -> Drawn {
    let nx = x_edges.len().saturating_sub(1);
    let ny = y_edges.len().saturating_sub(1);
    let rects = heat_blocks(nx, ny, values, scale)
        .into_iter()
        .filter_map(|b| {
            let corner = |i: usize, j: usize| Some((*x_edges.get(i)?, *y_edges.get(j)?));
            Some(Rectangle::new(
                [corner(b.i0, b.j0)?, corner(b.i1, b.j1)?],
                scale.level_color(b.level).filled(),
            ))
        });
    chart.draw_series(rects)?;
    Ok(())
}

/// Draw a vertical colour bar of `scale` in `area`, its axis described by `label`.
/// `top` and `bottom` are the pixel offsets of the plotting area it stands beside.
pub(crate) fn draw_colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: &ColorScale,
    label: &str,
    (top, bottom): (u32, u32),
) -> Drawn {
    let (u0, u1) = if scale.log {
        (scale.lo.log10(), scale.hi.log10())
    } else {
        (scale.lo, scale.hi)
    };
    let log = scale.log;
    let linear_fmt = TickFormat::for_range((u0, u1), 6);
    let mut chart = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(bottom)
        .margin_right(4)
        .right_y_label_area_size(62)
        .build_cartesian_2d(0.0..1.0, u0..u1)?;
    let step = (u1 - u0) / LEVELS as f64;
    chart.draw_series((0..LEVELS).map(|l| {
        let y0 = u0 + step * l as f64;
        Rectangle::new([(0.0, y0), (1.0, y0 + step)], scale.level_color(l).filled())
    }))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .y_label_formatter(&|u| {
            if log {
                let v = 10f64.powf(*u);
                if scale.lo < 1e-3 || scale.hi >= 1e5 {
                    TickFormat::Scientific(0.0).label(v)
                } else {
                    fmt_num(v)
                }
            } else {
                linear_fmt.label(*u)
            }
        })
        .y_desc(if log {
            format!("{label} (log scale)")
        } else {
            label.to_string()
        })
        .draw()?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(0.0, u0), (1.0, u1)],
        BLACK.stroke_width(1),
    )))?;
    Ok(())
}

/// Draw the chart's series legend at `position`, in the report's one style
/// (tick-sized text on a translucent white box with a grey border).
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Drawn {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, TICK))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()?;
    Ok(())
}

/// Draw a dashed vertical line at `x` from `y.0` to `y.1`.
pub(crate) fn draw_vline<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Xy>,
    x: f64,
    y: (f64, f64),
    style: ShapeStyle,
) -> Drawn {
    let n = 24;
    let dy = (y.1 - y.0) / f64::from(n);
    chart.draw_series((0..n).step_by(2).map(|k| {
        let a = y.0 + dy * f64::from(k);
        PathElement::new(vec![(x, a), (x, a + dy)], style)
    }))?;
    Ok(())
}

/// The 2-sigma ellipse of a 2x2 covariance around `mean`, as `n` points (closed).
pub(crate) fn ellipse_points(mean: [f64; 2], cov: [[f64; 2]; 2], n: usize) -> Vec<(f64, f64)> {
    let a = cov[0][0];
    let b = 0.5 * (cov[0][1] + cov[1][0]);
    let d = cov[1][1];
    // Eigen-decomposition of the symmetric 2x2 matrix [[a, b], [b, d]].
    let mid = 0.5 * (a + d);
    let rad = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let l1 = (mid + rad).max(0.0);
    let l2 = (mid - rad).max(0.0);
    let angle = 0.5 * (2.0 * b).atan2(a - d);
    let (c, s) = (angle.cos(), angle.sin());
    let (r1, r2) = (2.0 * l1.sqrt(), 2.0 * l2.sqrt());
    (0..=n)
        .map(|k| {
            let phi = std::f64::consts::TAU * k as f64 / n as f64;
            let (u, v) = (r1 * phi.cos(), r2 * phi.sin());
            (mean[0] + c * u - s * v, mean[1] + s * u + c * v)
        })
        .collect()
}

/// Index of the grid value nearest to `target`.
pub(crate) fn nearest_index(grid: &[f64], target: f64) -> usize {
    grid.iter()
        .enumerate()
        .fold((0, f64::INFINITY), |(bi, bd), (i, v)| {
            let d = (v - target).abs();
            if d < bd { (i, d) } else { (bi, bd) }
        })
        .0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cell is covered by exactly one block, of its own level.
    fn assert_exact_cover(nx: usize, ny: usize, values: &[f64], scale: &ColorScale) -> usize {
        let values = Grid::new(nx, ny, values.to_vec()).expect("nx * ny values");
        let blocks = heat_blocks(nx, ny, &values, scale);
        let mut hits = Grid::from_fn(nx, ny, |_, _| 0);
        for b in &blocks {
            for i in b.i0..b.i1 {
                for j in b.j0..b.j1 {
                    *hits.get_mut(i, j).expect("in the grid") += 1;
                    assert_eq!(b.level, scale.level(values[(i, j)]));
                }
            }
        }
        assert!(
            hits.iter().all(|&h| h == 1),
            "cells not covered exactly once"
        );
        blocks.len()
    }

    #[test]
    fn heat_blocks_cover_exactly_and_merge() {
        let scale = ColorScale::linear(&[0.0, 1.0]);
        // Varies along x only: one block per x column (merged over y).
        let (nx, ny) = (7, 5);
        let v: Vec<f64> = (0..nx * ny).map(|k| (k / ny) as f64 / 6.0).collect();
        assert_eq!(assert_exact_cover(nx, ny, &v, &scale), nx);
        // Constant: one block.
        assert_eq!(assert_exact_cover(nx, ny, &vec![0.5; nx * ny], &scale), 1);
        // Checkerboard: no merging possible.
        let v: Vec<f64> = (0..nx * ny)
            .map(|k| ((k / ny + k % ny) % 2) as f64)
            .collect();
        assert_eq!(assert_exact_cover(nx, ny, &v, &scale), nx * ny);
        // Pseudo-random levels.
        let v: Vec<f64> = (0..nx * ny)
            .map(|k| ((k * 7919) % 13) as f64 / 12.0)
            .collect();
        assert_exact_cover(nx, ny, &v, &scale);
    }

    #[test]
    fn cell_edges_bracket_values() {
        assert_eq!(cell_edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(cell_edges(&[2.0]), vec![1.5, 2.5]);
        assert_eq!(cell_edges(&[]).len(), 2);
    }

    #[test]
    fn clip_runs_breaks_at_outside_and_nan() {
        let pts = vec![
            (0.1, 0.1),
            (0.2, 0.2),
            (5.0, 0.2),
            (0.3, 0.3),
            (f64::NAN, 0.3),
            (0.4, 0.4),
            (0.5, 0.5),
            (0.6, 0.6),
        ];
        let runs = clip_runs(pts, (0.0, 1.0), (0.0, 1.0));
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0].len(), 2);
        assert_eq!(runs[1].len(), 3);
    }

    #[test]
    fn ellipse_has_two_sigma_radii() {
        // Axis-aligned: variances 4 (t) and 1 (s) → radii 4 and 2.
        let pts = ellipse_points([1.0, 2.0], [[4.0, 0.0], [0.0, 1.0]], 4);
        let expect = [(5.0, 2.0), (1.0, 4.0), (-3.0, 2.0), (1.0, 0.0), (5.0, 2.0)];
        for (p, e) in pts.iter().zip(expect) {
            assert!(
                (p.0 - e.0).abs() < 1e-12 && (p.1 - e.1).abs() < 1e-12,
                "{p:?} vs {e:?}"
            );
        }
        // Rotated: every point has Mahalanobis distance 2.
        let cov = [[2.0, 0.8], [0.8, 1.0]];
        let det = 2.0 * 1.0 - 0.64;
        for (x, y) in ellipse_points([0.0, 0.0], cov, 32) {
            let m2 = (1.0 * x * x - 2.0 * 0.8 * x * y + 2.0 * y * y) / det;
            assert!((m2 - 4.0).abs() < 1e-9, "{m2}");
        }
    }

    #[test]
    fn equal_aspect_matches_pixels() {
        let (x, y) = equal_aspect((0.0, 1.0), (0.0, 1.0), (200, 100));
        assert!(((x.1 - x.0) / 200.0 - (y.1 - y.0) / 100.0).abs() < 1e-12);
        assert!(x.1 - x.0 > 1.0 && (y.1 - y.0 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn fmt_num_is_short() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(-2.78e-17), "0");
        assert_eq!(fmt_num(1.5), "1.5");
        assert_eq!(fmt_num(123.456), "123");
        assert_eq!(fmt_num(0.012345), "0.0123");
        assert_eq!(fmt_num(1.0e6), "1.00e6");
        assert_eq!(fmt_num(5.0e-4), "0.0005");
        assert_eq!(fmt_num(2.5e-5), "2.50e-5");
    }

    #[test]
    fn one_tick_format_per_axis() {
        let f = TickFormat::for_range((0.0, 6e-4), 6);
        assert!(matches!(f, TickFormat::Scientific(_)));
        assert_eq!(f.label(5e-5), "5.00e-5");
        assert_eq!(f.label(-1.36e-20), "0");
        assert_eq!(f.label(6e-4), "6.00e-4");
        let f = TickFormat::for_range((0.0, 1.0), 10);
        assert_eq!(f, TickFormat::Fixed(1));
        assert_eq!(
            (f.label(0.0), f.label(0.5), f.label(-1e-17)),
            ("0.0".into(), "0.5".into(), "0.0".into())
        );
        let f = TickFormat::for_range((0.0, 40.0), 5);
        assert_eq!(f.label(10.0), "10");
        let f = TickFormat::for_range((0.12, 0.13), 5);
        assert_eq!(f.label(0.125), "0.125");
    }

    #[test]
    fn nearest_index_picks_closest() {
        assert_eq!(nearest_index(&[0.0, 0.3, 0.6, 1.0], 0.5), 2);
        assert_eq!(nearest_index(&[0.0, 0.3, 0.6, 1.0], 2.0), 3);
    }
}
