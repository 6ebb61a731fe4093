//! Rasterising the report's SVG figures with resvg, for the tests.
#![allow(dead_code)]

use resvg::{tiny_skia, usvg};

/// resvg options with the system fonts, "sans-serif" mapped to DejaVu Sans (without
/// it, fontdb maps sans-serif to Arial and every text silently disappears).
pub fn options() -> usvg::Options<'static> {
    let mut opt = usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    opt.fontdb_mut().set_sans_serif_family("DejaVu Sans");
    opt.font_family = "DejaVu Sans".into();
    opt
}

/// Render an SVG on a white background.
pub fn rasterize(svg: &str, opt: &usvg::Options<'_>) -> tiny_skia::Pixmap {
    let tree = usvg::Tree::from_data(svg.as_bytes(), opt).expect("figure is valid SVG");
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).expect("non-empty figure");
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap
}

/// Number of pixels that are not (nearly) white, in the rows `y0..y1`.
pub fn ink(pixmap: &tiny_skia::Pixmap, y0: u32, y1: u32) -> usize {
    let w = pixmap.width() as usize;
    pixmap
        .pixels()
        .iter()
        .enumerate()
        .filter(|(i, _)| {
            let y = (i / w) as u32;
            y >= y0 && y < y1
        })
        .filter(|(_, p)| p.red() < 235 || p.green() < 235 || p.blue() < 235)
        .count()
}

/// Number of pixels that differ between two images of the same size.
pub fn differing(a: &tiny_skia::Pixmap, b: &tiny_skia::Pixmap) -> usize {
    a.pixels()
        .iter()
        .zip(b.pixels())
        .filter(|(p, q)| p != q)
        .count()
}

/// The SVG with every `<text ...>...</text>` element removed.
pub fn without_text(svg: &str) -> String {
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    while let Some(start) = rest.find("<text") {
        out.push_str(&rest[..start]);
        match rest[start..].find("</text>") {
            Some(end) => rest = &rest[start + end + "</text>".len()..],
            None => {
                rest = "";
            }
        }
    }
    out.push_str(rest);
    out
}
