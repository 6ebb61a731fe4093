//! Renders SVG figures to PNG with resvg, to look at a report's figures.
//!
//! `cargo run -p stiffness-report --example svg_to_png -- OUT_DIR FIGURE.svg...`

use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((out_dir, files)) = args.split_first() else {
        return Err("usage: svg_to_png OUT_DIR FIGURE.svg...".into());
    };
    let mut opt = resvg::usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    opt.fontdb_mut().set_sans_serif_family("DejaVu Sans");
    opt.font_family = "DejaVu Sans".into();
    for f in files {
        let svg = std::fs::read(f)?;
        let tree = resvg::usvg::Tree::from_data(&svg, &opt)?;
        let size = tree.size().to_int_size();
        let mut pixmap =
            resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or("empty figure")?;
        pixmap.fill(resvg::tiny_skia::Color::WHITE);
        resvg::render(
            &tree,
            resvg::tiny_skia::Transform::default(),
            &mut pixmap.as_mut(),
        );
        let stem = Path::new(f).file_stem().ok_or("no file name")?;
        let out = Path::new(out_dir).join(stem).with_extension("png");
        pixmap.save_png(&out)?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}
