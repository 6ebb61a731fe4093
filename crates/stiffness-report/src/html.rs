//! The HTML page: text, inline SVG figures and the tables of numbers.

use std::fmt::Write as _;

use crate::figures::FigureSpec;
use crate::input::{ReportInput, Row};
use crate::validate::Notes;

/// Escape text for HTML content and attribute values.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Longest text shown for one value in a table.
const MAX_CELL: usize = 160;

fn cut(s: &str) -> String {
    if s.chars().count() <= MAX_CELL {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(MAX_CELL).collect();
        t.push('…');
        t
    }
}

fn table(out: &mut String, caption: &str, rows: &[Row]) {
    let _ = writeln!(out, "<h3>{}</h3>", escape(caption));
    if rows.is_empty() {
        let _ = writeln!(out, "<p class=\"note\">None given.</p>");
        return;
    }
    let _ = writeln!(
        out,
        "<table>\n<thead><tr><th>name</th><th>value</th></tr></thead>\n<tbody>"
    );
    for row in rows {
        let key = if row.name.is_empty() {
            "(value)"
        } else {
            row.name.as_str()
        };
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td></tr>",
            escape(key),
            escape(&cut(&row.value))
        );
    }
    let _ = writeln!(out, "</tbody>\n</table>");
}

/// The page style, shared by every page of the crate.
pub(crate) const STYLE: &str = "body{font-family:'DejaVu Sans',Verdana,sans-serif;max-width:1200px;margin:2em auto;\
padding:0 1em;color:#222;line-height:1.45}\
h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ccc;padding-bottom:.2em}\
figure{margin:1em 0}figure svg{max-width:100%;height:auto;display:block}\
figcaption{margin-top:.6em;color:#333}\
table{border-collapse:collapse;margin:.5em 0 1.5em}td,th{border:1px solid #ccc;padding:.25em .7em;\
text-align:left}th{background:#f2f2f2}td:last-child{font-family:'DejaVu Sans Mono',monospace}\
.warnings{background:#fde8e8;border:1px solid #d08080;padding:.5em 1em}\
.notes{background:#fff6e0;border:1px solid #e0c080;padding:.5em 1em}.note{color:#666}\
nav ol{columns:2}";

/// Assemble the page from the rendered figures (in [`crate::figures::FIGURES`] order).
pub(crate) fn page(
    input: &ReportInput,
    notes: &Notes,
    warnings: &[String],
    figures: &[(&FigureSpec, String)],
) -> String {
    let title = escape(&input.title);
    let mut out =
        String::with_capacity(figures.iter().map(|(_, s)| s.len()).sum::<usize>() + 16_384);
    let _ = writeln!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>"
    );
    if !warnings.is_empty() {
        let _ = writeln!(
            out,
            "<div class=\"warnings\" id=\"warnings\"><p><strong>Warnings.</strong> Read these \
             before the figures:</p><ul>"
        );
        for w in warnings {
            let _ = writeln!(out, "<li>{}</li>", escape(w));
        }
        let _ = writeln!(out, "</ul></div>");
    }
    let _ = writeln!(
        out,
        "<p>This report shows what a soft continuum arm learned from {n} demonstrations of a task: \
         how stiff each part of the arm should be at each moment. The recorded arm shapes are \
         turned into joint variables over task time t (0 = start, 1 = end; the mean duration is \
         {dur} s) and arm position s (0 = base, 1 = tip), encoded in a Gaussian mixture model, and \
         read back by Gaussian mixture regression as a mean and a variability at every (t, s). A \
         linear quadratic regulator that follows the mean while penalising effort then sets the \
         stiffness. The rule of thumb for every figure: <strong>where the demonstrations agree \
         (low variability), the arm is stiff; where they vary, it is compliant.</strong></p>",
        n = input.demos.len(),
        dur = crate::plot::fmt_num(input.duration_s),
    );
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
        "<li><a href=\"#numbers\">The numbers and settings</a></li>\n</ol></nav>"
    );
    if !input.warnings.is_empty() {
        let _ = writeln!(
            out,
            "<div class=\"notes warnings\"><p><strong>Warnings of the run.</strong></p><ul>"
        );
        for w in &input.warnings {
            let _ = writeln!(out, "<li>{}</li>", escape(w));
        }
        let _ = writeln!(out, "</ul></div>");
    }
    if !notes.items.is_empty() {
        let _ = writeln!(
            out,
            "<div class=\"notes\"><p><strong>Notes on the input.</strong> Some values could not \
             be drawn and were left out of the figures:</p><ul>"
        );
        for item in &notes.items {
            let _ = writeln!(out, "<li>{}</li>", escape(item));
        }
        let _ = writeln!(out, "</ul></div>");
    }
    for (k, (spec, svg)) in figures.iter().enumerate() {
        let _ = writeln!(
            out,
            "<section id=\"{name}\">\n<h2>Figure {num}. {title}</h2>\n<figure>\n{svg}\
             <figcaption>{caption} <a href=\"figures/{name}.svg\">(SVG file)</a></figcaption>\n\
             </figure>\n</section>",
            name = spec.name,
            num = k + 1,
            title = escape(spec.title),
            caption = escape(&(spec.caption)(input)),
        );
    }
    let _ = writeln!(
        out,
        "<section id=\"numbers\">\n<h2>The numbers and settings</h2>\n<p>The summary of the run \
         (as in summary.json; lengths in metres, times in seconds) and the settings it used.</p>"
    );
    table(&mut out, "Summary", &input.summary);
    table(&mut out, "Settings", &input.settings);
    let _ = writeln!(out, "</section>\n</body>\n</html>");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escape_handles_markup() {
        assert_eq!(escape("a<b>&\"'"), "a&lt;b&gt;&amp;&quot;&#39;");
    }

    #[test]
    fn long_values_are_cut_and_everything_is_escaped() {
        let mut out = String::new();
        let rows = [Row::new("a<b", "y".repeat(500)), Row::new("", 3)];
        table(&mut out, "T", &rows);
        assert!(out.contains("<td>a&lt;b</td>"));
        assert!(out.contains(&format!("<td>{}…</td>", "y".repeat(MAX_CELL))));
        assert!(out.contains("<td>(value)</td><td>3</td>"));
        let mut empty = String::new();
        table(&mut empty, "T", &[]);
        assert!(empty.contains("None given."));
    }
}
