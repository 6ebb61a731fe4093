//! The page of `stiffness simulate`: four controllers on a simulated arm.
//!
//! Figures (all SVG inline, drawn with the report's helpers):
//!
//! 1. `push_deviation`: the tip's distance from the undisturbed run while
//!    the tip is pushed, per controller, the pushes shaded;
//! 2. `contact_force`: the contact force against the obstacle over time;
//! 3. `precision_compliance`: per controller, the final-hold push deviation
//!    (precision: lower is better) against the exploration contact force
//!    (compliance: lower is better);
//! 4. `tracking_error`: the undisturbed tip's distance to the tip of the
//!    learned mean shape over time.

use std::fmt::Write as _;

use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::ReportError;
use crate::html::escape;
use crate::input::Row;
use crate::plot::{
    Area, Drawn, FONT, LABEL, TICK, draw_legend, fmt_num, padded_range, palette, svg_figure, ticks,
};

/// One push, for marking it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushMark {
    /// Start, seconds.
    pub start_s: f64,
    /// Duration, seconds.
    pub duration_s: f64,
    /// Force, N.
    pub force_n: f64,
}

/// What the page shows of one controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClosedLoopController {
    /// Its name (`learned`, `soft`, `stiff`, `mean`).
    pub name: String,
    /// Sample times, seconds (shared by the three series below).
    pub time_s: Vec<f64>,
    /// Undisturbed run: tip distance to the mean shape's tip, metres.
    pub tracking_error_m: Vec<f64>,
    /// Push run: tip distance to the undisturbed run's tip, metres.
    pub push_deviation_m: Vec<f64>,
    /// Obstacle run: contact force, N (empty: no obstacle).
    pub contact_force_n: Vec<f64>,
    /// Final-phase tip RMS of the undisturbed run, metres.
    pub final_tip_rms_m: f64,
    /// Peak deviation per push, metres.
    pub push_peak_deviation_m: Vec<f64>,
    /// Peak contact force, N.
    pub contact_peak_force_n: f64,
    /// Peak commanded angular acceleration, rad/s^2.
    pub peak_actuation: f64,
}

/// Everything the page is made from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClosedLoopInput {
    /// Heading.
    pub title: String,
    /// Duration of the task, seconds.
    pub task_s: f64,
    /// The pushes of the push run.
    pub pushes: Vec<PushMark>,
    /// The controllers run.
    pub controllers: Vec<ClosedLoopController>,
    /// The run's summary, as rows.
    pub summary: Vec<Row>,
}

fn check(input: &ClosedLoopInput) -> Result<(), ReportError> {
    if input.controllers.is_empty() {
        return Err(ReportError::invalid("controllers", "none given"));
    }
    if !(input.task_s.is_finite() && input.task_s > 0.0) {
        return Err(ReportError::invalid("task_s", "must be finite and > 0"));
    }
    for c in &input.controllers {
        let n = c.time_s.len();
        if n == 0 {
            return Err(ReportError::invalid(
                format!("controllers.{}.time_s", c.name),
                "no sample",
            ));
        }
        for (field, v) in [
            ("tracking_error_m", &c.tracking_error_m),
            ("push_deviation_m", &c.push_deviation_m),
        ] {
            if v.len() != n {
                return Err(ReportError::invalid(
                    format!("controllers.{}.{field}", c.name),
                    format!("{} values for {n} times", v.len()),
                ));
            }
        }
        if !c.contact_force_n.is_empty() && c.contact_force_n.len() != n {
            return Err(ReportError::invalid(
                format!("controllers.{}.contact_force_n", c.name),
                format!("{} values for {n} times", c.contact_force_n.len()),
            ));
        }
        let all = c
            .time_s
            .iter()
            .chain(&c.tracking_error_m)
            .chain(&c.push_deviation_m)
            .chain(&c.contact_force_n)
            .chain(&c.push_peak_deviation_m);
        if all.into_iter().any(|v| !v.is_finite()) {
            return Err(ReportError::invalid(
                format!("controllers.{}", c.name),
                "a value is not finite",
            ));
        }
    }
    Ok(())
}

fn colour(i: usize) -> RGBColor {
    palette(i)
}

/// A chart of one series per controller over time.
fn over_time(
    area: &Area<'_>,
    input: &ClosedLoopInput,
    title: &str,
    y_desc: &str,
    scale: f64,
    series: fn(&ClosedLoopController) -> &[f64],
    shade_pushes: bool,
) -> Drawn {
    let times: Vec<f64> = input
        .controllers
        .iter()
        .flat_map(|c| c.time_s.iter().copied())
        .collect();
    let (t0, t1) = padded_range(&times, 0.0);
    let values: Vec<f64> = input
        .controllers
        .iter()
        .flat_map(|c| series(c).iter().map(|v| v * scale))
        .collect();
    let (_, y1) = padded_range(&values, 0.06);
    let y1 = if y1 > 0.0 { y1 } else { 1.0 };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 17))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, 0.0..y1)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(220, 220, 220))
        .x_desc("time (s)")
        .y_desc(y_desc)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .x_label_formatter(&ticks((t0, t1), 10))
        .y_label_formatter(&ticks((0.0, y1), 10))
        .draw()?;
    if shade_pushes {
        for (k, p) in input.pushes.iter().enumerate() {
            let s = chart.draw_series(std::iter::once(Rectangle::new(
                [(p.start_s, 0.0), (p.start_s + p.duration_s, y1)],
                RGBColor(255, 200, 120).mix(0.35).filled(),
            )))?;
            if k == 0 {
                s.label("push on the tip").legend(|(x, y)| {
                    Rectangle::new(
                        [(x, y - 5), (x + 18, y + 5)],
                        RGBColor(255, 200, 120).mix(0.6).filled(),
                    )
                });
            }
        }
    }
    let end = input.task_s;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(end, 0.0), (end, y1)],
        RGBColor(120, 120, 120).stroke_width(1),
    )))?;
    for (i, c) in input.controllers.iter().enumerate() {
        let v = series(c);
        if v.is_empty() {
            continue;
        }
        let style = colour(i).stroke_width(if c.name == "learned" { 3 } else { 2 });
        chart
            .draw_series(LineSeries::new(
                c.time_s.iter().zip(v).map(|(t, y)| (*t, y * scale)),
                style,
            ))?
            .label(c.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

fn precision_compliance(area: &Area<'_>, input: &ClosedLoopInput) -> Drawn {
    let pts: Vec<(f64, f64, usize)> = input
        .controllers
        .iter()
        .enumerate()
        .map(|(i, c)| {
            (
                1000.0 * c.push_peak_deviation_m.last().copied().unwrap_or(0.0),
                c.contact_peak_force_n,
                i,
            )
        })
        .collect();
    let xs: Vec<f64> = pts.iter().map(|p| p.0).chain([0.0]).collect();
    let ys: Vec<f64> = pts.iter().map(|p| p.1).chain([0.0]).collect();
    let (_, x1) = padded_range(&xs, 0.15);
    let (_, y1) = padded_range(&ys, 0.15);
    let (x1, y1) = (
        if x1 > 0.0 { x1 } else { 1.0 },
        if y1 > 0.0 { y1 } else { 1.0 },
    );
    let mut chart = ChartBuilder::on(area)
        .caption("Precision against compliance", (FONT, 17))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x1, 0.0..y1)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(220, 220, 220))
        .x_desc("final-hold push: peak tip deviation (mm)")
        .y_desc("exploration obstacle: peak contact force (N)")
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .x_label_formatter(&ticks((0.0, x1), 8))
        .y_label_formatter(&ticks((0.0, y1), 8))
        .draw()?;
    for (x, y, i) in pts {
        let c = colour(i);
        let name = input.controllers[i].name.clone();
        chart
            .draw_series(std::iter::once(Circle::new((x, y), 7, c.filled())))?
            .label(name.clone())
            .legend(move |(a, b)| Circle::new((a + 9, b), 5, c.filled()));
        chart.draw_series(std::iter::once(Text::new(
            name,
            (x, y),
            (FONT, LABEL).into_font().color(&c),
        )))?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

/// The figure names of the page, in order.
pub const CLOSED_LOOP_FIGURES: [&str; 4] = [
    "push_deviation",
    "contact_force",
    "precision_compliance",
    "tracking_error",
];

fn draw_figure(input: &ClosedLoopInput, k: usize) -> Drawn<String> {
    svg_figure((1100, 440), |root| match k {
        0 => over_time(
            root,
            input,
            "Pushes on the tip: distance from the undisturbed run",
            "tip deviation (mm)",
            1000.0,
            |c| &c.push_deviation_m,
            true,
        ),
        1 => over_time(
            root,
            input,
            "Obstacle on the path: contact force",
            "contact force (N)",
            1.0,
            |c| &c.contact_force_n,
            false,
        ),
        2 => precision_compliance(root, input),
        _ => over_time(
            root,
            input,
            "No disturbance: tip distance to the learned mean shape's tip",
            "tip error (mm)",
            1000.0,
            |c| &c.tracking_error_m,
            false,
        ),
    })
}

fn caption(input: &ClosedLoopInput, k: usize) -> String {
    let pushes: Vec<String> = input
        .pushes
        .iter()
        .map(|p| {
            format!(
                "{} N at t = {} s for {} s",
                fmt_num(p.force_n),
                fmt_num(p.start_s),
                fmt_num(p.duration_s)
            )
        })
        .collect();
    match k {
        0 => format!(
            "The same run with the tip pushed ({}), shaded; the distance of its tip from the \
             undisturbed run's. A controller that is compliant during the exploration yields to \
             the first push; one that is stiff in the final hold barely moves under the last. The \
             grey line is the end of the task (the reference then holds its final shape).",
            if pushes.is_empty() {
                "no push".to_string()
            } else {
                pushes.join("; ")
            }
        ),
        1 => "The normal force between the arm and a fixed ball placed beside the mean tip path \
              during the exploration, cutting into it: a compliant arm presses less."
            .to_string(),
        2 => "Each controller as one point: how far the final-hold push moves the tip (precision, \
              lower is better) against how hard the arm presses on the exploration obstacle \
              (compliance, lower is better). No constant stiffness reaches the lower left corner; \
              the learned, time-varying one aims at it."
            .to_string(),
        _ => "Without disturbance, the tip's distance to the tip of the learned mean shape it \
              tracks; the final-phase RMS (t >= 0.8) is in the table."
            .to_string(),
    }
}

const STYLE: &str = "body{font-family:'DejaVu Sans',Verdana,sans-serif;max-width:1200px;margin:2em auto;\
padding:0 1em;color:#222;line-height:1.45}\
h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ccc;padding-bottom:.2em}\
figure{margin:1em 0}figure svg{max-width:100%;height:auto;display:block}\
figcaption{margin-top:.6em;color:#333}\
table{border-collapse:collapse;margin:.5em 0 1.5em}td,th{border:1px solid #ccc;padding:.25em .7em;\
text-align:left}th{background:#f2f2f2}td{font-family:'DejaVu Sans Mono',monospace}";

/// Validate `input` and render the page (self-contained HTML, figures inline).
///
/// # Errors
/// [`ReportError::Invalid`] for empty, mis-sized or non-finite input;
/// [`ReportError::Draw`] if the plotting library fails.
pub fn render_closed_loop(input: &ClosedLoopInput) -> Result<String, ReportError> {
    check(input)?;
    let title = escape(&input.title);
    let mut out = String::with_capacity(1 << 20);
    let _ = writeln!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>"
    );
    let _ = writeln!(
        out,
        "<p>The learned arm on a physics engine (rapier): every link tracks the learned mean \
         shape, with the learned time-varying gains (<code>learned</code>) or with constant \
         gains taken from the same model per link: its softest moment (<code>soft</code>), its \
         stiffest (<code>stiff</code>) and the time average (<code>mean</code>). The thesis: the \
         learned arm is compliant where the demonstrations varied (it yields to a push or an \
         obstacle during the exploration) and precise where they agreed (it holds the target \
         against a push at the end), which no constant stiffness achieves.</p>"
    );
    let _ = writeln!(
        out,
        "<table>\n<thead><tr><th>controller</th><th>final tip RMS (mm)</th>\
         <th>push peak deviation (mm)</th><th>contact peak force (N)</th>\
         <th>peak actuation (rad/s<sup>2</sup>)</th></tr></thead>\n<tbody>"
    );
    for c in &input.controllers {
        let pushes: Vec<String> = c
            .push_peak_deviation_m
            .iter()
            .map(|d| fmt_num(1000.0 * d))
            .collect();
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&c.name),
            fmt_num(1000.0 * c.final_tip_rms_m),
            pushes.join(", "),
            fmt_num(c.contact_peak_force_n),
            fmt_num(c.peak_actuation)
        );
    }
    let _ = writeln!(out, "</tbody>\n</table>");
    for (k, name) in CLOSED_LOOP_FIGURES.iter().enumerate() {
        let svg = draw_figure(input, k).map_err(|e| ReportError::Draw {
            figure: (*name).to_string(),
            message: e.0,
        })?;
        let _ = writeln!(
            out,
            "<section id=\"{name}\">\n<h2>Figure {}.</h2>\n<figure>\n{svg}<figcaption>{}</figcaption>\n\
             </figure>\n</section>",
            k + 1,
            escape(&caption(input, k))
        );
    }
    let _ = writeln!(
        out,
        "<section id=\"numbers\">\n<h2>The summary</h2>\n<table>\n<tbody>"
    );
    for r in &input.summary {
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td></tr>",
            escape(&r.name),
            escape(&r.value)
        );
    }
    let _ = writeln!(out, "</tbody>\n</table>\n</section>\n</body>\n</html>");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controller(name: &str, scale: f64) -> ClosedLoopController {
        let t: Vec<f64> = (0..50).map(|k| 0.02 * f64::from(k)).collect();
        ClosedLoopController {
            name: name.into(),
            tracking_error_m: t.iter().map(|x| 0.001 * scale * x).collect(),
            push_deviation_m: t
                .iter()
                .map(|x| 0.01 * scale * (3.0 * x).sin().abs())
                .collect(),
            contact_force_n: t.iter().map(|x| scale * x).collect(),
            time_s: t,
            final_tip_rms_m: 0.001 * scale,
            push_peak_deviation_m: vec![0.01 * scale, 0.002 * scale],
            contact_peak_force_n: scale,
            peak_actuation: 10.0 * scale,
        }
    }

    fn input() -> ClosedLoopInput {
        ClosedLoopInput {
            title: "t<1>".into(),
            task_s: 0.9,
            pushes: vec![PushMark {
                start_s: 0.3,
                duration_s: 0.1,
                force_n: 1.0,
            }],
            controllers: vec![controller("learned", 1.0), controller("soft", 2.0)],
            summary: vec![Row::new("a", 1)],
        }
    }

    #[test]
    fn renders_every_figure_and_escapes() {
        let html = render_closed_loop(&input()).expect("renders");
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.contains("t&lt;1&gt;"));
        for name in CLOSED_LOOP_FIGURES {
            assert!(html.contains(&format!("id=\"{name}\"")), "{name}");
        }
        assert_eq!(html.matches("<svg").count(), 4);
    }

    #[test]
    fn bad_input_names_the_field() {
        let mut bad = input();
        bad.controllers[1].push_deviation_m.pop();
        let e = render_closed_loop(&bad).expect_err("mis-sized");
        assert!(
            e.to_string().contains("controllers.soft.push_deviation_m"),
            "{e}"
        );
        let mut bad = input();
        bad.controllers[0].contact_force_n[3] = f64::NAN;
        assert!(render_closed_loop(&bad).is_err());
        let mut bad = input();
        bad.controllers.clear();
        assert!(render_closed_loop(&bad).is_err());
    }
}
