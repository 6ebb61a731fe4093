//! Figure: the reproduction by the learned controller against the demonstrations,
//! their mean and the GMR mean (paper Fig. 1c, Fig. 4a).

use plotters::prelude::*;

use super::phase::FINAL_PHASE;
use super::space::{AXIS, Projection, chart_box, flat_axis, projection_chart, views};
use crate::input::ReportInput;
use crate::plot::{
    Area, Drawn, FONT, LABEL, TICK, clip_runs, draw_legend, fmt_num, inside, padded_range, palette,
    svg_figure, ticks,
};
use crate::validate::snapshot_is_drawable;

/// Text under the figure.
pub(crate) fn caption(_input: &ReportInput) -> String {
    format!(
        "The arm driven by the learned controller (eq. 5, from the mean initial shape) against \
the demonstrations. Left: the tip's path in the plane of the motion (or seen from above); thin \
coloured lines are the demonstrations, the dashed grey line their mean (each demonstration \
resampled at the grid times), the blue line the GMR mean (the tip of the mean arm shape) and the \
thick black line the reproduction. The circle marks the reproduction's start, the square its end \
and the star the target (the demonstrations' mean final tip position). The box gives the \
final-phase error: the RMS distance, over t ≥ {}, between the reproduced tip and the \
demonstrations' mean tip, next to the demonstrations' own spread there. Right: the tip's coordinates \
over normalised time (for a planar recording only the two in its plane). A good reproduction runs inside the bundle of demonstrations, close to \
their mean where they agree and free to cut corners where they vary.",
        fmt_num(FINAL_PHASE)
    )
}

const REPRO: RGBColor = RGBColor(0, 0, 0);
const MEAN_DEMO: RGBColor = RGBColor(110, 110, 110);
const GMR: RGBColor = RGBColor(0x21, 0x66, 0xac);

type TipPath = Vec<(f64, [f64; 3])>;
/// One line of the plan view: label, tip path, style, dashed.
type PlanLine<'a> = (&'a str, &'a [(f64, [f64; 3])], ShapeStyle, bool);

/// Tip positions (t, point) of the drawable snapshots, in increasing time.
fn snapshot_tip(snaps: &[crate::input::ArmSnapshot]) -> TipPath {
    let mut tip: TipPath = snaps
        .iter()
        .filter(|s| snapshot_is_drawable(s))
        .filter_map(|s| s.points.last().map(|p| (s.t, *p)))
        .collect();
    tip.sort_by(|a, b| a.0.total_cmp(&b.0));
    tip
}

/// Tip positions (t, point) of demo `d`, non-finite samples as NaN.
fn demo_tip(input: &ReportInput, d: usize) -> TipPath {
    input.demos.get(d).map_or_else(Vec::new, |demo| {
        demo.t
            .iter()
            .zip(&demo.markers)
            .map(|(&t, s)| (t, s.last().copied().unwrap_or([f64::NAN; 3])))
            .collect()
    })
}

/// The path's point at time `t`, linear between its finite samples (`None`
/// outside their time range).
pub(crate) fn interpolate(path: &[(f64, [f64; 3])], t: f64) -> Option<[f64; 3]> {
    let ok: Vec<&(f64, [f64; 3])> = path
        .iter()
        .filter(|(ti, p)| ti.is_finite() && p.iter().all(|v| v.is_finite()))
        .collect();
    let k = ok.partition_point(|(ti, _)| *ti < t);
    match (k.checked_sub(1).and_then(|i| ok.get(i)), ok.get(k)) {
        (_, Some((tb, pb))) if *tb == t => Some(*pb),
        (Some((ta, pa)), Some((tb, pb))) => {
            let f = (t - ta) / (tb - ta);
            Some([0, 1, 2].map(|c| pa[c] + f * (pb[c] - pa[c])))
        }
        _ => None,
    }
}

/// The mean of the demonstrations' tips at every grid time (where every
/// demonstration has a value).
pub(crate) fn mean_demo_tip(input: &ReportInput) -> TipPath {
    let tips: Vec<TipPath> = (0..input.demos.len()).map(|d| demo_tip(input, d)).collect();
    input
        .grid_t
        .iter()
        .filter_map(|&t| {
            let pts: Vec<[f64; 3]> = tips.iter().filter_map(|p| interpolate(p, t)).collect();
            if pts.len() != tips.len() || pts.is_empty() {
                return None;
            }
            let n = pts.len() as f64;
            Some((
                t,
                [0, 1, 2].map(|c| pts.iter().map(|p| p[c]).sum::<f64>() / n),
            ))
        })
        .collect()
}

/// Over t ≥ [`FINAL_PHASE`]: the RMS distance of the reproduced tip to the
/// demonstrations' mean tip, and the demonstrations' own RMS spread around it.
pub(crate) fn final_phase_error(input: &ReportInput) -> Option<(f64, f64)> {
    let repro = snapshot_tip(&input.reproduction);
    let mean = mean_demo_tip(input);
    let tips: Vec<TipPath> = (0..input.demos.len()).map(|d| demo_tip(input, d)).collect();
    let dist2 = |a: &[f64; 3], b: &[f64; 3]| (0..3).map(|c| (a[c] - b[c]).powi(2)).sum::<f64>();
    let (mut err, mut n_err, mut spread, mut n_spread) = (0.0, 0usize, 0.0, 0usize);
    for (t, m) in mean.iter().filter(|(t, _)| *t >= FINAL_PHASE) {
        if let Some(r) = interpolate(&repro, *t) {
            err += dist2(&r, m);
            n_err += 1;
        }
        for tip in &tips {
            if let Some(p) = interpolate(tip, *t) {
                spread += dist2(&p, m);
                n_spread += 1;
            }
        }
    }
    (n_err > 0 && n_spread > 0).then(|| {
        (
            (err / n_err as f64).sqrt(),
            (spread / n_spread as f64).sqrt(),
        )
    })
}

/// A length in metres as millimetres, for the figure's text.
pub(crate) fn mm(v: f64) -> String {
    format!("{} mm", fmt_num(1000.0 * v))
}

/// Draw the figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    let repro = snapshot_tip(&input.reproduction);
    let gmr = snapshot_tip(&input.mean_path);
    let mean = mean_demo_tip(input);
    let demos: Vec<TipPath> = (0..input.demos.len()).map(|d| demo_tip(input, d)).collect();
    let error = final_phase_error(input);
    svg_figure((1160, 600), |root| {
        let (left, right) = root.split_horizontally(580);
        let all: Vec<[f64; 3]> = demos
            .iter()
            .flatten()
            .chain(&repro)
            .chain(&gmr)
            .map(|(_, p)| *p)
            .collect();
        let (proj, view) = views(&all)
            .first()
            .copied()
            .unwrap_or((Projection::XY, "Top view (x-y)"));
        let title = if repro.is_empty() {
            format!("Tip path, {}: no reproduction given", view.to_lowercase())
        } else {
            format!("Tip path, {}", view.to_lowercase())
        };
        let paths = Paths {
            demos: &demos,
            mean: &mean,
            gmr: &gmr,
            repro: &repro,
        };
        plan(&left, &title, proj, &all, &paths, error)?;
        // The coordinates that move (a planar recording's flat one is left out).
        let flat = flat_axis(&all);
        let coords: Vec<usize> = (0..3).filter(|&c| Some(c) != flat).collect();
        let rows = right.split_evenly((coords.len(), 1));
        for (&k, area) in coords.iter().zip(&rows) {
            coordinate(area, k, &paths)?;
        }
        Ok(())
    })
}

/// The tip paths a figure draws.
struct Paths<'a> {
    demos: &'a [TipPath],
    mean: &'a [(f64, [f64; 3])],
    gmr: &'a [(f64, [f64; 3])],
    repro: &'a [(f64, [f64; 3])],
}

fn plan(
    area: &Area<'_>,
    title: &str,
    proj: Projection,
    all: &[[f64; 3]],
    paths: &Paths<'_>,
    error: Option<(f64, f64)>,
) -> Drawn {
    let mut chart = projection_chart(area, title, proj, all)?;
    let (xb, yb) = chart_box(&chart);
    for (d, tip) in paths.demos.iter().enumerate() {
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
                chart.draw_series(std::iter::once(PathElement::new(run, palette(d).mix(0.5))))?;
            if d == 0 && k == 0 {
                s.label("demonstrations").legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], palette(0).mix(0.7))
                });
            }
        }
    }
    let lines: [PlanLine<'_>; 3] = [
        (
            "demonstrations' mean",
            paths.mean,
            MEAN_DEMO.stroke_width(3),
            true,
        ),
        ("GMR mean", paths.gmr, GMR.stroke_width(2), false),
        ("reproduction", paths.repro, REPRO.stroke_width(3), false),
    ];
    for (label, path, style, dashed) in lines {
        let runs = clip_runs(path.iter().map(|(_, p)| proj.of(p)), xb, yb);
        for (k, run) in runs.into_iter().enumerate() {
            let pieces: Vec<Vec<(f64, f64)>> = if dashed {
                run.windows(2).step_by(2).map(<[_]>::to_vec).collect()
            } else {
                vec![run]
            };
            let mut first = k == 0;
            for piece in pieces {
                let s = chart.draw_series(std::iter::once(PathElement::new(piece, style)))?;
                if first {
                    s.label(label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
                    first = false;
                }
            }
        }
    }
    markers(&mut chart, proj, paths.repro, paths.mean, (xb, yb))?;
    if let Some((err, spread)) = error {
        let text = [
            format!("final phase (t ≥ {}):", fmt_num(FINAL_PHASE)),
            format!("tip error {}", mm(err)),
            format!("demos' spread {}", mm(spread)),
        ];
        let (x, y) = (xb.0 + 0.03 * (xb.1 - xb.0), yb.0 + 0.16 * (yb.1 - yb.0));
        let step = 0.055 * (yb.1 - yb.0);
        chart.draw_series(std::iter::once(Rectangle::new(
            [
                (x - 0.01 * (xb.1 - xb.0), y + 0.75 * step),
                (x + 0.42 * (xb.1 - xb.0), y - 2.6 * step),
            ],
            WHITE.mix(0.85).filled(),
        )))?;
        chart.draw_series(
            text.iter()
                .enumerate()
                .map(|(k, line)| Text::new(line.clone(), (x, y - step * k as f64), (FONT, LABEL))),
        )?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

/// Start (circle) and end (square) of `path`, and the target (star: the last point
/// of `target`), each with a legend entry.
pub(crate) fn markers<'a, 'b: 'a>(
    chart: &mut ChartContext<'a, SVGBackend<'b>, crate::plot::Xy>,
    proj: Projection,
    path: &[(f64, [f64; 3])],
    target: &[(f64, [f64; 3])],
    (xb, yb): ((f64, f64), (f64, f64)),
) -> Drawn {
    if let Some(p) = path
        .first()
        .map(|(_, p)| proj.of(p))
        .filter(|p| inside(*p, xb, yb))
    {
        chart
            .draw_series(std::iter::once(Circle::new(p, 6, REPRO.stroke_width(2))))?
            .label("start")
            .legend(|(x, y)| Circle::new((x + 9, y), 5, REPRO.stroke_width(2)));
    }
    if let Some(p) = path
        .last()
        .map(|(_, p)| proj.of(p))
        .filter(|p| inside(*p, xb, yb))
    {
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(p) + Rectangle::new([(-5, -5), (5, 5)], REPRO.filled()),
            ))?
            .label("end")
            .legend(|(x, y)| Rectangle::new([(x + 4, y - 5), (x + 14, y + 5)], REPRO.filled()));
    }
    if let Some(p) = target
        .last()
        .map(|(_, p)| proj.of(p))
        .filter(|p| inside(*p, xb, yb))
    {
        let star = RGBColor(230, 120, 0);
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(p) + Polygon::new(star_points(9), star.filled()),
            ))?
            .label("target")
            .legend(move |(x, y)| {
                EmptyElement::at((x + 9, y)) + Polygon::new(star_points(7), star.filled())
            });
    }
    Ok(())
}

/// A five-pointed star of outer radius `r` pixels around the origin.
fn star_points(r: i32) -> Vec<(i32, i32)> {
    (0..10)
        .map(|k| {
            let rad = if k % 2 == 0 {
                f64::from(r)
            } else {
                0.45 * f64::from(r)
            };
            let a = std::f64::consts::PI * (f64::from(k) / 5.0 - 0.5);
            (
                (rad * a.cos()).round() as i32,
                (rad * a.sin()).round() as i32,
            )
        })
        .collect()
}

/// Tip coordinate `k` (0 = x, 1 = y, 2 = z) over t.
fn coordinate(area: &Area<'_>, k: usize, paths: &Paths<'_>) -> Drawn {
    let everything = || {
        paths
            .demos
            .iter()
            .flatten()
            .chain(paths.repro)
            .chain(paths.gmr)
    };
    let ts: Vec<f64> = everything().map(|(t, _)| *t).collect();
    let vs: Vec<f64> = everything().map(|(_, p)| p[k]).collect();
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
        .x_label_formatter(&ticks((t0, t1), 10))
        .y_label_formatter(&ticks((y0, y1), 5))
        .draw()?;
    let xb = (t0, t1);
    let yb = (y0, y1);
    for (d, tip) in paths.demos.iter().enumerate() {
        let runs = clip_runs(tip.iter().map(|(t, p)| (*t, p[k])), xb, yb);
        chart.draw_series(
            runs.into_iter()
                .map(|r| PathElement::new(r, palette(d).mix(0.5))),
        )?;
    }
    for (path, style) in [
        (paths.mean, MEAN_DEMO.stroke_width(2)),
        (paths.gmr, GMR.stroke_width(2)),
        (paths.repro, REPRO.stroke_width(3)),
    ] {
        let runs = clip_runs(path.iter().map(|(t, p)| (*t, p[k])), xb, yb);
        chart.draw_series(runs.into_iter().map(|r| PathElement::new(r, style)))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_is_linear_and_bounded() {
        let path = vec![
            (0.0, [0.0, 0.0, 0.0]),
            (0.5, [1.0, 2.0, f64::NAN]),
            (1.0, [2.0, 4.0, 6.0]),
        ];
        // The NaN sample is skipped: between 0 and 1 the line runs straight.
        assert_eq!(interpolate(&path, 0.25), Some([0.5, 1.0, 1.5]));
        assert_eq!(interpolate(&path, 1.0), Some([2.0, 4.0, 6.0]));
        assert_eq!(interpolate(&path, 1.5), None);
        assert_eq!(interpolate(&path, -0.1), None);
    }

    #[test]
    fn final_error_is_zero_when_the_reproduction_is_the_mean() {
        let mut input = ReportInput::example(30, 6, 3);
        let mean = mean_demo_tip(&input);
        input.reproduction = mean
            .iter()
            .map(|(t, p)| crate::input::ArmSnapshot {
                t: *t,
                points: vec![[0.0; 3], *p],
                stiffness: Vec::new(),
                frames: Vec::new(),
            })
            .collect();
        let (err, spread) = final_phase_error(&input).expect("final phase present");
        assert!(err < 1e-12, "{err}");
        assert!(spread > 0.0);
        // Shift the reproduction by 1 cm: the error is 1 cm.
        for s in &mut input.reproduction {
            s.points[1][2] += 0.01;
        }
        let (err, _) = final_phase_error(&input).expect("final phase present");
        assert!((err - 0.01).abs() < 1e-9, "{err}");
    }
}
