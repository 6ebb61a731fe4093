//! Renders a report from the built-in example input and writes it to a folder:
//! `report.html` (self-contained) and `figures/*.svg`.
//!
//! `cargo run -p stiffness-report --example render_report -- [OUT_DIR]`
//! (default `report-example`). A real caller fills `ReportInput` from its own
//! learned model instead (the `stiffness` command line does it from
//! `stiffness-learn`).
// An example reports on standard output.
#![allow(clippy::print_stdout)]

use std::path::PathBuf;

use stiffness_report::{ReportInput, Row, render};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "report-example".into()),
    );
    // 100 grid times x 20 arm positions, 6 demonstrations.
    let mut input = ReportInput::example(100, 20, 6);
    input.title = "Example report".into();
    input.summary.push(Row::new("note", "made-up numbers"));
    let report = render(&input)?;
    std::fs::create_dir_all(out.join("figures"))?;
    std::fs::write(out.join("report.html"), &report.html)?;
    for (path, bytes) in &report.files {
        std::fs::write(out.join(path), bytes)?;
    }
    println!(
        "wrote {} ({} kB) and {} figures",
        out.join("report.html").display(),
        report.html.len() / 1000,
        report.files.len()
    );
    Ok(())
}
