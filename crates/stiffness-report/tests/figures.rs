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

#[test]
fn the_reproduce_figure_renders_with_ink_and_text() {
    use stiffness_report::{TrajectoryInput, render_trajectory};
    let input = ReportInput::example(40, 10, 3);
    let arm = |k: usize, off: f64| -> Vec<[f64; 3]> {
        input.reproduction[k]
            .points
            .iter()
            .enumerate()
            .map(|(j, p)| [p[0], p[1] + off * j as f64, p[2]])
            .collect()
    };
    let n = input.reproduction.len();
    let run = TrajectoryInput {
        title: "stiffness reproduce".into(),
        system: "time".into(),
        perturbation: "theta_y=0.2@0.5:1".into(),
        time_s: (0..n).map(|k| 0.1 * k as f64).collect(),
        run: (0..n)
            .map(|k| arm(k, 0.01 * (-0.2 * k as f64).exp()))
            .collect(),
        reference: (0..n).map(|k| arm(k, 0.0)).collect(),
    };
    let svg = render_trajectory(&run).expect("renders");
    let opt = common::options();
    let img = common::rasterize(&svg, &opt);
    let total = (img.width() * img.height()) as usize;
    let ink = common::ink(&img, 0, img.height());
    assert!(
        ink > total / 50 && ink < total * 95 / 100,
        "{ink} of {total}"
    );
    let bare = common::rasterize(&common::without_text(&svg), &opt);
    assert!(common::differing(&img, &bare) > 2000);
    assert!(svg.contains("theta_y=0.2@0.5:1") && svg.contains("perturbed start"));
}

#[test]
fn the_new_figures_say_what_they_show() {
    let input = ReportInput::example(50, 11, 4);
    let report = render(&input).expect("example renders");
    let file = |name: &str| {
        let (_, bytes) = report
            .files
            .iter()
            .find(|(p, _)| p == &format!("figures/{name}.svg"))
            .expect("figure present");
        String::from_utf8(bytes.clone()).expect("UTF-8")
    };
    // Small multiples of the phases, no label at the tip.
    let arms = file("arm_stiffness");
    for phase in [
        "exploration, t =",
        "approach, t =",
        "final hold, t =",
        "end of the task, t = 1",
    ] {
        assert!(arms.contains(phase), "arm_stiffness lacks {phase}");
    }
    // The variability once, beside the stiffness maps.
    assert_eq!(file("stiffness_maps").matches("GMR variability").count(), 1);
    // The degenerate component is marked.
    assert!(file("joint_surfaces").contains("degenerate"));
    // Reproduction: markers and the final-phase error.
    let repro = file("reproduction");
    for text in [
        "start",
        "end",
        "target",
        "GMR mean",
        "demonstrations&apos; mean",
        "tip error",
    ] {
        assert!(
            repro.contains(text) || repro.contains(&text.replace("&apos;", "'")),
            "reproduction lacks {text}"
        );
    }
    // One legend entry per joint variable in the diagonal figure.
    let diag = file("joint_stiffness");
    for j in ["theta_x", "theta_y", "theta_z", "dL"] {
        assert!(diag.contains(j), "joint_stiffness lacks {j}");
    }
}
