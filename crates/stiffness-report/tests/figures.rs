//! Every figure renders (with resvg) to a non-blank image whose text is visible.

mod common;

use stiffness_report::{FIGURE_NAMES, ReportInput, render};

#[test]
fn every_figure_renders_with_ink_and_text() {
    let input = ReportInput::example(100, 50, 8);
    let report = render(&input).expect("example renders");
    let opt = common::options();
    let dump = std::env::var_os("STIFFNESS_REPORT_PNG_DIR");
    assert_eq!(report.files.len(), FIGURE_NAMES.len());
    for ((path, bytes), name) in report.files.iter().zip(FIGURE_NAMES) {
        assert_eq!(path, &format!("figures/{name}.svg"));
        let svg = std::str::from_utf8(bytes).expect("SVG is UTF-8");
        let img = common::rasterize(svg, &opt);
        let (w, h) = (img.width(), img.height());
        let total = (w * h) as usize;
        let ink = common::ink(&img, 0, h);
        assert!(
            ink > total / 50,
            "{name}: only {ink} of {total} pixels drawn"
        );
        assert!(
            ink < total * 95 / 100,
            "{name}: image is nearly all ink ({ink} of {total})"
        );
        // The bottom strip holds the x-axis description: it must not be empty.
        let bottom = common::ink(&img, h - 30, h);
        assert!(
            bottom > 100,
            "{name}: axis-label strip at the bottom is empty ({bottom} px)"
        );
        // Text really is rendered: removing the <text> elements changes many pixels.
        let bare = common::rasterize(&common::without_text(svg), &opt);
        let text_px = common::differing(&img, &bare);
        assert!(text_px > 2000, "{name}: text adds only {text_px} pixels");
        if let Some(dir) = &dump {
            std::fs::write(std::path::Path::new(dir).join(format!("{name}.svg")), bytes).ok();
            let dir = std::path::Path::new(dir);
            std::fs::create_dir_all(dir).expect("create PNG dir");
            img.save_png(dir.join(format!("{name}.png")))
                .expect("write PNG");
        }
    }
}

#[test]
fn degenerate_input_still_renders_every_figure() {
    // One grid point, one demonstration with one sample, no components, no arm
    // snapshots, no reproduction, constant fields.
    let mut input = ReportInput::example(1, 1, 1);
    input.components.clear();
    input.arm_snapshots.clear();
    input.reproduction.clear();
    input.explore_end = None;
    for demo in &mut input.demos {
        demo.t.truncate(1);
        demo.markers.truncate(1);
    }
    let report = render(&input).expect("degenerate input renders");
    let opt = common::options();
    for (path, bytes) in &report.files {
        let svg = std::str::from_utf8(bytes).expect("UTF-8");
        let img = common::rasterize(svg, &opt);
        assert!(common::ink(&img, 0, img.height()) > 500, "{path} is blank");
    }
    assert!(report.html.contains("no reproduction given"));
    assert!(report.html.contains("no arm snapshot given"));
}
