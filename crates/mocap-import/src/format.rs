//! Telling the input formats apart by content.

/// An input format of recordings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A C3D file: the header's second byte is 0x50.
    C3d,
    /// A wide CSV export: a header row with `<marker>_x`-style columns.
    WideCsv,
    /// The project's long DEMOS.csv (`demo,time,marker,x,y,z`), read elsewhere.
    DemosCsv,
}

impl Format {
    /// The format of `bytes` by content, `None` when it is none of them.
    ///
    /// C3D: at least 512 bytes, byte 1 is 0x50 (the C3D key) and byte 0, the
    /// parameter section's block, is at least 2. CSV: the first line, split
    /// at commas and trimmed, holds `demo`, `time` and `marker` (DEMOS.csv),
    /// or an `_x`/`:X`-style column (wide).
    pub fn sniff(bytes: &[u8]) -> Option<Format> {
        if bytes.len() >= 512 && bytes[1] == 0x50 && bytes[0] >= 2 {
            return Some(Format::C3d);
        }
        let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
        let end = text.iter().position(|&b| b == b'\n').unwrap_or(text.len());
        let first = std::str::from_utf8(&text[..end]).ok()?;
        let names: Vec<String> = first
            .split(',')
            .map(|n| n.trim().trim_matches('"').to_ascii_lowercase())
            .collect();
        let has = |n: &str| names.iter().any(|c| c == n);
        if has("demo") && has("time") && has("marker") {
            return Some(Format::DemosCsv);
        }
        if names.iter().any(|n| crate::wide::axis_of(n).is_some()) {
            return Some(Format::WideCsv);
        }
        None
    }
}
