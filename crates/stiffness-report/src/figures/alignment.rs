//! The optional figures of the timing and of the choice of K: drawn only
//! when the input has [`ReportInput::alignment`] (a method other than none)
//! or [`ReportInput::selection`].
//!
//! * `alignment`: per demo its warp (own normalised time against aligned
//!   time), and the tip's distance to its final position before (over own
//!   time) and after alignment (over aligned time).
//! * `component_selection`: BIC against K, the chosen K marked.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::FigureSpec;
use crate::input::ReportInput;
use crate::plot::{
    CAPTION as CAPTION_PX, Drawn, FONT, LABEL, TICK, draw_legend, fmt_num, padded_range, palette,
    svg_figure,
};

/// The alignment figure.
pub(crate) const ALIGNMENT: FigureSpec = FigureSpec {
    name: "alignment",
    title: "Temporal alignment of the demonstrations",
    caption: alignment_caption,
    draw,
};

fn alignment_caption(_: &ReportInput) -> String {
    "Left: every demonstration's warp, its own normalised time t (each demo rescaled to \
[0, 1]) against the time on the common timeline the pipeline learns on; the diagonal is no change, \
a curve above it means the demo was late there and is moved later, below it early. Middle and \
right: the tip's distance to its own final position, over own time before the alignment and over \
aligned time after it. Aligned demonstrations reach the target together, so the final phase \
starts at one t for all of them."
        .to_string()
}

/// The BIC-against-K figure.
pub(crate) const SELECTION: FigureSpec = FigureSpec {
    name: "component_selection",
    title: "Number of mixture components chosen by BIC",
    caption: selection_caption,
    draw: draw_selection,
};

fn selection_caption(_: &ReportInput) -> String {
    "The Bayesian information criterion (BIC = −2 N ℓ̄ + p ln N, lower is better) of the \
mixture fitted with every K of the range, the chosen K (the lowest BIC) marked. On smooth surface \
data BIC often keeps falling up to the end of the range: then the chosen K is the range's maximum \
and says more about the range than about the data."
        .to_string()
}

/// The optional figures the input asks for, drawn, in page order.
pub(crate) fn extra(input: &ReportInput) -> Vec<(&'static FigureSpec, Drawn<String>)> {
    let mut out = Vec::new();
    if input
        .alignment
        .as_ref()
        .is_some_and(|a| !a.demos.is_empty())
    {
        out.push((&ALIGNMENT, draw(input)));
    }
    if input
        .selection
        .as_ref()
        .is_some_and(|s| s.scores.iter().any(|p| p.1.is_finite()))
    {
        out.push((&SELECTION, draw_selection(input)));
    }
    out
}

type Curve = Vec<(f64, f64)>;

/// Finite points only.
fn finite(points: impl IntoIterator<Item = (f64, f64)>) -> Curve {
    points
        .into_iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect()
}

/// One panel of curves (one per demo, palette by index) over x in [0, 1].
fn panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    curves: &[(i64, Curve)],
    y: (f64, f64),
    diagonal: bool,
) -> Drawn {
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, CAPTION_PX))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..1.0, y.0..y.1)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(220, 220, 220))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .x_label_formatter(&|v| fmt_num(*v))
        .y_label_formatter(&|v| fmt_num(*v))
        .draw()?;
    if diagonal {
        chart.draw_series(LineSeries::new(
            [(0.0, 0.0), (1.0, 1.0)],
            RGBColor(150, 150, 150).stroke_width(1),
        ))?;
    }
    for (k, (id, c)) in curves.iter().enumerate() {
        let color = palette(k);
        chart
            .draw_series(LineSeries::new(c.iter().copied(), color.stroke_width(2)))?
            .label(format!("demo {id}"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
    }
    if diagonal && curves.len() <= 12 {
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    }
    Ok(())
}

/// Draw the alignment figure.
pub(crate) fn draw(input: &ReportInput) -> Drawn<String> {
    let Some(a) = &input.alignment else {
        return svg_figure((1200, 420), |_| Ok(()));
    };
    let warps: Vec<(i64, Curve)> = a
        .demos
        .iter()
        .map(|d| (d.id, finite(d.warp.iter().map(|p| (p[0], p[1])))))
        .collect();
    let before: Vec<(i64, Curve)> = a
        .demos
        .iter()
        .map(|d| {
            let pts = d.own_t.iter().copied().zip(d.tip_distance.iter().copied());
            (d.id, finite(pts))
        })
        .collect();
    let after: Vec<(i64, Curve)> = a
        .demos
        .iter()
        .map(|d| {
            let pts = d
                .aligned_t
                .iter()
                .copied()
                .zip(d.tip_distance.iter().copied());
            (d.id, finite(pts))
        })
        .collect();
    let (_, d1) = padded_range(before.iter().flat_map(|c| c.1.iter().map(|p| &p.1)), 0.05);
    let dist = (0.0, if d1 > 0.0 { d1 } else { 1.0 });
    let title = format!("Alignment: {}", a.method);
    svg_figure((1260, 440), |root| {
        let root = root.titled(&title, (FONT, CAPTION_PX + 2))?;
        let cols = root.split_evenly((1, 3));
        panel(
            &cols[0],
            "warps",
            ("own t", "aligned t"),
            &warps,
            (0.0, 1.0),
            true,
        )?;
        panel(
            &cols[1],
            "tip distance to final, before",
            ("own t", "distance (m)"),
            &before,
            dist,
            false,
        )?;
        panel(
            &cols[2],
            "tip distance to final, after",
            ("aligned t", "distance (m)"),
            &after,
            dist,
            false,
        )?;
        Ok(())
    })
}

/// Draw BIC against K.
pub(crate) fn draw_selection(input: &ReportInput) -> Drawn<String> {
    let Some(sel) = &input.selection else {
        return svg_figure((900, 420), |_| Ok(()));
    };
    let pts: Curve = finite(sel.scores.iter().map(|&(k, b)| (k as f64, b)));
    svg_figure((900, 420), |root| {
        let (k0, k1) = padded_range(pts.iter().map(|p| &p.0), 0.04);
        let (k0, k1) = if k1 > k0 {
            (k0, k1)
        } else {
            (k0 - 1.0, k1 + 1.0)
        };
        let (b0, b1) = padded_range(pts.iter().map(|p| &p.1), 0.08);
        let (b0, b1) = if b1 > b0 {
            (b0, b1)
        } else {
            (b0 - 1.0, b1 + 1.0)
        };
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "{} against K (chosen K = {})",
                    sel.criterion.to_uppercase(),
                    sel.chosen
                ),
                (FONT, CAPTION_PX),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(90)
            .build_cartesian_2d(k0..k1, b0..b1)?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(220, 220, 220))
            .x_desc("K (components)")
            .y_desc(sel.criterion.to_uppercase())
            .label_style((FONT, TICK))
            .axis_desc_style((FONT, LABEL))
            .x_label_formatter(&|v| fmt_num(*v))
            .y_label_formatter(&|v| fmt_num(*v))
            .draw()?;
        let line = palette(0);
        chart.draw_series(LineSeries::new(pts.iter().copied(), line.stroke_width(2)))?;
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, line.filled())))?;
        if let Some(&best) = pts.iter().find(|p| p.0 == sel.chosen as f64) {
            let mark = palette(3);
            chart.draw_series(std::iter::once(Circle::new(best, 8, mark.stroke_width(3))))?;
            chart.draw_series(LineSeries::new(
                [(best.0, b0), (best.0, b1)],
                mark.mix(0.6).stroke_width(1),
            ))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("K = {}", sel.chosen),
                (best.0, b1 - 0.06 * (b1 - b0)),
                (FONT, LABEL).into_font().color(&mark),
            )))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::{AlignmentInput, DemoTiming, SelectionInput};

    fn with_both() -> ReportInput {
        let mut input = ReportInput::example(12, 5, 3);
        input.alignment = Some(AlignmentInput {
            method: "landmarks".into(),
            demos: (0..3)
                .map(|d| {
                    let own: Vec<f64> = (0..21).map(|i| i as f64 / 20.0).collect();
                    let p = 1.0 + 0.3 * (d as f64 - 1.0);
                    let aligned: Vec<f64> = own.iter().map(|t| t.powf(p)).collect();
                    DemoTiming {
                        id: d + 1,
                        warp: own.iter().zip(&aligned).map(|(a, b)| [*a, *b]).collect(),
                        own_t: own.clone(),
                        aligned_t: aligned,
                        tip_distance: own.iter().map(|t| 0.2 * (1.0 - t)).collect(),
                    }
                })
                .collect(),
        });
        input.selection = Some(SelectionInput {
            criterion: "bic".into(),
            scores: vec![(2, 10.0), (3, 4.0), (4, f64::NAN), (5, 6.0)],
            chosen: 3,
        });
        input
    }

    #[test]
    fn both_figures_are_drawn_only_when_asked_for() {
        let none = ReportInput::example(12, 5, 3);
        assert!(extra(&none).is_empty());
        let both = with_both();
        let drawn = extra(&both);
        let names: Vec<&str> = drawn.iter().map(|d| d.0.name).collect();
        assert_eq!(names, ["alignment", "component_selection"]);
        let warps = drawn[0].1.as_ref().unwrap();
        assert!(warps.contains("demo 3") && warps.contains("landmarks"));
        let bic = drawn[1].1.as_ref().unwrap();
        assert!(bic.contains("chosen K = 3") && bic.contains("K = 3"));
        assert!(!bic.contains("NaN"));
    }
}
