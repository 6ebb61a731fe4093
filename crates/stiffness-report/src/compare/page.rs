//! The compare page: the runs, the differences in numbers, the figures and
//! the two summaries and settings side by side.

use std::fmt::Write as _;

use super::figures::Spec;
use super::grid::{AxisSource, CommonGrid, MapDifference};
use super::{Cell, CompareInput, CompareRow, Comparison};
use crate::html::{STYLE, escape};

/// Extra rules of the compare page: highlighted rows, the two-run header.
const COMPARE_STYLE: &str = "tr.differs td{background:#fff1c2}tr.timing td{color:#777}\
tr.missing td{background:#e8effc}td.num{text-align:right}code{font-size:.95em}\
.legend span{display:inline-block;padding:0 .5em;margin-right:.6em;border:1px solid #ccc}";

/// [`crate::sig4`], with a zero of either sign printed as `0`.
pub(crate) fn sig4(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    crate::sig4(v)
}

/// A signed difference: `+x` or `-x`, `0` for none.
fn signed(v: f64) -> String {
    if v > 0.0 {
        format!("+{}", sig4(v))
    } else {
        sig4(v)
    }
}

fn cell(c: &Cell) -> String {
    match c {
        Cell::Missing => "—".into(),
        Cell::Number(v) => sig4(*v),
        Cell::Text(t) => t.clone(),
    }
}

/// The difference column: `b - a` and, when a is not 0, relative to |a|.
fn difference_text(row: &CompareRow) -> String {
    match (row.difference(), &row.a) {
        (Some(0.0), _) => "0".into(),
        (Some(d), Cell::Number(a)) if *a != 0.0 => {
            let rel = 100.0 * d / a.abs();
            if rel.is_finite() {
                format!("{} ({:+.3} %)", signed(d), rel)
                    .replace(".000 %", " %")
                    .replace("(+-", "(-")
            } else {
                signed(d)
            }
        }
        (Some(d), _) => signed(d),
        (None, _) if row.differs() => "differs".into(),
        (None, _) => String::new(),
    }
}

/// Longest text shown for one value in a table.
const MAX_CELL: usize = 120;

fn cut(s: &str) -> String {
    if s.chars().count() <= MAX_CELL {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(MAX_CELL).collect();
        t.push('…');
        t
    }
}

/// How many rows differ, timings not counted.
fn differing(rows: &[CompareRow]) -> usize {
    rows.iter().filter(|r| !r.timing && r.differs()).count()
}

fn side_by_side(out: &mut String, id: &str, caption: &str, rows: &[CompareRow]) {
    let _ = writeln!(out, "<h3 id=\"{id}\">{}</h3>", escape(caption));
    if rows.is_empty() {
        let _ = writeln!(out, "<p class=\"note\">None given.</p>");
        return;
    }
    let n = differing(rows);
    let _ = writeln!(
        out,
        "<p>{n} of {} values differ{}; those rows are highlighted{}.</p>",
        rows.iter().filter(|r| !r.timing).count(),
        if rows.iter().any(|r| r.timing) {
            " (wall-clock timings, in grey, not counted)"
        } else {
            ""
        },
        if rows
            .iter()
            .any(|r| matches!(r.a, Cell::Missing) || matches!(r.b, Cell::Missing))
        {
            ", a value only one run has in blue"
        } else {
            ""
        }
    );
    let _ = writeln!(
        out,
        "<table>\n<thead><tr><th>name</th><th>run A</th><th>run B</th><th>B − A</th></tr></thead>\n<tbody>"
    );
    for row in rows {
        let class = if row.timing {
            " class=\"timing\""
        } else if matches!(row.a, Cell::Missing) || matches!(row.b, Cell::Missing) {
            " class=\"missing\""
        } else if row.differs() {
            " class=\"differs\""
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "<tr{class}><td>{}</td><td>{}</td><td>{}</td><td class=\"num\">{}</td></tr>",
            escape(&row.name),
            escape(&cut(&cell(&row.a))),
            escape(&cut(&cell(&row.b))),
            escape(&difference_text(row)),
        );
    }
    let _ = writeln!(out, "</tbody>\n</table>");
}

/// One sentence on the grid the maps are compared on.
pub(crate) fn grid_sentence(grid: &CommonGrid) -> String {
    let axis = |name: &str, n: usize, from: AxisSource| match from {
        AxisSource::Both => format!("{n} values of {name} (both runs')"),
        AxisSource::A => format!("{n} values of {name} (run A's; run B resampled)"),
        AxisSource::B => format!("{n} values of {name} (run B's; run A resampled)"),
    };
    let how = if grid.resamples_a() || grid.resamples_b() {
        " A run whose grid differs is resampled onto it by bilinear interpolation in (t, s), \
exact at the grid points the runs share."
    } else {
        " Both runs were learned on this grid: nothing is interpolated."
    };
    format!(
        "The maps are compared on {} x {} grid points: {} and {}.{how}",
        grid.t.len(),
        grid.s.len(),
        axis("t", grid.t.len(), grid.t_from),
        axis("s", grid.s.len(), grid.s_from),
    )
}

fn numbers_row(out: &mut String, name: &str, d: &MapDifference) {
    let _ = writeln!(
        out,
        "<tr><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>\
         <td class=\"num\">{}</td><td class=\"num\">{}</td><td>t = {}, s = {}</td>\
         <td class=\"num\">{}</td></tr>",
        escape(name),
        sig4(d.mean_a),
        sig4(d.mean_b),
        sig4(d.mean_abs),
        sig4(d.max_abs),
        sig4(d.max_at[0]),
        sig4(d.max_at[1]),
        if d.mean_a != 0.0 {
            format!("{:+.1} %", 100.0 * (d.mean_b - d.mean_a) / d.mean_a.abs())
        } else {
            "—".into()
        },
    );
}

/// Assemble the page.
pub(crate) fn page(
    input: &CompareInput,
    comparison: &Comparison,
    figures: &[(&Spec, String)],
) -> String {
    let title = escape(&input.title);
    let mut out =
        String::with_capacity(figures.iter().map(|(_, s)| s.len()).sum::<usize>() + 32_768);
    let _ = writeln!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n<style>{STYLE}{COMPARE_STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>"
    );
    let _ = writeln!(
        out,
        "<p><strong>Run A</strong>: <code>{}</code><br><strong>Run B</strong>: <code>{}</code></p>",
        escape(&input.a.name),
        escape(&input.b.name)
    );
    if !input.warnings.is_empty() {
        let _ = writeln!(
            out,
            "<div class=\"warnings\" id=\"warnings\"><p><strong>Read these before the \
             figures:</strong></p><ul>"
        );
        for w in &input.warnings {
            let _ = writeln!(out, "<li>{}</li>", escape(w));
        }
        let _ = writeln!(out, "</ul></div>");
    }
    let (ns, nt) = (differing(&input.settings), differing(&input.summary));
    let _ = writeln!(
        out,
        "<p>Two learning runs side by side: how stiff each part of the arm (s, 0 = base, 1 = tip) \
         is at each moment of the task (t, 0 = start, 1 = end) in each, and where they differ. \
         Differences are always B − A. {ns} setting{} and {nt} summary value{} differ (the tables \
         at the end, highlighted). {}</p>",
        if ns == 1 { "" } else { "s" },
        if nt == 1 { "" } else { "s" },
        escape(&grid_sentence(&comparison.grid)),
    );
    let _ = writeln!(
        out,
        "<h2 id=\"numbers\">The differences in numbers</h2>\n<table>\n<thead><tr><th>map</th>\
         <th>mean over the grid, A</th><th>mean, B</th><th>mean |B − A|</th><th>largest |B − A|</th>\
         <th>where the largest is</th><th>B vs A (mean)</th></tr></thead>\n<tbody>"
    );
    numbers_row(&mut out, "kp_t_norm", &comparison.kp_t_norm);
    numbers_row(&mut out, "kp_s_norm", &comparison.kp_s_norm);
    let _ = writeln!(out, "</tbody>\n</table>");
    let _ = writeln!(out, "<nav><ol>");
    for (k, (spec, _)) in figures.iter().enumerate() {
        let _ = writeln!(
            out,
            "<li><a href=\"#{}\">Figure {}. {}</a></li>",
            spec.name,
            k + 1,
            escape(spec.title)
        );
    }
    let _ = writeln!(
        out,
        "<li><a href=\"#summaries\">The two summaries</a></li>\n\
         <li><a href=\"#settings\">The two settings</a></li>\n</ol></nav>"
    );
    for (k, (spec, svg)) in figures.iter().enumerate() {
        let _ = writeln!(
            out,
            "<section id=\"{name}\">\n<h2>Figure {num}. {title}</h2>\n<figure>\n{svg}\
             <figcaption>{caption} <a href=\"figures/{name}.svg\">(SVG file)</a></figcaption>\n\
             </figure>\n</section>",
            name = spec.name,
            num = k + 1,
            title = escape(spec.title),
            caption = escape(&(spec.caption)(input, &comparison.grid)),
        );
    }
    let _ = writeln!(
        out,
        "<section id=\"tables\">\n<h2>The summaries and settings</h2>\n<p>Each run's \
         summary.json (lengths in metres, times in seconds; nested keys with dots) and the \
         settings it was learned with, side by side.</p>"
    );
    side_by_side(&mut out, "summaries", "The two summaries", &input.summary);
    side_by_side(&mut out, "settings", "The two settings", &input.settings);
    let _ = writeln!(out, "</section>\n</body>\n</html>");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_differences_signed() {
        assert_eq!(sig4(0.44546377083935695), "0.4455");
        assert_eq!(sig4(25.0), "25");
        assert_eq!(sig4(1.5e-7), "1.500e-7");
        assert_eq!(sig4(0.0), "0");
        let row = CompareRow::new("x", Cell::Number(2.0), Cell::Number(2.5));
        assert_eq!(difference_text(&row), "+0.5 (+25 %)");
        let row = CompareRow::new("x", Cell::Number(2.0), Cell::Number(1.5));
        assert_eq!(difference_text(&row), "-0.5 (-25 %)");
        let row = CompareRow::new("x", Cell::Text("a".into()), Cell::Text("a".into()));
        assert_eq!(difference_text(&row), "");
        let row = CompareRow::new("x", Cell::Text("a".into()), Cell::Missing);
        assert_eq!(difference_text(&row), "differs");
    }

    #[test]
    fn the_numbers_row_puts_each_value_under_its_heading() {
        let d = MapDifference {
            max_abs: 3.5,
            mean_abs: 0.25,
            max_at: [0.75, 0.5],
            mean_a: 2.0,
            mean_b: 2.5,
        };
        let mut out = String::new();
        numbers_row(&mut out, "kp", &d);
        let cells: Vec<&str> = out
            .split("<td")
            .skip(1)
            .map(|c| c.split('>').nth(1).unwrap_or("").trim_end_matches("</td"))
            .collect();
        assert_eq!(
            cells,
            [
                "kp",
                "2",
                "2.5",
                "0.25",
                "3.5",
                "t = 0.75, s = 0.5",
                "+25.0 %"
            ],
            "{out}"
        );
    }

    #[test]
    fn tables_highlight_differences_and_escape() {
        let rows = vec![
            CompareRow::new("same", Cell::Number(1.0), Cell::Number(1.0)),
            CompareRow::new("<k>", Cell::Number(1.0), Cell::Number(2.0)),
            CompareRow {
                timing: true,
                ..CompareRow::new("learn_seconds", Cell::Number(1.0), Cell::Number(3.0))
            },
            CompareRow::new("only_a", Cell::Text("x".into()), Cell::Missing),
        ];
        let mut out = String::new();
        side_by_side(&mut out, "s", "S", &rows);
        assert!(out.contains("2 of 3 values differ"), "{out}");
        assert!(out.contains("<tr class=\"differs\"><td>&lt;k&gt;</td>"));
        assert!(out.contains("<tr class=\"timing\"><td>learn_seconds"));
        assert!(out.contains("<tr class=\"missing\"><td>only_a"));
        assert!(out.contains("<tr><td>same</td>"));
    }
}
