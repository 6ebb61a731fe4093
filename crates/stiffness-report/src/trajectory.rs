//! The figure of `stiffness reproduce`: the arm driven by the learned controller,
//! perturbed or not, against the unperturbed time-directed run.

use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::ReportError;
use crate::figures::reproduction::markers;
use crate::figures::space::{Projection, chart_box, projection_chart, views};
use crate::plot::{
    Area, Drawn, FONT, LABEL, TICK, draw_legend, keep_near, padded_range, svg_figure, ticks,
};

/// What the figure of one `reproduce` run is made from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryInput {
    /// Heading drawn at the top of the figure.
    pub title: String,
    /// The controller: `time` (driven over time) or `arm-index` (static pose at
    /// every time, integrated from the base).
    pub system: String,
    /// The perturbation as given (`--perturb`), empty for none.
    pub perturbation: String,
    /// Time of every sample, seconds (non-decreasing).
    pub time_s: Vec<f64>,
    /// Points along the arm, base first, `[sample][point]`, metres.
    pub run: Vec<Vec<[f64; 3]>>,
    /// The unperturbed time-directed run at the same samples (same layout), or empty.
    pub reference: Vec<Vec<[f64; 3]>>,
}

/// The caption that goes with the figure (for a page or a README).
#[must_use]
pub fn trajectory_caption(input: &TrajectoryInput) -> String {
    let perturbed = if input.perturbation.trim().is_empty() {
        "no perturbation".to_string()
    } else {
        format!("the perturbation {}", input.perturbation.trim())
    };
    format!(
        "The arm under the learned controller ({} system) with {perturbed}, against the \
unperturbed time-directed run (grey). Left: the tip's path (black, the run; grey, the reference) \
with the arm drawn at the start, half way and at the end; the red arm is the perturbed start. \
Right: how far the run's tip is from the reference's over time, and the largest distance of any \
point of the arm; a stiff phase pulls the arm back quickly, a compliant one lets the offset linger.",
        input.system
    )
}

const RUN: RGBColor = RGBColor(0, 0, 0);
const REFERENCE: RGBColor = RGBColor(150, 150, 150);
const PERTURBED: RGBColor = RGBColor(215, 40, 40);

fn check(input: &TrajectoryInput) -> Result<(), ReportError> {
    let n = input.time_s.len();
    if n == 0 {
        return Err(ReportError::invalid("time_s", "no sample"));
    }
    if let Some(i) = input.time_s.iter().position(|t| !t.is_finite()) {
        return Err(ReportError::invalid(
            format!("time_s[{i}]"),
            "not a finite number",
        ));
    }
    if let Some(i) = input.time_s.windows(2).position(|w| w[1] < w[0]) {
        return Err(ReportError::invalid(
            format!("time_s[{}]", i + 1),
            "times must not decrease",
        ));
    }
    for (name, arm) in [("run", &input.run), ("reference", &input.reference)] {
        if name == "reference" && arm.is_empty() {
            continue;
        }
        if arm.len() != n {
            return Err(ReportError::invalid(
                name,
                format!("{} samples for {n} times", arm.len()),
            ));
        }
        for (i, pts) in arm.iter().enumerate() {
            if pts.len() < 2 {
                return Err(ReportError::invalid(
                    format!("{name}[{i}]"),
                    "fewer than 2 points",
                ));
            }
            if pts.iter().flatten().any(|v| !v.is_finite()) {
                return Err(ReportError::invalid(
                    format!("{name}[{i}]"),
                    "a point is not finite",
                ));
            }
        }
    }
    Ok(())
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|c| (a[c] - b[c]).powi(2)).sum::<f64>().sqrt()
}

/// Per sample: the tip's distance to the reference's and the largest distance
/// of any point (metres); empty without a reference.
pub(crate) fn distances(input: &TrajectoryInput) -> Vec<(f64, f64)> {
    input
        .run
        .iter()
        .zip(&input.reference)
        .map(|(r, q)| {
            let tip = match (r.last(), q.last()) {
                (Some(a), Some(b)) => dist(a, b),
                _ => 0.0,
            };
            let most = r.iter().zip(q).map(|(a, b)| dist(a, b)).fold(0.0, f64::max);
            (tip, most)
        })
        .collect()
}

/// Validate `input` and draw the figure of one `reproduce` run as SVG text.
///
/// # Errors
/// [`ReportError::Invalid`] for empty, mis-sized or non-finite input;
/// [`ReportError::Draw`] if the plotting library fails.
pub fn render_trajectory(input: &TrajectoryInput) -> Result<String, ReportError> {
    check(input)?;
    draw(input).map_err(|e| ReportError::Draw {
        figure: "reproduce".to_string(),
        message: e.0,
    })
}

fn draw(input: &TrajectoryInput) -> Drawn<String> {
    let all: Vec<[f64; 3]> = input
        .run
        .iter()
        .chain(&input.reference)
        .flatten()
        .copied()
        .collect();
    let d = distances(input);
    svg_figure((1160, 560), |root| {
        let (head, body) = root.split_vertically(34);
        let summary = match d.last() {
            Some((tip, _)) => format!(
                "{} — system {}, {} — final tip distance to the unperturbed run {}",
                input.title,
                input.system,
                if input.perturbation.trim().is_empty() {
                    "no perturbation".to_string()
                } else {
                    format!("--perturb {}", input.perturbation.trim())
                },
                crate::figures::reproduction::mm(*tip)
            ),
            None => format!("{} — system {}", input.title, input.system),
        };
        head.draw(&Text::new(summary, (12, 10), (FONT, LABEL + 1)))?;
        let (left, right) = body.split_horizontally(580);
        let (proj, view) = views(&all)
            .first()
            .copied()
            .unwrap_or((Projection::XY, "Top view (x-y)"));
        plan(&left, input, proj, view, &all)?;
        over_time(&right, input, &d)
    })
}

fn plan(
    area: &Area<'_>,
    input: &TrajectoryInput,
    proj: Projection,
    view: &str,
    all: &[[f64; 3]],
) -> Drawn {
    let mut chart = projection_chart(
        area,
        &format!("Tip path, {}", view.to_lowercase()),
        proj,
        all,
    )?;
    let (xb, yb) = chart_box(&chart);
    let at = |p: &[f64; 3]| keep_near(proj.of(p), xb, yb);
    let tip = |arm: &[Vec<[f64; 3]>]| -> Vec<(f64, f64)> {
        arm.iter().filter_map(|pts| pts.last()).map(at).collect()
    };
    let n = input.run.len();
    if !input.reference.is_empty() {
        chart
            .draw_series(std::iter::once(PathElement::new(
                tip(&input.reference),
                REFERENCE.stroke_width(3),
            )))?
            .label("unperturbed run (tip)")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], REFERENCE.stroke_width(3))
            });
        if let Some(first) = input.reference.first() {
            chart.draw_series(std::iter::once(PathElement::new(
                first.iter().map(at).collect::<Vec<_>>(),
                REFERENCE.stroke_width(2),
            )))?;
        }
    }
    for k in [n / 2, n.saturating_sub(1)] {
        if let Some(pts) = input.run.get(k) {
            chart.draw_series(std::iter::once(PathElement::new(
                pts.iter().map(at).collect::<Vec<_>>(),
                RUN.mix(0.5).stroke_width(1),
            )))?;
        }
    }
    if let Some(first) = input.run.first() {
        let style = if input.perturbation.trim().is_empty() {
            RUN.stroke_width(2)
        } else {
            PERTURBED.stroke_width(3)
        };
        chart
            .draw_series(std::iter::once(PathElement::new(
                first.iter().map(at).collect::<Vec<_>>(),
                style,
            )))?
            .label(if input.perturbation.trim().is_empty() {
                "arm at the start"
            } else {
                "perturbed start"
            })
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    }
    chart
        .draw_series(std::iter::once(PathElement::new(
            tip(&input.run),
            RUN.stroke_width(2),
        )))?
        .label("this run (tip)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RUN.stroke_width(2)));
    let path: Vec<(f64, [f64; 3])> = input
        .time_s
        .iter()
        .zip(&input.run)
        .filter_map(|(t, pts)| pts.last().map(|p| (*t, *p)))
        .collect();
    markers(&mut chart, proj, &path, &[], (xb, yb))?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

fn over_time(area: &Area<'_>, input: &TrajectoryInput, d: &[(f64, f64)]) -> Drawn {
    let t = &input.time_s;
    let (t0, t1) = padded_range(t, 0.0);
    let mm: Vec<f64> = d
        .iter()
        .flat_map(|(a, b)| [1000.0 * a, 1000.0 * b])
        .collect();
    let (_, y1) = padded_range(&mm, 0.06);
    let y1 = y1.max(1e-3);
    let title = if d.is_empty() {
        "Distance to the unperturbed run: no reference given"
    } else {
        "Distance to the unperturbed run"
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 17))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(66)
        .build_cartesian_2d(t0..t1, 0.0..y1)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(220, 220, 220))
        .x_desc("time (s)")
        .y_desc("distance (mm)")
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .x_label_formatter(&ticks((t0, t1), 10))
        .y_label_formatter(&ticks((0.0, y1), 10))
        .draw()?;
    let (xb, yb) = ((t0, t1), (0.0, y1));
    for (k, (label, style)) in [
        ("tip", RUN.stroke_width(3)),
        ("largest along the arm", PERTURBED.stroke_width(2)),
    ]
    .into_iter()
    .enumerate()
    {
        let pts: Vec<(f64, f64)> = t
            .iter()
            .zip(d)
            .map(|(t, v)| keep_near((*t, 1000.0 * if k == 0 { v.0 } else { v.1 }), xb, yb))
            .collect();
        chart
            .draw_series(LineSeries::new(pts, style))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm(offset: f64) -> Vec<[f64; 3]> {
        (0..5)
            .map(|k| [0.1 * f64::from(k), offset * f64::from(k), 0.0])
            .collect()
    }

    fn input() -> TrajectoryInput {
        TrajectoryInput {
            title: "test".into(),
            system: "time".into(),
            perturbation: "theta_y=0.1".into(),
            time_s: (0..20).map(|k| 0.1 * f64::from(k)).collect(),
            run: (0..20)
                .map(|k| arm(0.01 * (-0.3 * f64::from(k)).exp()))
                .collect(),
            reference: (0..20).map(|_| arm(0.0)).collect(),
        }
    }

    #[test]
    fn distances_are_those_of_tip_and_arm() {
        let d = distances(&input());
        // Tip (point 4) of the first sample sits 0.04 m off; the tip is the farthest point.
        assert!((d[0].0 - 0.04).abs() < 1e-12 && (d[0].1 - 0.04).abs() < 1e-12);
        assert!(d[19].0 < d[0].0);
    }

    #[test]
    fn bad_input_is_an_error_naming_the_field() {
        let mut bad = input();
        bad.run[3][1][0] = f64::NAN;
        let e = render_trajectory(&bad).expect_err("non-finite point");
        assert!(e.to_string().contains("run[3]"), "{e}");
        let mut bad = input();
        bad.reference.pop();
        assert!(render_trajectory(&bad).is_err());
        let mut bad = input();
        bad.time_s.clear();
        assert!(render_trajectory(&bad).is_err());
        assert!(render_trajectory(&input()).is_ok_and(|s| s.starts_with("<svg")));
    }
}
