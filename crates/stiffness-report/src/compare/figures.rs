//! The compare page's figures: the two runs' stiffness maps and their
//! difference, and their curves overlaid (run A solid, run B dashed).

use plotters::prelude::*;
use ts_grid::Grid;

use super::grid::CommonGrid;
use super::{CompareInput, OnGrid};
use crate::colormap::ColorScale;
use crate::figures::curves::{Curve, CurvesPanel, LegendKey, curves_panel};
use crate::figures::heat::{HeatSpec, heatmap_panel};
use crate::figures::proximal::{SPLIT, half_mean_of};
use crate::plot::{CAPTION, Drawn, palette, svg_figure};

/// What the figures are drawn from: the input and both runs on the common grid.
pub(crate) struct Maps<'m> {
    pub input: &'m CompareInput,
    pub grid: &'m CommonGrid,
    pub a: &'m OnGrid,
    pub b: &'m OnGrid,
    pub kp_t_difference: &'m Grid<f64>,
    pub kp_s_difference: &'m Grid<f64>,
}

/// One figure of the page.
pub(crate) struct Spec {
    /// File stem.
    pub name: &'static str,
    /// Heading.
    pub title: &'static str,
    /// Text under it.
    pub caption: fn(&CompareInput, &CommonGrid) -> String,
    /// Draws the SVG.
    pub draw: fn(&Maps<'_>) -> Drawn<String>,
}

/// The figures, in page order (the names of [`super::COMPARE_FIGURES`]).
pub(crate) const FIGURES: [Spec; 4] = [
    Spec {
        name: "kp_t_norm_difference",
        title: "kp_t_norm: stiffness along time, A, B and B − A",
        caption: |input, grid| map_caption(input, grid, "kp_t_norm", "the time-directed system"),
        draw: |m| {
            difference_figure(
                m,
                ("kp_t_norm", "1/s²"),
                (&m.a.kp_t_norm, &m.b.kp_t_norm),
                m.kp_t_difference,
            )
        },
    },
    Spec {
        name: "kp_s_norm_difference",
        title: "kp_s_norm: stiffness along the arm, A, B and B − A",
        caption: |input, grid| {
            map_caption(input, grid, "kp_s_norm", "the arm-index-directed system")
        },
        draw: |m| {
            difference_figure(
                m,
                ("kp_s_norm", m.input.kp_s_unit.as_str()),
                (&m.a.kp_s_norm, &m.b.kp_s_norm),
                m.kp_s_difference,
            )
        },
    },
    Spec {
        name: "proximal_distal",
        title: "Proximal and distal stiffness over time, both runs",
        caption: proximal_caption,
        draw: proximal_figure,
    },
    Spec {
        name: "joint_stiffness",
        title: "Stiffness of each joint variable, both runs",
        caption: joints_caption,
        draw: joints_figure,
    },
];

/// Ratio of largest to smallest value above which a map uses a log colour scale.
const LOG_RATIO: f64 = 100.0;

fn map_caption(input: &CompareInput, grid: &CommonGrid, name: &str, system: &str) -> String {
    format!(
        "{name}, the norm of the stiffness Kp of {system}, over task time t (horizontal) and arm \
position s (vertical; 0 = base, 1 = tip). Left: run A ({a}); middle: run B ({b}), both on one \
colour scale (a log scale when the values span more than a factor of 100), so equal colours are \
equal stiffness. Right: B − A at every grid point, blue where B is more compliant than A, red \
where it is stiffer, white where they agree; the colour bar is symmetric about 0. {grid}",
        a = input.a.name,
        b = input.b.name,
        grid = super::page::grid_sentence(grid),
    )
}

/// The three panels of one norm: A, B on a shared scale, B - A diverging.
fn difference_figure(
    m: &Maps<'_>,
    (name, unit): (&str, &str),
    (a, b): (&Grid<f64>, &Grid<f64>),
    diff: &Grid<f64>,
) -> Drawn<String> {
    let axes = (m.grid.t.as_slice(), m.grid.s.as_slice());
    svg_figure((1740, 470), |root| {
        let cells = root.split_evenly((1, 3));
        let shared = ColorScale::auto(a.iter().chain(b.iter()), LOG_RATIO);
        let bar = format!("{name} ({unit})");
        let title_a = format!("run A: {name}");
        let title_b = format!("run B: {name}");
        let diff_bar = format!("B − A ({unit})");
        let panels = [
            (title_a.as_str(), a, shared, bar.as_str()),
            (title_b.as_str(), b, shared, bar.as_str()),
            (
                "B − A",
                diff,
                ColorScale::diverging(diff.iter()),
                diff_bar.as_str(),
            ),
        ];
        for (area, (title, values, scale, bar_label)) in cells.iter().zip(panels) {
            let spec = HeatSpec {
                title,
                values,
                scale,
                bar_label,
                seconds: None,
            };
            heatmap_panel(area, axes, &spec, |_| Ok(()))?;
        }
        Ok(())
    })
}

/// The ends of exploration of both runs (one line when they agree).
fn explore_ends(m: &Maps<'_>) -> Vec<f64> {
    let mut ends: Vec<f64> = [m.input.a.explore_end, m.input.b.explore_end]
        .into_iter()
        .flatten()
        .collect();
    ends.dedup_by(|x, y| (*x - *y).abs() < 1e-9);
    ends
}

/// The legend keys of the line styles.
fn run_keys() -> Vec<LegendKey> {
    let grey = RGBColor(60, 60, 60);
    vec![
        LegendKey {
            label: "run A (solid)".into(),
            color: grey,
            dashed: false,
        },
        LegendKey {
            label: "run B (dashed)".into(),
            color: grey,
            dashed: true,
        },
    ]
}

fn proximal_caption(input: &CompareInput, _: &CommonGrid) -> String {
    format!(
        "The mean stiffness of the proximal half of the arm (s < 0.5, near the base, blue) and of \
the distal half (s ≥ 0.5, near the tip, red) over the task, run A ({a}) solid and run B ({b}) \
dashed. Left: kp_t_norm (time-directed system); right: kp_s_norm (arm-index-directed system). \
Where a dashed line leaves its solid one, the runs disagree on how stiff that half is then. The \
dashed vertical line marks the believed end of the exploration phase (one per run when they \
differ).",
        a = input.a.name,
        b = input.b.name,
    )
}

fn proximal_figure(m: &Maps<'_>) -> Drawn<String> {
    let s = &m.grid.s;
    let halves = |g: &Grid<f64>| {
        [
            half_mean_of(g, s, |x| x < SPLIT),
            half_mean_of(g, s, |x| x >= SPLIT),
        ]
    };
    let unit_s = format!("mean kp_s_norm ({})", m.input.kp_s_unit);
    let systems = [
        (
            "kp_t_norm: along time",
            "mean kp_t_norm (1/s²)",
            halves(&m.a.kp_t_norm),
            halves(&m.b.kp_t_norm),
        ),
        (
            "kp_s_norm: along the arm",
            unit_s.as_str(),
            halves(&m.a.kp_s_norm),
            halves(&m.b.kp_s_norm),
        ),
    ];
    svg_figure((1400, 460), |root| {
        let cells = root.split_evenly((1, 2));
        for (k, (area, (title, y_desc, a, b))) in cells.iter().zip(&systems).enumerate() {
            let mut curves = Vec::new();
            for (h, half) in ["proximal (s < 0.5)", "distal (s ≥ 0.5)"]
                .iter()
                .enumerate()
            {
                let color = palette(if h == 0 { 0 } else { 3 });
                for (run, dashed) in [(a, false), (b, true)] {
                    if let Some(values) = &run[h] {
                        curves.push(Curve {
                            label: (k == 0 && !dashed).then(|| (*half).to_string()),
                            values,
                            color,
                            dashed,
                        });
                    }
                }
            }
            curves_panel(
                area,
                &CurvesPanel {
                    title,
                    title_size: CAPTION,
                    y_desc,
                    grid_t: &m.grid.t,
                    explore_ends: explore_ends(m),
                    curves,
                    keys: if k == 0 { run_keys() } else { Vec::new() },
                    legend: (k == 0).then_some(SeriesLabelPosition::UpperLeft),
                },
            )?;
        }
        Ok(())
    })
}

fn joints_caption(input: &CompareInput, _: &CommonGrid) -> String {
    format!(
        "The diagonal entries of Kp, one colour per joint variable, averaged over the proximal half \
(s < 0.5, left) and the distal half (s ≥ 0.5, right) of the arm; top row the time-directed \
system, bottom row the arm-index-directed one. Run A ({a}) solid, run B ({b}) dashed: this shows \
which joint variable a change of settings stiffens or softens, which the norms of the figures \
above hide.",
        a = input.a.name,
        b = input.b.name,
    )
}

/// One half of the arm: its caption and which s it keeps.
type Half = (&'static str, fn(f64) -> bool);

fn joints_figure(m: &Maps<'_>) -> Drawn<String> {
    let s = &m.grid.s;
    let names = &m.input.joint_names;
    let unit_s = format!("diagonal of Kp ({})", m.input.kp_s_unit);
    let rows = [
        (
            "time-directed",
            &m.a.kp_t_diag,
            &m.b.kp_t_diag,
            "diagonal of Kp (1/s²)",
        ),
        (
            "arm-index-directed",
            &m.a.kp_s_diag,
            &m.b.kp_s_diag,
            unit_s.as_str(),
        ),
    ];
    let halves: [Half; 2] = [
        ("proximal (s < 0.5)", |x| x < SPLIT),
        ("distal (s ≥ 0.5)", |x| x >= SPLIT),
    ];
    svg_figure((1400, 760), |root| {
        let cells = root.split_evenly((2, 2));
        for (r, (system, a, b, y_desc)) in rows.iter().enumerate() {
            for (c, (half, keep)) in halves.iter().enumerate() {
                let Some(area) = cells.get(2 * r + c) else {
                    continue;
                };
                let first = r == 0 && c == 0;
                let means = |d: &[Grid<f64>]| -> Vec<Option<Vec<f64>>> {
                    d.iter().map(|g| half_mean_of(g, s, keep)).collect()
                };
                let (ma, mb) = (means(a.as_slice()), means(b.as_slice()));
                let mut curves = Vec::new();
                for (k, name) in names.iter().enumerate() {
                    for (run, dashed) in [(&ma, false), (&mb, true)] {
                        if let Some(Some(values)) = run.get(k) {
                            curves.push(Curve {
                                label: (first && !dashed).then(|| name.clone()),
                                values,
                                color: palette(k),
                                dashed,
                            });
                        }
                    }
                }
                let title = if a.is_empty() && b.is_empty() {
                    format!("{system}, {half}: not given")
                } else {
                    format!("{system}, {half}")
                };
                curves_panel(
                    area,
                    &CurvesPanel {
                        title: &title,
                        title_size: CAPTION - 2,
                        y_desc,
                        grid_t: &m.grid.t,
                        explore_ends: explore_ends(m),
                        curves,
                        keys: if first { run_keys() } else { Vec::new() },
                        legend: first.then_some(SeriesLabelPosition::UpperLeft),
                    },
                )?;
            }
        }
        Ok(())
    })
}
