//! `cargo xtask shots DIR [--bin PATH] [--docs]`: renders every figure of the
//! report of `stiffness demo` and of `stiffness learn` on the fixtures
//! (`fixtures/arm/planar`, `fixtures/arm/spatial_small`), and the figures of
//! `stiffness reproduce` (both systems, with a perturbation), to PNG with
//! resvg, so that anyone can look at them without a browser.
//!
//! DIR receives one folder per run (`demo`, `planar`, `spatial_small`: the
//! command's own output, report.html included) and `png/<run>/<figure>.png`.
//! `--docs` also copies the demo's SVG figures and the reproduce figures to
//! `docs/figures/` (the figures of docs/report.md) and refreshes the
//! `planar-<name>.svg` files already there (those of docs/results.md). Every run uses
//! `--threads 1`, so the figures are the same on every machine.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::tasks::{run_cargo, workspace_root};

const USAGE: &str = "usage: cargo xtask shots DIR [--bin PATH] [--docs]";

/// Settings of `cargo xtask shots`.
#[derive(Debug, Clone, Default)]
pub struct ShotsOptions {
    /// Where the runs and the PNGs go.
    pub dir: PathBuf,
    /// The `stiffness` binary (built in release mode when not given).
    pub bin: Option<PathBuf>,
    /// Also refresh `docs/figures/`.
    pub docs: bool,
}

impl ShotsOptions {
    /// Parses the arguments after `shots`.
    pub fn parse(mut args: impl Iterator<Item = String>) -> Result<Self, String> {
        let mut o = ShotsOptions::default();
        let mut dir = None;
        while let Some(a) = args.next() {
            match a.as_str() {
                "--bin" => o.bin = Some(PathBuf::from(args.next().ok_or("--bin needs a value")?)),
                "--docs" => o.docs = true,
                "-h" | "--help" => return Err(USAGE.to_string()),
                other if other.starts_with('-') => {
                    return Err(format!("unknown argument {other}\n{USAGE}"));
                }
                other => {
                    if dir.replace(PathBuf::from(other)).is_some() {
                        return Err(format!("one DIR only\n{USAGE}"));
                    }
                }
            }
        }
        o.dir = dir.ok_or_else(|| USAGE.to_string())?;
        Ok(o)
    }
}

/// `cargo xtask shots ...`: parses `args` and runs.
pub fn run(args: impl Iterator<Item = String>) -> Result<bool, String> {
    shots(&ShotsOptions::parse(args)?).map(|()| true)
}

/// An absolute path (relative ones are taken from the current folder).
fn absolute(p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().map_or_else(|_| p.to_path_buf(), |d| d.join(p))
    }
}

fn stiffness(bin: &Path, args: &[&str]) -> Result<(), String> {
    eprintln!("xtask: stiffness {}", args.join(" "));
    let out = Command::new(bin)
        .args(args)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", bin.display()))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "stiffness {} failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

/// Runs the commands, then renders every SVG they wrote to PNG.
pub fn shots(o: &ShotsOptions) -> Result<(), String> {
    let root = workspace_root();
    let bin = match &o.bin {
        Some(b) => absolute(b),
        None => {
            run_cargo(&["build", "--release", "-p", "stiffness-cli"])?;
            root.join("target/release/stiffness")
        }
    };
    let dir = absolute(&o.dir);
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let path = |p: PathBuf| p.display().to_string();
    let demo = dir.join("demo");
    stiffness(
        &bin,
        &[
            "--threads",
            "1",
            "demo",
            "--out",
            &path(demo.clone()),
            "--quiet",
        ],
    )?;
    for case in ["planar", "spatial_small"] {
        let demos = root.join("fixtures/arm").join(case).join("DEMOS.csv");
        let out = dir.join(case);
        stiffness(
            &bin,
            &[
                "--threads",
                "1",
                "learn",
                "--demos",
                &path(demos),
                "--out",
                &path(out),
                "--quiet",
            ],
        )?;
    }
    let model = path(demo.join("model.cbor"));
    let perturb = "theta_y=0.2@0.5:1";
    for (system, name) in [
        ("time", "reproduce_time"),
        ("arm-index", "reproduce_arm_index"),
    ] {
        let csv = path(demo.join(format!("{name}.csv")));
        stiffness(
            &bin,
            &[
                "--threads",
                "1",
                "reproduce",
                "--model",
                &model,
                "--out",
                &csv,
                "--perturb",
                perturb,
                "--system",
                system,
            ],
        )?;
    }
    let mut svgs: Vec<(String, PathBuf)> = Vec::new();
    for case in ["demo", "planar", "spatial_small"] {
        let figs = dir.join(case).join("figures");
        let mut files: Vec<PathBuf> = std::fs::read_dir(&figs)
            .map_err(|e| format!("cannot read {}: {e}", figs.display()))?
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "svg"))
            .collect();
        files.sort();
        svgs.extend(files.into_iter().map(|f| (case.to_string(), f)));
    }
    for name in ["reproduce_time", "reproduce_arm_index"] {
        svgs.push(("demo".to_string(), demo.join(format!("{name}.svg"))));
    }
    let opt = options();
    for (case, svg) in &svgs {
        let stem = svg.file_stem().ok_or("figure without a name")?;
        let out = dir.join("png").join(case).join(stem).with_extension("png");
        to_png(svg, &out, &opt)?;
    }
    eprintln!(
        "xtask: {} figures rendered to {}",
        svgs.len(),
        dir.join("png").display()
    );
    if o.docs {
        let docs = root.join("docs/figures");
        std::fs::create_dir_all(&docs)
            .map_err(|e| format!("cannot create {}: {e}", docs.display()))?;
        for (case, svg) in svgs.iter().filter(|(c, _)| c == "demo") {
            let name = svg.file_name().ok_or("figure without a name")?;
            std::fs::copy(svg, docs.join(name)).map_err(|e| {
                format!(
                    "cannot copy {} ({case}) to {}: {e}",
                    svg.display(),
                    docs.display()
                )
            })?;
        }
        // docs/results.md shows some planar figures as `planar-<name>.svg`:
        // refresh those that are there.
        for (_, svg) in svgs.iter().filter(|(c, _)| c == "planar") {
            let Some(name) = svg.file_name().and_then(|n| n.to_str()) else {
                continue;
            };
            let target = docs.join(format!("planar-{name}"));
            if target.exists() {
                std::fs::copy(svg, &target).map_err(|e| {
                    format!("cannot copy {} to {}: {e}", svg.display(), target.display())
                })?;
            }
        }
        eprintln!(
            "xtask: docs/figures refreshed from the demo (and the planar figures of docs/results.md)"
        );
    }
    Ok(())
}

/// resvg options with the system fonts, "sans-serif" mapped to DejaVu Sans
/// (otherwise the text of the figures may not be drawn at all).
fn options() -> resvg::usvg::Options<'static> {
    let mut opt = resvg::usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    opt.fontdb_mut().set_sans_serif_family("DejaVu Sans");
    opt.font_family = "DejaVu Sans".into();
    opt
}

/// Renders one SVG file to a PNG file on a white background.
fn to_png(svg: &Path, png: &Path, opt: &resvg::usvg::Options<'_>) -> Result<(), String> {
    let data = std::fs::read(svg).map_err(|e| format!("cannot read {}: {e}", svg.display()))?;
    let tree = resvg::usvg::Tree::from_data(&data, opt)
        .map_err(|e| format!("{}: not a valid SVG: {e}", svg.display()))?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| format!("{}: empty figure", svg.display()))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    if let Some(parent) = png.parent() {
        std::fs::create_dir_all(parent)
            .map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
    }
    pixmap
        .save_png(png)
        .map_err(|e| format!("cannot write {}: {e}", png.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments_parse() {
        let o = ShotsOptions::parse(["out", "--docs"].iter().map(|s| s.to_string())).unwrap();
        assert_eq!(o.dir, PathBuf::from("out"));
        assert!(o.docs && o.bin.is_none());
        assert!(ShotsOptions::parse(std::iter::empty()).is_err());
        assert!(ShotsOptions::parse(["a", "b"].iter().map(|s| s.to_string())).is_err());
        assert!(ShotsOptions::parse(["a", "--nope"].iter().map(|s| s.to_string())).is_err());
    }
}
