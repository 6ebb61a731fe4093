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
fn warnings_sit_in_a_box_at_the_top() {
    let mut input = stiffness_report::ReportInput::example(30, 11, 3);
    input.warnings = vec!["demo 3 is <short>".into()];
    let page = stiffness_report::render(&input).expect("renders").html;
    let boxed = page.find("class=\"warnings\"").expect("a warnings box");
    assert!(boxed < page.find("<nav>").expect("a table of contents"));
    assert!(page.contains("demo 3 is &lt;short&gt;"));
    // The example's collapsed component is a warning too.
    assert!(page.contains("has almost no extent along s"));
    // Captions state the boundary condition.
    assert!(page.contains("--horizon finite --terminal stationary"));
    let mut clean = stiffness_report::ReportInput::example(30, 11, 3);
    clean.components.pop();
    assert!(
        !stiffness_report::render(&clean)
            .expect("renders")
            .html
            .contains("class=\"warnings\"")
    );
}
