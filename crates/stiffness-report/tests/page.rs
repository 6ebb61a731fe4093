//! The HTML page: every figure inline, the tables, escaping, size.

use stiffness_report::{FIGURE_NAMES, ReportInput, Row, render};

#[test]
fn html_has_every_figure_inline_and_identical_to_the_files() {
    let input = ReportInput::example(30, 10, 4);
    let report = render(&input).expect("renders");
    let html = &report.html;
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    assert_eq!(html.matches("<svg").count(), FIGURE_NAMES.len());
    for ((path, bytes), name) in report.files.iter().zip(FIGURE_NAMES) {
        assert_eq!(path, &format!("figures/{name}.svg"));
        assert!(
            html.contains(&format!("<section id=\"{name}\">")),
            "{name} missing"
        );
        let svg = std::str::from_utf8(bytes).expect("UTF-8");
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(
            html.contains(svg),
            "inline SVG of {name} differs from its file"
        );
    }
    // Self-contained: no script, no external resource (links to the SVG files only).
    assert!(!html.contains("<script"));
    assert!(
        !html.contains("http://")
            || html.matches("http://").count()
                == html.matches("xmlns=\"http://www.w3.org/2000/svg\"").count()
    );
    assert!(!html.contains("https://"));
}

#[test]
fn summary_and_settings_become_tables() {
    let mut input = ReportInput::example(10, 5, 2);
    input.summary = vec![
        Row::new("fit_rmse", 0.0016),
        Row::new("nested.k", 3),
        Row::new("tag", "<b>"),
    ];
    input.settings = Vec::new();
    let report = render(&input).expect("renders");
    assert!(report.html.contains("<td>fit_rmse</td><td>0.0016</td>"));
    assert!(report.html.contains("<td>nested.k</td><td>3</td>"));
    assert!(report.html.contains("<td>tag</td><td>&lt;b&gt;</td>"));
    assert!(report.html.contains("None given."));
}

#[test]
fn title_is_escaped() {
    let mut input = ReportInput::example(10, 5, 2);
    input.title = "A & B <script>".to_string();
    let report = render(&input).expect("renders");
    assert!(
        report
            .html
            .contains("<title>A &amp; B &lt;script&gt;</title>")
    );
    assert!(!report.html.contains("<script>"));
}

#[test]
fn pipeline_sized_page_stays_small() {
    let report = render(&ReportInput::example(100, 50, 8)).expect("renders");
    let mb = report.html.len() as f64 / 1e6;
    assert!(mb < 4.0, "report.html is {mb:.2} MB");
}

#[test]
fn warnings_are_listed_escaped_at_the_top_and_absent_without_any() {
    let mut input = ReportInput::example(10, 5, 2);
    let quiet = render(&input).expect("renders").html;
    assert!(!quiet.contains("Warnings of the run"));
    input.warnings = vec![
        "GMM components: 200 requested, 50 used".to_string(),
        "rest length <398 m>".to_string(),
    ];
    let html = render(&input).expect("renders").html;
    let box_at = html.find("Warnings of the run").expect("a warnings box");
    let first_figure = html.find("<section id=").expect("figures");
    assert!(box_at < first_figure, "the box comes before the figures");
    assert!(html.contains("<li>GMM components: 200 requested, 50 used</li>"));
    assert!(html.contains("<li>rest length &lt;398 m&gt;</li>"));
}
