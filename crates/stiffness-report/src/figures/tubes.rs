//! Figure 3: GMR mean and ±2 sigma tube over t at a few arm positions, with the
//! demonstrations' curves (paper Fig. 1b, Fig. 4b).

use plotters::prelude::*;

use ts_grid::Grid;

use crate::input::ReportInput;
use crate::plot::{
    Area, Drawn, FONT, LABEL, TICK, clip_runs, fmt_num, keep_near, nearest_index, padded_range,
    svg_figure, ticks,
};

/// Text under the figure.
pub(crate) fn caption(input: &ReportInput) -> String {
    let s: Vec<String> = columns(input)
        .iter()
        .map(|&j| fmt_num(input.grid_s.get(j).copied().unwrap_or(f64::NAN)))
        .collect();
    format!(
        "Each row is one joint variable, each column one position along the arm (s = 0 at the \
base, 1 at the tip): the grid columns s = {} nearest to s = 0.25, 0.5, 0.75 and 1, as the panel \
titles say. {CAPTION_REST}",
        s.join(", ")
    )
}

/// The grid columns shown (nearest to [`S_TARGETS`], without repeats).
fn columns(input: &ReportInput) -> Vec<usize> {
    let mut cols: Vec<usize> = S_TARGETS
        .iter()
        .map(|&s| nearest_index(&input.grid_s, s))
        .collect();
    cols.dedup();
    cols
}

const CAPTION_REST: &str = "The grey lines are \
the demonstrations (their smoothed joint variables at that s), the dark blue line is the GMR mean \
and the light band is the mean plus or minus two GMR standard deviations. A wide band means the \
demonstrations disagreed there, so the controller is allowed to deviate and stays soft; a narrow \
band means they agreed, so the controller tracks tightly and becomes stiff (Q = inverse \
covariance in the LQR cost, eq. 6).";

/// The arm positions shown.
const S_TARGETS: [f64; 4] = [0.25, 0.5, 0.75, 1.0];
const PANEL: (u32, u32) = (290, 230);

const TUBE: RGBColor = RGBColor(0x6b, 0xae, 0xd6);
const MEAN: RGBColor = RGBColor(0x08, 0x30, 0x6b);
const DEMO: RGBColor = RGBColor(0x80, 0x80, 0x80);

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    let cols = columns(input);
    let rows = input.joints.len();
    let size = (PANEL.0 * cols.len() as u32, PANEL.1 * rows as u32);
    svg_figure(size, |root| {
        let panels = root.split_evenly((rows, cols.len()));
        for (r, joint) in input.joints.iter().enumerate() {
            for (c, &js) in cols.iter().enumerate() {
                if let Some(area) = panels.get(r * cols.len() + c) {
                    let s = input.grid_s.get(js).copied().unwrap_or(f64::NAN);
                    let title = format!("{} at s = {}", joint.name, fmt_num(s));
                    let ylabel = format!("{} ({})", joint.name, joint.unit);
                    let p = Panel {
                        title: &title,
                        ylabel: &ylabel,
                        mean: &joint.mean,
                        std: &joint.std,
                        demos: &joint.demos,
                        js,
                        legend: r == 0 && c == 0,
                    };
                    panel(area, input, &p)?;
                }
            }
        }
        Ok(())
    })
}

struct Panel<'a> {
    title: &'a str,
    ylabel: &'a str,
    mean: &'a Grid<f64>,
    std: &'a Grid<f64>,
    demos: &'a [Grid<f64>],
    js: usize,
    legend: bool,
}

/// Values of `grid` at s index `js`, over t.
fn column(grid: &Grid<f64>, js: usize) -> Vec<f64> {
    (0..grid.nt())
        .map(|i| grid.get(i, js).copied().unwrap_or(f64::NAN))
        .collect()
}

fn panel(area: &Area<'_>, input: &ReportInput, p: &Panel<'_>) -> Drawn {
    let t = &input.grid_t;
    let mean = column(p.mean, p.js);
    let std: Vec<f64> = column(p.std, p.js)
        .into_iter()
        .map(|v| {
            if v.is_finite() && v >= 0.0 {
                v
            } else {
                f64::NAN
            }
        })
        .collect();
    let demos: Vec<Vec<f64>> = p.demos.iter().map(|g| column(g, p.js)).collect();
    let upper: Vec<f64> = mean.iter().zip(&std).map(|(m, s)| m + 2.0 * s).collect();
    let lower: Vec<f64> = mean.iter().zip(&std).map(|(m, s)| m - 2.0 * s).collect();
    let (y0, y1) = padded_range(
        mean.iter()
            .chain(&upper)
            .chain(&lower)
            .chain(demos.iter().flatten()),
        0.05,
    );
    let (t0, t1) = padded_range(t, 0.0);
    let mut chart = ChartBuilder::on(area)
        .caption(p.title, (FONT, LABEL))
        .margin(8)
        .x_label_area_size(34)
        .y_label_area_size(58)
        .build_cartesian_2d(t0..t1, y0..y1)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(220, 220, 220))
        .x_labels(6)
        .y_labels(5)
        .x_desc("t (normalised)")
        .y_desc(p.ylabel)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, TICK))
        .x_label_formatter(&ticks((t0, t1), 6))
        .y_label_formatter(&ticks((y0, y1), 5))
        .draw()?;
    let xb = (t0, t1);
    let yb = (y0, y1);

    // The tube, one polygon per run of finite standard deviations.
    let mut tube_runs: Vec<Vec<usize>> = Vec::new();
    let mut cur = Vec::new();
    for (i, (u, l)) in upper.iter().zip(&lower).enumerate() {
        if u.is_finite() && l.is_finite() {
            cur.push(i);
        } else if !cur.is_empty() {
            tube_runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        tube_runs.push(cur);
    }
    let mut first = true;
    for run in tube_runs.into_iter().filter(|r| r.len() >= 2) {
        let poly: Vec<(f64, f64)> = run
            .iter()
            .map(|&i| (t[i], upper[i]))
            .chain(run.iter().rev().map(|&i| (t[i], lower[i])))
            .map(|p| keep_near(p, xb, yb))
            .collect();
        let series = chart.draw_series(std::iter::once(Polygon::new(poly, TUBE.mix(0.35))))?;
        if p.legend && first {
            series.label("GMR mean ± 2σ").legend(|(x, y)| {
                Rectangle::new([(x, y - 5), (x + 18, y + 5)], TUBE.mix(0.35).filled())
            });
        }
        first = false;
    }
    for (d, curve) in demos.iter().enumerate() {
        let runs = clip_runs(t.iter().copied().zip(curve.iter().copied()), xb, yb);
        for (k, run) in runs.into_iter().enumerate() {
            let series =
                chart.draw_series(std::iter::once(PathElement::new(run, DEMO.mix(0.7))))?;
            if p.legend && d == 0 && k == 0 {
                series
                    .label("demonstrations")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], DEMO));
            }
        }
    }
    let runs = clip_runs(t.iter().copied().zip(mean.iter().copied()), xb, yb);
    for (k, run) in runs.into_iter().enumerate() {
        let series =
            chart.draw_series(std::iter::once(PathElement::new(run, MEAN.stroke_width(2))))?;
        if p.legend && k == 0 {
            series
                .label("GMR mean")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], MEAN.stroke_width(2)));
        }
    }
    if p.legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, TICK - 1))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()?;
    }
    Ok(())
}
